#include "devices/rig_check.hpp"

#include <grp.h>
#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "rig/rig_calibration.hpp"

namespace air::dev {

namespace {

namespace fs = std::filesystem;

bool userInGroup(const char* group) {
  if (::geteuid() == 0) return true;
  const ::group* g = ::getgrnam(group);
  if (g == nullptr) return false;
  const int n = ::getgroups(0, nullptr);
  std::vector<gid_t> groups(static_cast<std::size_t>(std::max(n, 0)));
  if (n > 0 && ::getgroups(n, groups.data()) == n)
    for (gid_t id : groups)
      if (id == g->gr_gid) return true;
  return ::getegid() == g->gr_gid;
}

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string s;
  for (const std::string& p : parts) s += (s.empty() ? "" : sep) + p;
  return s;
}

}  // namespace

const char* toString(CheckStatus s) {
  switch (s) {
    case CheckStatus::Ok:
      return "ok";
    case CheckStatus::Info:
      return "info";
    case CheckStatus::Missing:
      return "missing";
    case CheckStatus::Problem:
      return "problem";
  }
  return "?";
}

bool allWell(const std::vector<CheckItem>& items) {
  return std::none_of(items.begin(), items.end(), [](const CheckItem& i) {
    return i.status == CheckStatus::Missing || i.status == CheckStatus::Problem;
  });
}

DoctorInputs gatherDoctorInputs(const std::string& rig_path, const std::string& resource_dir,
                                const std::string& udev_rules_file) {
  DoctorInputs in;
  in.cameras = listCameras();
  in.usb = listUsbDevices(&in.usb_error);
  in.serial = listSerialPorts();
  in.in_dialout = userInGroup("dialout");
  in.display = probeDisplay();
  in.udev = checkUdevRules();
  in.openni_drivers = listOpenNi2Drivers(&in.openni_folder);
  in.resource_dir = resource_dir;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(resource_dir) / "scenes", ec))
    if (e.path().extension() == ".yaml") ++in.resource_scenes;
  in.resource_shaders = fs::is_directory(fs::path(resource_dir) / "shaders", ec);
  in.rig_path = rig_path;
  in.rig_found = fs::is_regular_file(rig_path, ec);
  if (in.rig_found) {
    try {
      in.rig_source = RigCalibration::load(rig_path).source;
    } catch (const std::exception& e) {
      in.rig_error = e.what();
    }
  }
  in.udev_rules_file = udev_rules_file;
  return in;
}

