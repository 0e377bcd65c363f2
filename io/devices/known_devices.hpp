#pragma once
// USB devices AIR knows: the RGB-D cameras and servo boards of design.md §1, by vendor and
// product id, with what drives them. Used by discovery (`air devices`, `air doctor`) and by the
// udev rules check.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace air::dev {

enum class DeviceRole { Camera, ServoBoard, Companion };  ///< companion: a Kinect's motor/audio

struct KnownDevice {
  std::uint16_t vendor;
  std::uint16_t product;  ///< 0: any product of the vendor
  const char* name;
  DeviceRole role;
  const char* driver;  ///< what opens it: "openni2 (PS1080)", "freenect", "firmata", ...
  const char* family;  ///< for short messages: "Kinect 360", "Pololu Maestro", "Arduino", ...
};

const std::vector<KnownDevice>& knownDevices();
/// The entry for vendor:product (an exact product first, then a vendor-wide one).
std::optional<KnownDevice> lookupKnownDevice(std::uint16_t vendor, std::uint16_t product);

}  // namespace air::dev
