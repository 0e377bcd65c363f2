#pragma once
// What is plugged in and whether this user may open it: USB devices AIR knows, serial ports,
// RGB-D cameras as their libraries see them, the udev rules that grant access, and the
// displays (display_probe.hpp). `air devices` lists it; `air doctor` judges it.
#include <cstdint>
#include <string>
#include <vector>

#include "devices/known_devices.hpp"

namespace air::dev {

struct UsbDeviceInfo {
  std::uint16_t vendor = 0;
  std::uint16_t product = 0;
  int bus = 0;
  int address = 0;
  std::string name;  ///< from the known-devices table
  DeviceRole role = DeviceRole::Companion;
  std::string driver;       ///< what opens it
  std::string node;         ///< /dev/bus/usb/BBB/DDD
  bool accessible = false;  ///< this user may open the node read-write
};

struct SerialPortInfo {
  std::string path;         ///< /dev/ttyACM0
  std::string description;  ///< libserialport's description
  int usb_vendor = -1;      ///< -1: not a USB port
  int usb_product = -1;
  std::string board;  ///< the known board it looks like, "" if none
  bool accessible = false;
};

struct CameraInfo {
  std::string spec;  ///< what `air` accepts to open it: "openni2:<uri>", "freenect:<serial>"
  std::string description;
};

struct UdevCoverage {
  std::string device;     ///< e.g. "Pololu Micro Maestro 6 (1ffb:0089)"
  std::string family;     ///< e.g. "Pololu Maestro"
  std::string rule_file;  ///< the file whose rule grants access, "" if none
};

/// USB devices of knownDevices() that are plugged in. Empty when USB cannot be listed here (no
/// /dev/bus/usb); `usb_error` then says why.
std::vector<UsbDeviceInfo> listUsbDevices(std::string* usb_error = nullptr);
/// Serial ports (libserialport) whose device node exists.
std::vector<SerialPortInfo> listSerialPorts();
/// RGB-D cameras OpenNI2 and libfreenect can open.
std::vector<CameraInfo> listCameras();
/// For each known camera and servo board: the udev rule (in `dirs`) that covers its vendor and
/// product, if any. Default dirs: /etc/udev/rules.d, /run/udev/rules.d, /lib/udev/rules.d,
/// /usr/lib/udev/rules.d.
std::vector<UdevCoverage> checkUdevRules(std::vector<std::string> dirs = {});
/// The folder OpenNI2 loads its drivers from, and the drivers in it (file names).
std::vector<std::string> listOpenNi2Drivers(std::string* folder = nullptr);

}  // namespace air::dev
