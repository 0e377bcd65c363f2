#include "devices/firmata_board.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "devices/serial_port.hpp"
#include "geometry/errors.hpp"
#include "ports/device_ports.hpp"

namespace air::dev {

namespace {

using Clock = std::chrono::steady_clock;

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// Bytes 0x80 and up start a message; the data bytes after a command are 7-bit.
int dataBytesAfter(std::uint8_t command) {
  if (command >= 0x80 && command < 0xF0) {
    const std::uint8_t high = command & 0xF0;
    if (high == 0xC0 || high == 0xD0) return 1;  // report analog / report digital
    return 2;                                    // analog, digital, and the rest of 0x80-0xEF
  }
  if (command == 0xF4 || command == 0xF9) return 2;  // set pin mode, report version
  return 0;                                          // 0xFF reset and unknown real-time bytes
}

}  // namespace

bool FirmataInfo::supportsServo(int pin) const {
  if (pin < 0 || pin >= static_cast<int>(pin_modes.size())) return false;
  for (int m : pin_modes[static_cast<std::size_t>(pin)])
    if (m == FirmataBoard::kModeServo) return true;
  return false;
}

FirmataBoard::FirmataBoard(const std::string& port_path, FirmataOptions options)
    : path_(port_path), options_(options) {
  port_ = std::make_unique<SerialPort>(port_path, options_.baud);
  reader_ = std::thread([this] { readerMain(); });
  try {
    // The version announcement after the reset, or an answer to our query.
    const auto deadline = Clock::now() + seconds(options_.startup_timeout);
    std::unique_lock<std::mutex> lock(mutex_);
    // A board that resets on open needs its bootloader time before it hears anything.
    auto next_query = Clock::now() + seconds(std::min(options_.query_interval, 0.25));
    while (!have_version_ && !lost_) {
      const auto now = Clock::now();
      if (now >= deadline)
        throw DeviceError(path_ + ": no answer to Firmata's version query within " +
                          std::to_string(options_.startup_timeout).substr(0, 3) +
                          " s (is StandardFirmata uploaded to the board, at " +
                          std::to_string(options_.baud) + " baud? See README, Hardware)");
      if (now >= next_query) {
        lock.unlock();
        send({kReportVersion});
        lock.lock();
        next_query = now + seconds(options_.query_interval);
      }
      changed_.wait_until(lock, std::min(deadline, next_query));
    }
    if (lost_) throw DeviceError(lost_reason_);
    // The firmware's name, for messages; firmwares that do not answer are still usable.
    if (info_.firmware.empty()) {
      lock.unlock();
      send({kStartSysex, kReportFirmware, kEndSysex});
      lock.lock();
      const auto name_deadline = Clock::now() + seconds(options_.reply_timeout);
      while (info_.firmware.empty() && !lost_ &&
             changed_.wait_until(lock, name_deadline) != std::cv_status::timeout) {
      }
    }
    if (lost_) throw DeviceError(lost_reason_);
    lock.unlock();
    send({kStartSysex, kCapabilityQuery, kEndSysex});
    lock.lock();
    const auto reply_deadline = Clock::now() + seconds(options_.reply_timeout);
    while (!have_capabilities_ && !lost_)
      if (changed_.wait_until(lock, reply_deadline) == std::cv_status::timeout &&
          !have_capabilities_)
        throw DeviceError(path_ + ": Firmata " + std::to_string(info_.protocol_major) + "." +
                          std::to_string(info_.protocol_minor) +
                          " board did not answer the capability query within " +
                          std::to_string(options_.reply_timeout).substr(0, 3) +
                          " s (StandardFirmata 2.3 or newer answers it)");
    if (lost_) throw DeviceError(lost_reason_);
  } catch (...) {
    stopping_ = true;
    port_->interrupt();
    reader_.join();
    throw;
  }
}

FirmataBoard::~FirmataBoard() {
  stopping_ = true;
  port_->interrupt();
  if (reader_.joinable()) reader_.join();
}

std::string FirmataBoard::name() const {
  std::ostringstream s;
  s << (info_.firmware.empty() ? std::string("Firmata") : info_.firmware) << " (protocol "
    << info_.protocol_major << "." << info_.protocol_minor << ") on " << path_;
  return s.str();
}

bool FirmataBoard::connected() const {
  return !lost_;
}

std::string FirmataBoard::lostMessage() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return lost_reason_.empty() ? path_ + ": board lost" : lost_reason_;
}

void FirmataBoard::markLost(const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!lost_) lost_reason_ = why;
    lost_ = true;
  }
  changed_.notify_all();
}

void FirmataBoard::send(const std::vector<std::uint8_t>& bytes) {
  if (lost_) throw DeviceError(lostMessage());
  std::lock_guard<std::mutex> lock(write_mutex_);
  try {
    port_->write(bytes.data(), bytes.size(), options_.write_timeout_ms);
  } catch (const DeviceError& e) {
    markLost(e.what());
    throw;
  }
}

