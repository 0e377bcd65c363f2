#include "devices/device_discovery.hpp"

#include <libserialport.h>
#include <libusb.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "devices/freenect_source.hpp"
#include "devices/openni2_source.hpp"

namespace air::dev {

namespace {

namespace fs = std::filesystem;

std::string hex4(unsigned v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", v & 0xFFFFu);
  return buf;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::vector<UsbDeviceInfo> listUsbDevices(std::string* usb_error) {
  std::vector<UsbDeviceInfo> out;
  libusb_context* ctx = nullptr;
  if (const int r = libusb_init(&ctx); r != 0) {
    if (usb_error != nullptr) *usb_error = std::string("libusb: ") + libusb_error_name(r);
    return out;
  }
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  if (n < 0 && usb_error != nullptr)
    *usb_error = std::string("libusb: ") + libusb_error_name(static_cast<int>(n));
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(list[i], &d) != 0) continue;
    const auto known = lookupKnownDevice(d.idVendor, d.idProduct);
    if (!known) continue;
    UsbDeviceInfo u;
    u.vendor = d.idVendor;
    u.product = d.idProduct;
    u.bus = libusb_get_bus_number(list[i]);
    u.address = libusb_get_device_address(list[i]);
    u.name = known->name;
    u.role = known->role;
    u.driver = known->driver;
    char node[64];
    std::snprintf(node, sizeof node, "/dev/bus/usb/%03d/%03d", u.bus, u.address);
    u.node = node;
    u.accessible = ::access(node, R_OK | W_OK) == 0;
    out.push_back(u);
  }
  if (n >= 0) libusb_free_device_list(list, 1);
  libusb_exit(ctx);
  return out;
}

std::vector<SerialPortInfo> listSerialPorts() {
  std::vector<SerialPortInfo> out;
  sp_port** ports = nullptr;
  if (sp_list_ports(&ports) != SP_OK) return out;
  for (int i = 0; ports[i] != nullptr; ++i) {
    SerialPortInfo p;
    p.path = sp_get_port_name(ports[i]);
    // sysfs lists platform UARTs a container (or a machine) has no node for.
    if (::access(p.path.c_str(), F_OK) != 0) continue;
    const char* desc = sp_get_port_description(ports[i]);
    p.description = desc != nullptr ? desc : "";
    if (sp_get_port_transport(ports[i]) == SP_TRANSPORT_USB) {
      int vid = -1, pid = -1;
      if (sp_get_port_usb_vid_pid(ports[i], &vid, &pid) == SP_OK) {
        p.usb_vendor = vid;
        p.usb_product = pid;
        if (const auto k =
                lookupKnownDevice(static_cast<std::uint16_t>(vid), static_cast<std::uint16_t>(pid)))
          p.board = k->name;
      }
    }
    p.accessible = ::access(p.path.c_str(), R_OK | W_OK) == 0;
    out.push_back(p);
  }
  sp_free_port_list(ports);
  return out;
}

std::vector<CameraInfo> listCameras() {
  std::vector<CameraInfo> out;
  try {
    for (const OpenNi2DeviceInfo& d : OpenNi2Source::listDevices())
      out.push_back({"openni2:" + d.uri, "OpenNI2: " + d.vendor + " " + d.name + " (USB " +
                                             hex4(static_cast<unsigned>(d.usb_vendor_id)) + ":" +
                                             hex4(static_cast<unsigned>(d.usb_product_id)) + ")"});
  } catch (const std::exception&) {
    // OpenNI2 not starting is reported by `air doctor`; here it just finds nothing.
  }
  int index = 0;
  for (const std::string& serial : FreenectSource::listSerials())
    out.push_back({"freenect:" + (serial.empty() ? std::to_string(index) : serial),
                   "libfreenect: Kinect 360 #" + std::to_string(index++) +
                       (serial.empty() ? "" : " serial " + serial)});
  return out;
}

std::vector<UdevCoverage> checkUdevRules(std::vector<std::string> dirs) {
  if (dirs.empty())
    dirs = {"/etc/udev/rules.d", "/run/udev/rules.d", "/lib/udev/rules.d", "/usr/lib/udev/rules.d"};
  // Every (vendor, product) a rule names, per file; a rule without a product covers the vendor.
  struct Rule {
    std::string vendor, product, file;
  };
  std::vector<Rule> rules;
  const std::regex vendor_re(R"re(idVendor\}?\s*==\s*"([0-9a-fA-F]{4})")re");
  const std::regex product_re(R"re(idProduct\}?\s*==\s*"([0-9a-fA-F]{4})")re");
  for (const std::string& dir : dirs) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      if (entry.path().extension() != ".rules") continue;
      std::ifstream in(entry.path());
      std::string line;
      while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::smatch v, p;
        if (!std::regex_search(line, v, vendor_re)) continue;
        const bool has_product = std::regex_search(line, p, product_re);
        rules.push_back({lower(v[1]), has_product ? lower(p[1]) : "", entry.path().string()});
      }
    }
  }
  std::vector<UdevCoverage> out;
  for (const KnownDevice& d : knownDevices()) {
    if (d.role == DeviceRole::Companion) continue;
    UdevCoverage c;
    c.family = d.family;
    c.device = std::string(d.name) + " (" + hex4(d.vendor) + ":" +
               (d.product == 0 ? std::string("*") : hex4(d.product)) + ")";
    for (const Rule& r : rules)
      if (r.vendor == hex4(d.vendor) &&
          (r.product.empty() || (d.product != 0 && r.product == hex4(d.product)))) {
        c.rule_file = r.file;
        break;
      }
    out.push_back(c);
  }
  return out;
}

std::vector<std::string> listOpenNi2Drivers(std::string* folder) {
  std::vector<std::string> out;
  // Where Debian's libOpenNI2 looks: <its own folder>/OpenNI2/Drivers.
  const std::vector<std::string> candidates = {"/usr/lib/x86_64-linux-gnu/OpenNI2/Drivers",
                                               "/usr/lib/aarch64-linux-gnu/OpenNI2/Drivers",
                                               "/usr/lib/OpenNI2/Drivers"};
  for (const std::string& dir : candidates) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    if (folder != nullptr) *folder = dir;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("lib", 0) == 0 && name.size() > 5 &&
          name.compare(name.size() - 5, 5, ".so.0") == 0)
        out.push_back(name);
    }
    break;
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace air::dev
