#pragma once
// Real devices by name, as `air devices` lists them and the command line takes them:
//   RGB-D:    openni2            the first OpenNI2 camera
//             openni2:<uri>      one OpenNI2 device (a URI from `air devices`, or Dummy)
//             <file>.oni         an OpenNI2 recording (also oni:<file>)
//             freenect[:<n>]     the n-th Kinect 360 through libfreenect (or freenect:<serial>)
//   pan/tilt: firmata:<port>     StandardFirmata on a serial port, e.g. firmata:/dev/ttyACM0
//             maestro[:<serial>] a Pololu Maestro on USB
//   Options after a comma, e.g. firmata:/dev/ttyACM0,pan=9,tilt=10 (the servo pins/channels;
//   defaults 9 and 10 for Firmata, 0 and 1 for a Maestro).
// Every drive comes wrapped in ServoPanTilt, so limits, speed and park hold for all of them.
#include <memory>
#include <optional>
#include <string>

#include "devices/servo_pan_tilt.hpp"
#include "ports/device_ports.hpp"

namespace air::dev {

/// Throws InvalidInput for a spec it does not understand, DeviceError when the device fails.
std::unique_ptr<RgbdSource> openRgbdSource(const std::string& spec,
                                           const std::optional<RgbdIntrinsics>& intrinsics = {});
/// `options` supplies limits, park, speed and logging; the spec's pins override its channels.
std::unique_ptr<ServoPanTilt> openPanTiltDrive(const std::string& spec,
                                               ServoPanTiltOptions options = {});

}  // namespace air::dev