void FirmataBoard::configureServo(int pin, double min_us, double max_us) {
  // Servo.write() takes values below 544 as degrees; pulses go over the wire as 14 bits.
  if (!(min_us >= 544.0) || !(max_us > min_us) || max_us > 16383.0)
    throw InvalidInput(path_ + ": servo pulse range [" + std::to_string(min_us) + ", " +
                       std::to_string(max_us) +
                       "] us is not usable with StandardFirmata (needs 544 <= min < max)");
  if (pin < 0 || pin > 127)
    throw InvalidInput(path_ + ": pin " + std::to_string(pin) + " is not a Firmata pin (0-127)");
  if (!info_.supportsServo(pin)) {
    std::string servo_pins;
    for (int p = 0; p < static_cast<int>(info_.pin_modes.size()); ++p)
      if (info_.supportsServo(p)) servo_pins += (servo_pins.empty() ? "" : " ") + std::to_string(p);
    throw DeviceError(path_ + ": pin " + std::to_string(pin) +
                      " cannot drive a servo on this board (servo pins: " +
                      (servo_pins.empty() ? std::string("none") : servo_pins) + ")");
  }
  const auto lo = static_cast<int>(std::lround(min_us));
  const auto hi = static_cast<int>(std::lround(max_us));
  const auto p = static_cast<std::uint8_t>(pin);
  send({kStartSysex, kServoConfig, p, static_cast<std::uint8_t>(lo & 0x7F),
        static_cast<std::uint8_t>((lo >> 7) & 0x7F), static_cast<std::uint8_t>(hi & 0x7F),
        static_cast<std::uint8_t>((hi >> 7) & 0x7F), kEndSysex});
  send({kSetPinMode, p, static_cast<std::uint8_t>(kModeServo)});
}

void FirmataBoard::setPulse(int pin, double microseconds) {
  const auto v = static_cast<int>(std::lround(microseconds));
  if (v < 544 || v > 16383 || pin < 0 || pin > 127)
    throw InvalidInput(path_ + ": pulse " + std::to_string(v) + " us on pin " +
                       std::to_string(pin) + " cannot be sent");
  const auto lsb = static_cast<std::uint8_t>(v & 0x7F);
  const auto msb = static_cast<std::uint8_t>((v >> 7) & 0x7F);
  if (pin <= 15)
    send({static_cast<std::uint8_t>(kAnalogMessage | pin), lsb, msb});
  else
    send({kStartSysex, kExtendedAnalog, static_cast<std::uint8_t>(pin), lsb, msb, kEndSysex});
}

void FirmataBoard::handleMessage(const std::vector<std::uint8_t>& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (msg[0] == kReportVersion && msg.size() == 3) {
    info_.protocol_major = msg[1];
    info_.protocol_minor = msg[2];
    have_version_ = true;
  } else if (msg[0] == kStartSysex && msg.size() >= 3) {
    const std::uint8_t cmd = msg[1];
    const std::size_t end = msg.size() - 1;  // index of 0xF7
    if (cmd == kReportFirmware && end >= 4) {
      info_.firmware_major = msg[2];
      info_.firmware_minor = msg[3];
      info_.firmware.clear();
      for (std::size_t i = 4; i + 1 < end; i += 2)
        info_.firmware += static_cast<char>(msg[i] | (msg[i + 1] << 7));
    } else if (cmd == kCapabilityResponse) {
      info_.pin_modes.clear();
      std::vector<int> modes;
      for (std::size_t i = 2; i < end; ++i) {
        if (msg[i] == 0x7F) {
          info_.pin_modes.push_back(modes);
          modes.clear();
        } else if (i + 1 < end) {
          modes.push_back(msg[i]);
          ++i;  // skip the resolution
        }
      }
      have_capabilities_ = true;
    }
  }
  changed_.notify_all();
}

void FirmataBoard::readerMain() {
  std::vector<std::uint8_t> msg;
  int expected = 0;  // data bytes still expected for a short message
  bool in_sysex = false;
  std::uint8_t buf[256];
  while (!stopping_) {
    std::size_t n = 0;
    try {
      n = port_->read(buf, sizeof buf, 100);
    } catch (const DeviceError& e) {
      markLost(e.what());
      return;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t b = buf[i];
      if (in_sysex) {
        msg.push_back(b);
        if (b == kEndSysex) {
          in_sysex = false;
          handleMessage(msg);
          msg.clear();
        }
        continue;
      }
      if (b == kStartSysex) {
        in_sysex = true;
        msg.assign(1, b);
      } else if (b >= 0x80) {
        msg.assign(1, b);
        expected = dataBytesAfter(b);
        if (expected == 0) msg.clear();
      } else if (expected > 0) {
        msg.push_back(b);
        if (--expected == 0) {
          handleMessage(msg);
          msg.clear();
        }
      }
    }
  }
}

}  // namespace air::dev
