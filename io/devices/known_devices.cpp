#include "devices/known_devices.hpp"

namespace air::dev {

const std::vector<KnownDevice>& knownDevices() {
  using R = DeviceRole;
  static const std::vector<KnownDevice> all = {
      {0x045e, 0x02ae, "Microsoft Kinect 360 camera", R::Camera, "freenect / openni2",
       "Kinect 360"},
      {0x045e, 0x02bf, "Microsoft Kinect for Windows camera", R::Camera, "freenect", "Kinect 360"},
      {0x045e, 0x02b0, "Microsoft Kinect 360 motor", R::Companion, "freenect", "Kinect 360"},
      {0x045e, 0x02ad, "Microsoft Kinect 360 audio", R::Companion, "freenect", "Kinect 360"},
      {0x045e, 0x02c4, "Microsoft Kinect v2", R::Camera, "openni2 (libfreenect2's driver)",
       "Kinect v2"},
      {0x045e, 0x02d8, "Microsoft Kinect v2 hub", R::Companion, "openni2 (libfreenect2's driver)",
       "Kinect v2"},
      {0x1d27, 0x0600, "PrimeSense / Asus Xtion Pro", R::Camera, "openni2 (PS1080)",
       "PrimeSense/Xtion"},
      {0x1d27, 0x0601, "PrimeSense Carmine 1.08 / Asus Xtion Pro Live", R::Camera,
       "openni2 (PS1080)", "PrimeSense/Xtion"},
      {0x1d27, 0x0609, "PrimeSense Carmine 1.09", R::Camera, "openni2 (PS1080)",
       "PrimeSense/Xtion"},
      {0x2bc5, 0x0000, "Orbbec depth camera", R::Camera, "openni2 (Orbbec's driver)", "Orbbec"},
      {0x1ffb, 0x0089, "Pololu Micro Maestro 6", R::ServoBoard, "maestro", "Pololu Maestro"},
      {0x1ffb, 0x008a, "Pololu Mini Maestro 12", R::ServoBoard, "maestro", "Pololu Maestro"},
      {0x1ffb, 0x008b, "Pololu Mini Maestro 18", R::ServoBoard, "maestro", "Pololu Maestro"},
      {0x1ffb, 0x008c, "Pololu Mini Maestro 24", R::ServoBoard, "maestro", "Pololu Maestro"},
      {0x2341, 0x0000, "Arduino", R::ServoBoard, "firmata", "Arduino"},
      {0x2a03, 0x0000, "Arduino (arduino.org)", R::ServoBoard, "firmata", "Arduino"},
      {0x1a86, 0x7523, "CH340 serial (Arduino clone)", R::ServoBoard, "firmata", "Arduino clones"},
      {0x0403, 0x6001, "FTDI serial (Arduino Nano, Duemilanove)", R::ServoBoard, "firmata",
       "Arduino clones"},
      {0x10c4, 0xea60, "CP210x serial (Arduino clone)", R::ServoBoard, "firmata", "Arduino clones"},
  };
  return all;
}

std::optional<KnownDevice> lookupKnownDevice(std::uint16_t vendor, std::uint16_t product) {
  std::optional<KnownDevice> any;
  for (const KnownDevice& d : knownDevices()) {
    if (d.vendor != vendor) continue;
    if (d.product == product) return d;
    if (d.product == 0) any = d;
  }
  return any;
}

}  // namespace air::dev
