#pragma once
// A Pololu Maestro servo controller (Micro Maestro 6, Mini Maestro 12/18/24) as a servo bus, over
// its native USB interface (Pololu's Maestro user's guide and USB SDK, Usc protocol): vendor
// control requests, bmRequestType 0x40 (host to device, vendor, device):
//   REQUEST_SET_TARGET         0x85  wValue = target in quarter-microseconds, wIndex = channel
//   REQUEST_SET_SERVO_VARIABLE 0x84  wValue = speed, wIndex = channel (speed limit, units of
//                                    0.25 us per 10 ms; 0 = none); wIndex = channel | 0x80 sets
//                                    the acceleration instead
//   REQUEST_CLEAR_ERRORS       0x86  sent once when the board is opened
// The channel's pulse range is set in the Maestro's own settings (Maestro Control Center); the
// pulses sent here stay inside the range configureServo is given.
#include <cstdint>
#include <memory>
#include <string>

#include "devices/servo_bus.hpp"
#include "devices/usb_transport.hpp"

namespace air::dev {

class MaestroBoard final : public ServoBus {
 public:
  static constexpr std::uint16_t kVendorId = 0x1ffb;
  static constexpr std::uint16_t kMicro6 = 0x0089;
  static constexpr std::uint16_t kMini12 = 0x008a;
  static constexpr std::uint16_t kMini18 = 0x008b;
  static constexpr std::uint16_t kMini24 = 0x008c;
  static constexpr std::uint8_t kRequestTypeOut = 0x40;
  static constexpr std::uint8_t kRequestSetServoVariable = 0x84;
  static constexpr std::uint8_t kRequestSetTarget = 0x85;
  static constexpr std::uint8_t kRequestClearErrors = 0x86;
  static constexpr unsigned kTimeoutMs = 500;

  /// Talks through `transport` (clears the board's errors first). Throws DeviceError.
  explicit MaestroBoard(std::unique_ptr<UsbTransport> transport, int channels = 24);
  /// Opens the first Maestro on USB (or the one with `serial`) through libusb.
  static std::unique_ptr<MaestroBoard> open(const std::string& serial = "");

  std::string name() const override;
  void configureServo(int channel, double min_us, double max_us) override;
  void setPulse(int channel, double microseconds) override;
  void setSpeedLimit(int channel, double us_per_second) override;
  bool connected() const override;

 private:
  void request(std::uint8_t request, std::uint16_t value, std::uint16_t index);
  void checkChannel(int channel) const;

  std::unique_ptr<UsbTransport> transport_;
  int channels_;
};

}  // namespace air::dev
