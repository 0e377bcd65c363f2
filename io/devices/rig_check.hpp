#pragma once
// `air doctor`'s judgement: from what discovery found (the inputs), one verdict per piece of the
// rig — cameras, servo board, monitors, OpenGL, USB and serial permissions, udev rules, OpenNI2
// drivers, resources, rig.yaml — each with a one-line fix when something is wrong. Gathering
// and judging are apart so the judgement can be tested on any machine's worth of inputs.
#include <string>
#include <vector>

#include "devices/device_discovery.hpp"
#include "devices/display_probe.hpp"

namespace air::dev {

enum class CheckStatus { Ok, Info, Missing, Problem };

struct CheckItem {
  std::string name;  ///< "RGB-D cameras", "servo board", "monitors", ...
  CheckStatus status = CheckStatus::Ok;
  std::string detail;  ///< what was found, one line
  std::string fix;     ///< one line, when status is Missing or Problem
};

struct DoctorInputs {
  std::vector<CameraInfo> cameras;
  std::vector<UsbDeviceInfo> usb;
  std::string usb_error;  ///< why USB could not be listed ("" when it could)
  std::vector<SerialPortInfo> serial;
  bool in_dialout = false;  ///< may open serial ports (root, or in the dialout group)
  DisplayInfo display;
  std::vector<UdevCoverage> udev;
  std::string openni_folder;
  std::vector<std::string> openni_drivers;
  std::string resource_dir;
  int resource_scenes = 0;
  bool resource_shaders = false;
  std::string rig_path;
  bool rig_found = false;
  std::string rig_error;        ///< the load error, when it does not load
  std::string rig_source;       ///< its "source" field, when it loads
  std::string udev_rules_file;  ///< AIR's rules file to install (for the fix line)
};

/// Looks at this machine. `rig_path` is the rig.yaml to check, `resource_dir` where the
/// resources are, `udev_rules_file` where AIR's rules file is shipped.
DoctorInputs gatherDoctorInputs(const std::string& rig_path, const std::string& resource_dir,
                                const std::string& udev_rules_file);
std::vector<CheckItem> judgeRig(const DoctorInputs& in);
/// True when nothing is Missing or a Problem.
bool allWell(const std::vector<CheckItem>& items);
const char* toString(CheckStatus s);

}  // namespace air::dev
