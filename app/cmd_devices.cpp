// air devices: what can be opened — RGB-D cameras, servo boards, monitors — each with the name
// the other subcommands take (openni2:URI, freenect:N, firmata:PORT, maestro[:SERIAL]).
#include <iostream>
#include <memory>

#include "command.hpp"
#include "devices/device_discovery.hpp"
#include "devices/display_probe.hpp"

namespace air::app {

namespace {

struct DevicesOptions {
  std::string json;
};

std::string hex4(int v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", static_cast<unsigned>(v) & 0xFFFFu);
  return buf;
}

int run(const DevicesOptions& o) {
  nlohmann::json j;
  std::string usb_error;
  const auto usb = dev::listUsbDevices(&usb_error);
  std::cout << "RGB-D cameras:\n";
  j["cameras"] = nlohmann::json::array();
  const auto cameras = dev::listCameras();
  for (const dev::CameraInfo& c : cameras) {
    std::cout << "  " << c.spec << "  " << c.description << "\n";
    j["cameras"].push_back({{"spec", c.spec}, {"description", c.description}});
  }
  if (cameras.empty()) std::cout << "  none\n";
  std::cout << "  (openni2:Dummy is OpenNI's test device; any .oni file opens as a camera too)\n";

  std::cout << "Servo boards:\n";
  j["servo_boards"] = nlohmann::json::array();
  int boards = 0;
  for (const dev::SerialPortInfo& p : dev::listSerialPorts()) {
    const bool known = !p.board.empty();
    std::cout << "  firmata:" << p.path << "  " << (known ? p.board : p.description)
              << (p.usb_vendor >= 0
                      ? " (USB " + hex4(p.usb_vendor) + ":" + hex4(p.usb_product) + ")"
                      : std::string())
              << (p.accessible ? "" : "  [no permission: join the dialout group]") << "\n";
    j["servo_boards"].push_back({{"spec", "firmata:" + p.path},
                                 {"description", known ? p.board : p.description},
                                 {"accessible", p.accessible}});
    ++boards;
  }
  for (const dev::UsbDeviceInfo& u : usb)
    if (u.driver == std::string("maestro")) {
      std::cout << "  maestro  " << u.name << " at " << u.node
                << (u.accessible ? "" : "  [no permission: install AIR's udev rules]") << "\n";
      j["servo_boards"].push_back(
          {{"spec", "maestro"}, {"description", u.name}, {"accessible", u.accessible}});
      ++boards;
    }
  if (boards == 0) std::cout << "  none\n";

  std::cout << "USB devices AIR knows:\n";
  j["usb"] = nlohmann::json::array();
  for (const dev::UsbDeviceInfo& u : usb) {
    std::cout << "  " << hex4(u.vendor) << ":" << hex4(u.product) << "  " << u.name << " at "
              << u.node << (u.accessible ? "" : "  [no permission]") << "\n";
    j["usb"].push_back({{"id", hex4(u.vendor) + ":" + hex4(u.product)},
                        {"name", u.name},
                        {"node", u.node},
                        {"accessible", u.accessible}});
  }
  if (usb.empty())
    std::cout << "  none" << (usb_error.empty() ? "" : " (" + usb_error + ")") << "\n";

  const dev::DisplayInfo d = dev::probeDisplay();
  std::cout << "Monitors" << (d.display.empty() ? "" : " on " + d.display) << ":\n";
  j["monitors"] = nlohmann::json::array();
  for (std::size_t i = 0; i < d.monitors.size(); ++i) {
    const dev::MonitorInfo& m = d.monitors[i];
    std::cout << "  " << i << ": \"" << m.name << "\" " << m.width << "x" << m.height
              << (m.refresh_hz > 0 ? " @ " + std::to_string(m.refresh_hz) + " Hz" : std::string())
              << " at (" << m.x << ", " << m.y << ")" << (m.primary ? " primary" : "") << "\n";
    j["monitors"].push_back({{"index", i},
                             {"name", m.name},
                             {"width", m.width},
                             {"height", m.height},
                             {"primary", m.primary}});
  }
  if (!d.available) std::cout << "  none (" << d.error << ")\n";
  writeJson(o.json, j);
  return 0;
}

void attach(CLI::App& sub, Action& chosen) {
  auto o = std::make_shared<DevicesOptions>();
  addJsonOption(sub, o->json);
  sub.callback([o, &chosen] { chosen = [o] { return run(*o); }; });
}

}  // namespace

Command devicesCommand() {
  return {"devices",
          "List the RGB-D cameras, servo boards and monitors that can be opened, by the names "
          "the other subcommands take",
          attach};
}

}  // namespace air::app
