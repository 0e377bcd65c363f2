#include "devices/usb_transport.hpp"

#include <libusb.h>

#include <algorithm>
#include <atomic>
#include <cstdio>

#include "ports/device_ports.hpp"

namespace air::dev {

namespace {

std::string hex4(unsigned v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", v & 0xFFFFu);
  return buf;
}

class LibusbTransport final : public UsbTransport {
 public:
  LibusbTransport(libusb_context* ctx, libusb_device_handle* handle, std::string name)
      : ctx_(ctx), handle_(handle), name_(std::move(name)) {}
  ~LibusbTransport() override {
    libusb_close(handle_);
    libusb_exit(ctx_);
  }
  std::string name() const override { return name_; }
  bool lost() const override { return lost_; }
  int controlTransfer(std::uint8_t request_type, std::uint8_t request, std::uint16_t value,
                      std::uint16_t index, std::uint8_t* data, std::uint16_t length,
                      unsigned timeout_ms) override {
    const int r = libusb_control_transfer(handle_, request_type, request, value, index, data,
                                          length, timeout_ms);
    if (r >= 0) return r;
    if (r == LIBUSB_ERROR_NO_DEVICE || r == LIBUSB_ERROR_IO || r == LIBUSB_ERROR_PIPE) lost_ = true;
    throw DeviceError(name_ + ": control request 0x" + hex4(request).substr(2) + " failed (" +
                      libusb_error_name(r) + ")" +
                      (lost_ ? std::string(": the device is gone") : std::string()));
  }

 private:
  libusb_context* ctx_;
  libusb_device_handle* handle_;
  std::string name_;
  std::atomic<bool> lost_{false};
};

}  // namespace

std::unique_ptr<UsbTransport> openLibusbDevice(std::uint16_t vendor_id,
                                               const std::vector<std::uint16_t>& product_ids,
                                               const std::string& what, const std::string& serial) {
  libusb_context* ctx = nullptr;
  const int init = libusb_init(&ctx);
  if (init != 0)
    throw DeviceError(what + ": USB is not available here (libusb: " +
                      std::string(libusb_error_name(init)) + ")");
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  std::string permission_problem;
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(list[i], &d) != 0 || d.idVendor != vendor_id) continue;
    if (std::find(product_ids.begin(), product_ids.end(), d.idProduct) == product_ids.end())
      continue;
    const std::string id = hex4(d.idVendor) + ":" + hex4(d.idProduct);
    const std::string where = "bus " + std::to_string(libusb_get_bus_number(list[i])) + " device " +
                              std::to_string(libusb_get_device_address(list[i]));
    libusb_device_handle* h = nullptr;
    const int r = libusb_open(list[i], &h);
    if (r != 0) {
      permission_problem = what;
      permission_problem += " (USB " + id;
      permission_problem += " at " + where;
      permission_problem += ") cannot be opened (";
      permission_problem += libusb_error_name(r);
      permission_problem += "): install AIR's udev rules (see README, Hardware) and replug it";
      continue;
    }
    std::string dev_serial;
    if (d.iSerialNumber != 0) {
      unsigned char buf[128] = {};
      if (libusb_get_string_descriptor_ascii(h, d.iSerialNumber, buf, sizeof buf) > 0)
        dev_serial = reinterpret_cast<const char*>(buf);
    }
    if (!serial.empty() && dev_serial != serial) {
      libusb_close(h);
      continue;
    }
    libusb_free_device_list(list, 1);
    std::string name = "USB " + id;
    name += " (" + what + ")";
    if (!dev_serial.empty()) name += " serial " + dev_serial;
    name += " at " + where;
    return std::make_unique<LibusbTransport>(ctx, h, name);
  }
  if (n >= 0) libusb_free_device_list(list, 1);
  libusb_exit(ctx);
  if (!permission_problem.empty()) throw DeviceError(permission_problem);
  throw DeviceError("no " + what + " found (USB vendor " + hex4(vendor_id) +
                    (serial.empty() ? std::string() : ", serial " + serial) +
                    "): is it plugged in? `air devices` lists what is");
}

}  // namespace air::dev
