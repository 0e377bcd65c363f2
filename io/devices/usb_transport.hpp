#pragma once
// The seam between a USB device's protocol and libusb: vendor control transfers. The Maestro
// driver speaks through it; LibusbTransport is the real one, and tests record the requests.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace air::dev {

class UsbTransport {
 public:
  virtual ~UsbTransport() = default;
  /// The device, e.g. "USB 1ffb:0089 (Pololu Micro Maestro 6) serial 00012345 at bus 1 port 4".
  virtual std::string name() const = 0;
  /// One control transfer (bmRequestType, bRequest, wValue, wIndex, data stage); returns the
  /// bytes transferred. Throws DeviceError naming the device; lost() is true afterwards when the
  /// device is gone.
  virtual int controlTransfer(std::uint8_t request_type, std::uint8_t request, std::uint16_t value,
                              std::uint16_t index, std::uint8_t* data, std::uint16_t length,
                              unsigned timeout_ms) = 0;
  virtual bool lost() const = 0;
};

/// Opens the first device with `vendor_id` and one of `product_ids` (and `serial`, when not
/// empty) through libusb. Throws DeviceError saying what was found instead and how to fix
/// permissions (the udev rules).
std::unique_ptr<UsbTransport> openLibusbDevice(std::uint16_t vendor_id,
                                               const std::vector<std::uint16_t>& product_ids,
                                               const std::string& what,
                                               const std::string& serial = "");

}  // namespace air::dev
