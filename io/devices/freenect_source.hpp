#pragma once
// A Kinect 360 through libfreenect (Debian's libfreenect0.5): 640x480 depth registered to the
// 640x480 RGB image by libfreenect with the device's factory registration tables
// (FREENECT_DEPTH_REGISTERED), or unregistered depth in millimetres in the IR camera's frame.
//
// Intrinsics: from rig.yaml when given. Otherwise, registered: both images are the RGB camera's,
// whose intrinsics the Kinect does not store: the nominal 525 px at 640x480 (1050 px at
// 1280x1024, the figure OpenNI's and ROS's Kinect drivers use) with the principal point at
// (319.5, 239.5). Unregistered: the depth camera's factory focal length, reference_distance /
// (2 x reference_pixel_size) from the device's zero-plane data (about 580 px), principal point
// (320, 240) as libfreenect's own freenect_camera_to_world uses, and the RGB camera
// dcmos_rcmos_dist (factory, about 2.5 cm) along +x.
//
// Frames are stamped by the Kinect's 60 MHz clock (32 bits, wrapping every 71.6 s: unwrapped
// here) and mapped to the steady clock; each depth frame takes the newest RGB frame within one
// frame period. libfreenect's events run on a thread of the source; an event error (the device
// unplugged) makes grab() throw DeviceError.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ports/device_ports.hpp"

namespace air::dev {

struct FreenectOptions {
  int index = 0;           ///< which Kinect, in libfreenect's order
  std::string serial;      ///< or the one with this camera serial (overrides index)
  bool registered = true;  ///< depth registered to RGB (else in the IR camera's frame)
  std::optional<RgbdIntrinsics> intrinsics;  ///< from rig.yaml: replaces the above
  double frame_timeout = 2.0;                ///< seconds without a depth frame: lost
  std::string invalidReason() const;
};

class FreenectSource final : public RgbdSource {
 public:
  /// Opens the Kinect and starts both streams. Throws DeviceError naming what is missing.
  explicit FreenectSource(FreenectOptions options = {}, const Clock& clock = steadyClock());
  ~FreenectSource() override;
  FreenectSource(const FreenectSource&) = delete;
  FreenectSource& operator=(const FreenectSource&) = delete;

  std::string name() const override;
  RgbdIntrinsics intrinsics() const override;
  std::optional<RgbdFrame> grab() override;

  std::string intrinsicsSource() const;
  /// The factory focal length of the IR camera at 640x480 (pixels), when libfreenect has the
  /// device's registration data.
  std::optional<double> factoryDepthFocalPx() const;

  /// Camera serials of the Kinects libfreenect finds (empty when none, or when USB is absent).
  static std::vector<std::string> listSerials();
  static const Clock& steadyClock();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace air::dev
