#pragma once
// A StandardFirmata board (what an Arduino runs out of the box: File > Examples > Firmata >
// StandardFirmata) as a servo bus, over a serial port. Protocol: firmata.org's protocol.md.
//
// Opening: the board resets when the port opens and then announces REPORT_VERSION (0xF9 major
// minor) and its firmware (SYSEX 0x79); a board that does not reset is asked with 0xF9 until it
// answers or startup_timeout passes. A board that did not announce its firmware is asked
// (REPORT_FIRMWARE, SYSEX 0x79; no answer is fine). Then CAPABILITY_QUERY (SYSEX 0x6B) learns which
// pins can drive servos (mode 4 in CAPABILITY_RESPONSE 0x6C). configureServo sends SERVO_CONFIG
// (SYSEX 0x70 pin minLSB minMSB maxLSB maxMSB) and SET_PIN_MODE (0xF4 pin 4); setPulse sends the
// pulse in microseconds as an analog message (0xE0|pin LSB MSB) for pins 0-15 and EXTENDED_ANALOG
// (SYSEX 0x6F pin LSB MSB) above. StandardFirmata hands the value to Servo.write(), which takes
// values of 544 and more as microseconds (less would be read as degrees: configureServo refuses).
//
// A reader thread parses what the board sends; a hang-up or I/O error marks the board lost.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "devices/servo_bus.hpp"

namespace air::dev {

class SerialPort;

struct FirmataOptions {
  int baud = 57600;              ///< StandardFirmata's rate
  double startup_timeout = 4.0;  ///< seconds for the first REPORT_VERSION (reset + bootloader)
  double query_interval = 0.5;   ///< seconds between version queries while waiting
  double reply_timeout = 1.0;    ///< seconds for the capability response
  int write_timeout_ms = 500;
};

/// What the board said about itself.
struct FirmataInfo {
  int protocol_major = 0;
  int protocol_minor = 0;
  std::string firmware;  ///< e.g. "StandardFirmata.ino" (empty if it never said)
  int firmware_major = 0;
  int firmware_minor = 0;
  /// Per pin, the modes it supports (0 input, 1 output, 2 analog, 3 PWM, 4 servo, ...).
  std::vector<std::vector<int>> pin_modes;
  bool supportsServo(int pin) const;
};

class FirmataBoard final : public ServoBus {
 public:
  /// Opens `port_path` and does the handshake above. Throws DeviceError naming the port and, on
  /// a timeout, what to check.
  explicit FirmataBoard(const std::string& port_path, FirmataOptions options = {});
  ~FirmataBoard() override;

  std::string name() const override;
  void configureServo(int pin, double min_us, double max_us) override;
  void setPulse(int pin, double microseconds) override;
  bool connected() const override;

  const FirmataInfo& info() const { return info_; }

  static constexpr std::uint8_t kReportVersion = 0xF9;
  static constexpr std::uint8_t kStartSysex = 0xF0;
  static constexpr std::uint8_t kEndSysex = 0xF7;
  static constexpr std::uint8_t kSetPinMode = 0xF4;
  static constexpr std::uint8_t kAnalogMessage = 0xE0;
  static constexpr std::uint8_t kReportFirmware = 0x79;
  static constexpr std::uint8_t kCapabilityQuery = 0x6B;
  static constexpr std::uint8_t kCapabilityResponse = 0x6C;
  static constexpr std::uint8_t kServoConfig = 0x70;
  static constexpr std::uint8_t kExtendedAnalog = 0x6F;
  static constexpr std::uint8_t kStringData = 0x71;
  static constexpr int kModeServo = 4;

 private:
  void send(const std::vector<std::uint8_t>& bytes);
  void readerMain();
  void handleMessage(const std::vector<std::uint8_t>& msg);
  std::string lostMessage() const;
  void markLost(const std::string& why);

  std::string path_;
  FirmataOptions options_;
  std::unique_ptr<SerialPort> port_;
  FirmataInfo info_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool have_version_ = false;
  bool have_capabilities_ = false;
  std::atomic<bool> lost_{false};
  std::string lost_reason_;
  std::atomic<bool> stopping_{false};
  std::mutex write_mutex_;
  std::thread reader_;
};

}  // namespace air::dev
