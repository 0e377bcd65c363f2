#pragma once
// A StandardFirmata board on the other end of a pseudo-terminal pair: a thread reads the master
// side and speaks Firmata's bytes (protocol.md) as StandardFirmata 2.5 does — answers
// REPORT_VERSION (0xF9) and REPORT_FIRMWARE (SYSEX 0x79), CAPABILITY_QUERY (SYSEX 0x6B) with a
// CAPABILITY_RESPONSE (0x6C) for its pins; applies SERVO_CONFIG (SYSEX 0x70), SET_PIN_MODE
// (0xF4) and analog / EXTENDED_ANALOG (SYSEX 0x6F) writes to servo pins the way its
// Servo.write() does (values of 544 and more are microseconds, constrained to the pin's
// configured pulse range). The driver under test opens slavePath() as it would /dev/ttyACM0.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace air::dev::testing {

struct SimulatedBoard {
  int pins = 20;  ///< an Uno: D0-D13, A0-A5
  std::set<int> servo_pins{2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13};
  bool answer_version = true;
  bool answer_firmware = true;
  bool answer_capabilities = true;
  int protocol_major = 2, protocol_minor = 5;
  std::string firmware = "StandardFirmata.ino";
  int firmware_major = 2, firmware_minor = 5;
};

struct ServoWrite {
  int pin = 0;
  int value = 0;     ///< as received
  int pulse_us = 0;  ///< what the servo gets after Servo.write()'s constraint
  std::chrono::steady_clock::time_point when;
};

class FirmataSimulator {
 public:
  explicit FirmataSimulator(SimulatedBoard board = {});
  ~FirmataSimulator();
  FirmataSimulator(const FirmataSimulator&) = delete;
  FirmataSimulator& operator=(const FirmataSimulator&) = delete;

  const std::string& slavePath() const { return slave_path_; }
  /// Every byte the host sent, in order.
  std::vector<std::uint8_t> received() const;
  void clearReceived();
  std::vector<ServoWrite> servoWrites() const;
  /// Pin mode as the board holds it (-1: never set).
  int pinMode(int pin) const;
  /// SERVO_CONFIG range of a pin ({0, 0} if never configured).
  std::pair<int, int> servoRange(int pin) const;
  /// Waits until at least `count` bytes arrived in total; false on timeout.
  bool waitForBytes(std::size_t count, double timeout_seconds) const;
  /// Closes the master side: to the host the board is gone (a pulled USB cable).
  void hangUp();

 private:
  void run();
  void handle(const std::vector<std::uint8_t>& msg);
  void reply(const std::vector<std::uint8_t>& bytes);
  void servoWrite(int pin, int value);

  SimulatedBoard board_;
  int master_ = -1;
  int slave_keepalive_ = -1;
  std::string slave_path_;
  int wake_[2] = {-1, -1};
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::vector<std::uint8_t> received_;
  std::vector<ServoWrite> writes_;
  std::map<int, int> modes_;
  std::map<int, std::pair<int, int>> ranges_;
  std::thread thread_;
};

}  // namespace air::dev::testing
