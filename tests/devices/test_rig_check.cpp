// air doctor's judgement on given inputs (this machine's, a complete rig's, permission
// problems), the udev rules check against AIR's own rules file and Debian's, and the real
// discovery functions on this machine.
#include <gtest/gtest.h>

#include <filesystem>

#include "devices/device_discovery.hpp"
#include "devices/device_factory.hpp"
#include "devices/rig_check.hpp"
#include "geometry/errors.hpp"

namespace air::dev {
namespace {

namespace fs = std::filesystem;

const CheckItem& item(const std::vector<CheckItem>& items, const std::string& name) {
  for (const CheckItem& i : items)
    if (i.name == name) return i;
  throw std::runtime_error("no check named " + name);
}

DoctorInputs thisMachine() {  // no cameras, no servo board, Xvfb's one screen, Mesa
  DoctorInputs in;
  in.in_dialout = true;
  in.display.available = true;
  in.display.display = ":99";
  in.display.monitors = {{"screen", 1280, 1024, 60, 0, 0, true}};
  in.display.gl33 = true;
  in.display.gl_version = "4.5 (Core Profile) Mesa 22.3.6";
  in.display.gl_renderer = "llvmpipe";
  in.udev = {{"Pololu Micro Maestro 6 (1ffb:0089)", "Pololu Maestro", ""},
             {"Pololu Mini Maestro 12 (1ffb:008a)", "Pololu Maestro", ""},
             {"Microsoft Kinect 360 camera (045e:02ae)", "Kinect 360",
              "/lib/udev/rules.d/60-libfreenect0.5.rules"}};
  in.openni_folder = "/usr/lib/x86_64-linux-gnu/OpenNI2/Drivers";
  in.openni_drivers = {"libDummyDevice.so.0", "libOniFile.so.0", "libPS1080.so.0"};
  in.resource_dir = "/usr/share/air";
  in.resource_scenes = 9;
  in.resource_shaders = true;
  in.rig_path = "rig.yaml";
  in.udev_rules_file = "/usr/share/air/udev/60-air.rules";
  return in;
}

TEST(RigCheck, NamesEachMissingPieceOfThisMachine) {
  const auto items = judgeRig(thisMachine());
  EXPECT_FALSE(allWell(items));
  const CheckItem& cams = item(items, "RGB-D cameras");
  EXPECT_EQ(cams.status, CheckStatus::Missing);
  EXPECT_NE(cams.detail.find("no RGB-D camera found"), std::string::npos);
  EXPECT_FALSE(cams.fix.empty());
  const CheckItem& servo = item(items, "servo board");
  EXPECT_EQ(servo.status, CheckStatus::Missing);
  EXPECT_NE(servo.fix.find("StandardFirmata"), std::string::npos);
  const CheckItem& mon = item(items, "monitors");
  EXPECT_EQ(mon.status, CheckStatus::Missing);
  EXPECT_NE(mon.detail.find("one monitor, \"screen\" 1280x1024 (primary)"), std::string::npos)
      << mon.detail;
  EXPECT_NE(mon.fix.find("second display"), std::string::npos);
  EXPECT_EQ(item(items, "OpenGL").status, CheckStatus::Ok);
  const CheckItem& udev = item(items, "udev rules");
  EXPECT_EQ(udev.status, CheckStatus::Problem);
  EXPECT_NE(udev.detail.find("no rule grants access to Pololu Maestro (the others are covered "
                             "by 60-libfreenect0.5.rules)"),
            std::string::npos)
      << udev.detail;
  EXPECT_NE(udev.fix.find("/usr/share/air/udev/60-air.rules"), std::string::npos);
  EXPECT_EQ(item(items, "rig.yaml").status, CheckStatus::Missing);
  EXPECT_EQ(item(items, "OpenNI2 drivers").status, CheckStatus::Info);
  for (const CheckItem& i : items)
    if (i.status == CheckStatus::Missing || i.status == CheckStatus::Problem) {
      EXPECT_FALSE(i.fix.empty()) << i.name;
      EXPECT_EQ(i.fix.find('\n'), std::string::npos) << "one line: " << i.name;
    }
}

TEST(RigCheck, ACompleteRigIsAllWell) {
  DoctorInputs in = thisMachine();
  in.cameras = {{"openni2:1d27/0601@1/4", "front"}, {"freenect:A00362A07415043A", "rear"}};
  in.serial = {{"/dev/ttyACM0", "Arduino Uno", 0x2341, 0x0043, "Arduino", true}};
  in.display.monitors.push_back({"HDMI-1", 1920, 1080, 60, 1280, 0, false});
  in.udev = {{"Pololu Micro Maestro 6 (1ffb:0089)", "Pololu Maestro",
              "/usr/lib/udev/rules.d/60-air.rules"}};
  in.rig_found = true;
  in.rig_source = "calibrated on the rig";
  const auto items = judgeRig(in);
  for (const CheckItem& i : items)
    EXPECT_TRUE(i.status == CheckStatus::Ok || i.status == CheckStatus::Info)
        << i.name << ": " << i.detail;
  EXPECT_TRUE(allWell(items));
}

TEST(RigCheck, PermissionProblemsGetTheirFix) {
  DoctorInputs in = thisMachine();
  UsbDeviceInfo kinect;
  kinect.name = "Microsoft Kinect 360 camera";
  kinect.role = DeviceRole::Camera;
  kinect.node = "/dev/bus/usb/001/007";
  kinect.accessible = false;
  in.usb = {kinect};
  in.serial = {{"/dev/ttyACM0", "Arduino Uno", 0x2341, 0x0043, "Arduino", false}};
  in.in_dialout = false;
  in.rig_found = true;
  in.rig_error = "rig.yaml: field 'projector.fx': must be positive";
  const auto items = judgeRig(in);
  EXPECT_EQ(item(items, "RGB-D cameras").status, CheckStatus::Problem);
  EXPECT_NE(item(items, "RGB-D cameras").fix.find("udevadm control --reload-rules"),
            std::string::npos);
  EXPECT_EQ(item(items, "servo board").status, CheckStatus::Problem);
  EXPECT_NE(item(items, "servo board").fix.find("usermod -aG dialout"), std::string::npos);
  EXPECT_EQ(item(items, "serial permissions").status, CheckStatus::Problem);
  EXPECT_EQ(item(items, "rig.yaml").status, CheckStatus::Problem);
  EXPECT_NE(item(items, "rig.yaml").fix.find("rig.yaml.bak"), std::string::npos);
}

TEST(RigCheck, AirsUdevRulesCoverEveryCameraAndServoBoard) {
  const fs::path dir = fs::temp_directory_path() / ("air_udev_" + std::to_string(getpid()));
  fs::create_directories(dir);
  fs::copy_file(fs::path(AIR_SOURCE_DIR) / "packaging/udev/60-air.rules", dir / "60-air.rules",
                fs::copy_options::overwrite_existing);
  for (const UdevCoverage& c : checkUdevRules({dir.string()}))
    EXPECT_FALSE(c.rule_file.empty()) << c.device << " has no rule in 60-air.rules";
  fs::remove_all(dir);
  // Debian's own rules cover the Kinect 360 and PrimeSense cameras, not the Maestro.
  bool kinect = false, maestro = false;
  for (const UdevCoverage& c : checkUdevRules({"/lib/udev/rules.d"})) {
    if (c.device.find("045e:02ae") != std::string::npos) kinect = !c.rule_file.empty();
    if (c.device.find("1ffb:0089") != std::string::npos) maestro = !c.rule_file.empty();
  }
  if (fs::exists("/lib/udev/rules.d/60-libfreenect0.5.rules")) {
    EXPECT_TRUE(kinect);
  }
  EXPECT_FALSE(maestro);
}

TEST(RigCheck, KnownDevicesAndSpecs) {
  EXPECT_EQ(std::string(lookupKnownDevice(0x2341, 0x0043)->name), "Arduino");
  EXPECT_EQ(lookupKnownDevice(0x1ffb, 0x0089)->role, DeviceRole::ServoBoard);
  EXPECT_FALSE(lookupKnownDevice(0x1234, 0x5678).has_value());
  EXPECT_THROW(openRgbdSource("kinect9"), InvalidInput);
  EXPECT_THROW(openPanTiltDrive("firmata:/dev/null,pan=x"), InvalidInput);
  EXPECT_THROW(openPanTiltDrive("servo:/dev/ttyACM0"), InvalidInput);
  EXPECT_THROW(openPanTiltDrive("firmata:/dev/ttyACM-none"), DeviceError);
}

TEST(RigCheck, DiscoveryRunsOnThisMachine) {
  // Whatever is plugged in, discovery answers; on a machine without devices the lists are
  // empty and USB may be unavailable (a container), which the error string says.
  std::string usb_error;
  for (const UsbDeviceInfo& u : listUsbDevices(&usb_error)) EXPECT_FALSE(u.name.empty());
  for (const SerialPortInfo& p : listSerialPorts()) EXPECT_FALSE(p.path.empty());
  for (const CameraInfo& c : listCameras()) EXPECT_FALSE(c.spec.empty());
  std::string folder;
  const auto drivers = listOpenNi2Drivers(&folder);
  EXPECT_NE(std::find(drivers.begin(), drivers.end(), "libPS1080.so.0"), drivers.end())
      << "Debian's libopenni2-0 installs the PS1080 driver in " << folder;
}

}  // namespace
}  // namespace air::dev