std::vector<CheckItem> judgeRig(const DoctorInputs& in) {
  std::vector<CheckItem> out;
  const auto add = [&](std::string name, CheckStatus s, std::string detail, std::string fix = "") {
    out.push_back({std::move(name), s, std::move(detail), std::move(fix)});
  };
  const std::string udev_fix =
      "sudo install -m 644 " + in.udev_rules_file +
      " /etc/udev/rules.d/ && sudo udevadm control --reload-rules, then replug the device";

  // RGB-D cameras: the front one on the platform and the rear one watching the user.
  std::vector<std::string> blocked;
  for (const UsbDeviceInfo& u : in.usb)
    if (u.role == DeviceRole::Camera && !u.accessible) blocked.push_back(u.name + " at " + u.node);
  if (!blocked.empty()) {
    add("RGB-D cameras", CheckStatus::Problem,
        "plugged in but not accessible to you: " + join(blocked, ", "), udev_fix);
  } else if (in.cameras.empty()) {
    add("RGB-D cameras", CheckStatus::Missing,
        "no RGB-D camera found (OpenNI2 and libfreenect see none)",
        "plug the front and rear cameras in (each on its own USB port, with its power supply): "
        "Kinect 360 and PrimeSense/Xtion work as installed; Kinect v2 and Orbbec need their "
        "OpenNI2 driver");
  } else if (in.cameras.size() == 1) {
    add("RGB-D cameras", CheckStatus::Missing,
        "one camera (" + in.cameras[0].spec + "): the rear camera that tracks the user is missing",
        "plug in a second RGB-D camera behind the rig, facing the user");
  } else {
    std::vector<std::string> specs;
    for (const CameraInfo& c : in.cameras) specs.push_back(c.spec);
    add("RGB-D cameras", CheckStatus::Ok,
        std::to_string(in.cameras.size()) + ": " + join(specs, ", "));
  }

  // Servo board: an Arduino with StandardFirmata (a serial port) or a Pololu Maestro (USB).
  std::vector<std::string> boards, blocked_boards;
  for (const SerialPortInfo& p : in.serial)
    if (!p.board.empty())
      (p.accessible ? boards : blocked_boards).push_back(p.board + " at " + p.path);
  for (const UsbDeviceInfo& u : in.usb)
    if (u.role == DeviceRole::ServoBoard && u.driver == std::string("maestro"))
      (u.accessible ? boards : blocked_boards).push_back(u.name + " at " + u.node);
  if (!blocked_boards.empty()) {
    const bool serial =
        std::any_of(in.serial.begin(), in.serial.end(),
                    [](const SerialPortInfo& p) { return !p.board.empty() && !p.accessible; });
    add("servo board", CheckStatus::Problem,
        "plugged in but not accessible to you: " + join(blocked_boards, ", "),
        serial ? "sudo usermod -aG dialout $USER, then log out and in again" : udev_fix);
  } else if (boards.empty()) {
    add("servo board", CheckStatus::Missing,
        in.serial.empty() ? "no servo board found (no serial ports, no Pololu Maestro on USB)"
                          : "no servo board found (" + std::to_string(in.serial.size()) +
                                " serial port(s), none an Arduino; no Pololu Maestro on USB)",
        "plug in an Arduino running StandardFirmata (README: Hardware, uploading "
        "StandardFirmata) or a Pololu Maestro, pan servo and tilt servo on its pins");
  } else {
    add("servo board", CheckStatus::Ok, join(boards, ", "));
  }
  if (!in.in_dialout)
    add("serial permissions", CheckStatus::Problem, "you are not in the dialout group",
        "sudo usermod -aG dialout $USER, then log out and in again");

  // Monitors: the projector is a display of its own.
  if (!in.display.available) {
    add("monitors", CheckStatus::Missing,
        "no display" +
            (in.display.display.empty() ? std::string(" ($DISPLAY is not set)")
                                        : " at " + in.display.display) +
            ": " + in.display.error,
        "run in the desktop session of the machine the projector is connected to (or under "
        "xvfb-run -a to try without one)");
  } else {
    std::vector<std::string> names;
    for (const MonitorInfo& m : in.display.monitors)
      names.push_back("\"" + m.name + "\" " + std::to_string(m.width) + "x" +
                      std::to_string(m.height) + (m.primary ? " (primary)" : ""));
    if (in.display.monitors.size() < 2) {
      add("monitors", CheckStatus::Missing,
          (in.display.monitors.empty() ? std::string("no monitor") : "one monitor, " + names[0]) +
              " on display " + in.display.display + ": the projector needs a monitor of its own",
          "connect the projector as a second display, extended (not mirrored); `air devices` "
          "then lists it");
    } else {
      add("monitors", CheckStatus::Ok,
          std::to_string(in.display.monitors.size()) + ": " + join(names, ", ") +
              "; the projector is the non-primary one");
    }
    if (in.display.gl33)
      add("OpenGL", CheckStatus::Ok, in.display.gl_version + " (" + in.display.gl_renderer + ")");
    else
      add("OpenGL", CheckStatus::Problem, "no OpenGL 3.3 core context: " + in.display.gl_error,
          "install the GPU's OpenGL driver (Mesa: sudo apt install libgl1-mesa-dri)");
  }

  // USB listing and udev rules.
  if (!in.usb_error.empty())
    add("USB", CheckStatus::Problem, "USB devices cannot be listed here (" + in.usb_error + ")",
        "run on the machine the devices are plugged into (a container needs /dev/bus/usb)");
  std::vector<std::string> uncovered, covered_by;
  for (const UdevCoverage& c : in.udev) {
    if (c.rule_file.empty()) {
      const std::string& what = c.family.empty() ? c.device : c.family;
      if (std::find(uncovered.begin(), uncovered.end(), what) == uncovered.end())
        uncovered.push_back(what);
    } else {
      const std::string f = fs::path(c.rule_file).filename().string();
      if (std::find(covered_by.begin(), covered_by.end(), f) == covered_by.end())
        covered_by.push_back(f);
    }
  }
  if (uncovered.empty())
    add("udev rules", CheckStatus::Ok,
        "every camera and servo board is covered (" + join(covered_by, ", ") + ")");
  else
    add("udev rules", CheckStatus::Problem,
        "no rule grants access to " + join(uncovered, ", ") +
            (covered_by.empty() ? std::string()
                                : " (the others are covered by " + join(covered_by, ", ") + ")"),
        udev_fix);

  // OpenNI2's drivers: what kinds of camera it can open.
  if (in.openni_drivers.empty()) {
    add("OpenNI2 drivers", CheckStatus::Problem, "no OpenNI2 drivers found",
        "sudo apt install libopenni2-0 (PrimeSense, Xtion and Kinect 360 through PS1080)");
  } else {
    std::string detail = join(in.openni_drivers, ", ") + " in " + in.openni_folder;
    const bool kinect2 =
        std::any_of(in.openni_drivers.begin(), in.openni_drivers.end(),
                    [](const std::string& d) { return d.find("freenect2") != std::string::npos; });
    const bool orbbec =
        std::any_of(in.openni_drivers.begin(), in.openni_drivers.end(), [](const std::string& d) {
          return d.find("orbbec") != std::string::npos || d.find("Orbbec") != std::string::npos;
        });
    if (!kinect2) detail += "; no Kinect v2 driver (libfreenect2's OpenNI2 driver)";
    if (!orbbec) detail += "; no Orbbec driver (Orbbec's OpenNI2 SDK)";
    add("OpenNI2 drivers", CheckStatus::Info, detail);
  }

  // Resources and rig.yaml.
  if (in.resource_scenes > 0 && in.resource_shaders)
    add("resources", CheckStatus::Ok,
        in.resource_dir + " (" + std::to_string(in.resource_scenes) + " scenes, shaders)");
  else
    add("resources", CheckStatus::Problem, in.resource_dir + " has no scenes or no shaders",
        "reinstall air, or set AIR_RESOURCE_DIR to its share/air folder");
  if (!in.rig_found)
    add("rig.yaml", CheckStatus::Missing, "no rig calibration at " + in.rig_path,
        "calibrate the rig (air calibrate ..., README: Calibration) or pass --rig FILE");
  else if (!in.rig_error.empty())
    add("rig.yaml", CheckStatus::Problem, in.rig_error,
        "re-run the calibration step that writes that field, or restore " + in.rig_path + ".bak");
  else if (in.rig_source.find("virtual rig") != std::string::npos)
    add("rig.yaml", CheckStatus::Problem,
        in.rig_path + " holds the virtual rig's values (" + in.rig_source + ")",
        "calibrate the real rig: air calibrate (README: Calibration)");
  else
    add("rig.yaml", CheckStatus::Ok,
        in.rig_path + " loads and is valid" +
            (in.rig_source.empty() ? std::string() : " (" + in.rig_source + ")"));
  return out;
}

}  // namespace air::dev
