#include "firmata_simulator.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace air::dev::testing {

FirmataSimulator::FirmataSimulator(SimulatedBoard board) : board_(std::move(board)) {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0)
    throw std::runtime_error("posix_openpt failed");
  slave_path_ = ::ptsname(master_);
  // Raw from the start, so nothing the host sends is echoed back before it configures the port;
  // keeping one slave descriptor open also means the host closing its side is no hang-up here.
  slave_keepalive_ = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY);
  termios t{};
  ::tcgetattr(slave_keepalive_, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(slave_keepalive_, TCSANOW, &t);
  if (::pipe(wake_) != 0) throw std::runtime_error("pipe failed");
  thread_ = std::thread([this] { run(); });
}

FirmataSimulator::~FirmataSimulator() {
  stop_ = true;
  [[maybe_unused]] const ssize_t n = ::write(wake_[1], "x", 1);
  thread_.join();
  if (master_ >= 0) ::close(master_);
  ::close(slave_keepalive_);
  ::close(wake_[0]);
  ::close(wake_[1]);
}

void FirmataSimulator::hangUp() {
  std::lock_guard<std::mutex> lock(mutex_);
  ::close(slave_keepalive_);
  slave_keepalive_ = ::open("/dev/null", O_RDONLY);
  ::close(master_);
  master_ = -1;
}

std::vector<std::uint8_t> FirmataSimulator::received() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return received_;
}

void FirmataSimulator::clearReceived() {
  std::lock_guard<std::mutex> lock(mutex_);
  received_.clear();
  writes_.clear();
}

std::vector<ServoWrite> FirmataSimulator::servoWrites() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return writes_;
}

int FirmataSimulator::pinMode(int pin) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = modes_.find(pin);
  return it == modes_.end() ? -1 : it->second;
}

std::pair<int, int> FirmataSimulator::servoRange(int pin) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = ranges_.find(pin);
  return it == ranges_.end() ? std::pair<int, int>{0, 0} : it->second;
}

bool FirmataSimulator::waitForBytes(std::size_t count, double timeout_seconds) const {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (received_.size() >= count) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

void FirmataSimulator::reply(const std::vector<std::uint8_t>& bytes) {
  if (master_ < 0) return;
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(master_, bytes.data() + done, bytes.size() - done);
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

void FirmataSimulator::servoWrite(int pin, int value) {
  // StandardFirmata: analogWriteCallback -> servos[pin].write(value) for pins in servo mode.
  if (modes_.count(pin) == 0 || modes_[pin] != 4) return;
  int pulse = value;
  if (value < 544) {  // Servo.write(): degrees, mapped onto the pulse range
    const auto [lo, hi] = ranges_.count(pin) ? ranges_[pin] : std::pair<int, int>{544, 2400};
    pulse = lo + (hi - lo) * std::clamp(value, 0, 180) / 180;
  }
  if (ranges_.count(pin)) pulse = std::clamp(pulse, ranges_[pin].first, ranges_[pin].second);
  writes_.push_back({pin, value, pulse, std::chrono::steady_clock::now()});
}

void FirmataSimulator::handle(const std::vector<std::uint8_t>& m) {
  std::vector<std::uint8_t> out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::uint8_t cmd = m[0];
    if (cmd == 0xF9 && board_.answer_version) {
      out = {0xF9, static_cast<std::uint8_t>(board_.protocol_major),
             static_cast<std::uint8_t>(board_.protocol_minor)};
    } else if (cmd == 0xF4 && m.size() == 3) {
      modes_[m[1]] = m[2];
    } else if ((cmd & 0xF0) == 0xE0 && m.size() == 3) {
      servoWrite(cmd & 0x0F, m[1] | (m[2] << 7));
    } else if (cmd == 0xF0 && m.size() >= 3) {
      const std::uint8_t sysex = m[1];
      if (sysex == 0x79 && board_.answer_firmware) {
        out = {0xF0, 0x79, static_cast<std::uint8_t>(board_.firmware_major),
               static_cast<std::uint8_t>(board_.firmware_minor)};
        for (char c : board_.firmware) {
          out.push_back(static_cast<std::uint8_t>(c & 0x7F));
          out.push_back(static_cast<std::uint8_t>((c >> 7) & 0x7F));
        }
        out.push_back(0xF7);
      } else if (sysex == 0x6B && board_.answer_capabilities) {
        out = {0xF0, 0x6C};
        for (int pin = 0; pin < board_.pins; ++pin) {
          if (pin >= 2) out.insert(out.end(), {0, 1, 1, 1});           // input, output
          if (pin >= board_.pins - 6) out.insert(out.end(), {2, 10});  // analog, 10 bits
          if (pin == 3 || pin == 5 || pin == 6 || pin == 9 || pin == 10 || pin == 11)
            out.insert(out.end(), {3, 8});                                   // PWM
          if (board_.servo_pins.count(pin)) out.insert(out.end(), {4, 14});  // servo
          out.push_back(0x7F);
        }
        out.push_back(0xF7);
      } else if (sysex == 0x70 && m.size() == 8) {  // SERVO_CONFIG pin min max
        const int pin = m[2];
        if (board_.servo_pins.count(pin)) {
          ranges_[pin] = {m[3] | (m[4] << 7), m[5] | (m[6] << 7)};
          modes_[pin] = 4;  // StandardFirmata attaches the servo and sets the mode
        }
      } else if (sysex == 0x6F && m.size() >= 5) {  // EXTENDED_ANALOG pin value...
        int value = 0;
        for (std::size_t i = 3; i + 1 < m.size(); ++i) value |= m[i] << (7 * (i - 3));
        servoWrite(m[2], value);
      }
    }
  }
  if (!out.empty()) reply(out);
}

void FirmataSimulator::run() {
  std::vector<std::uint8_t> msg;
  int expected = 0;
  bool in_sysex = false;
  std::uint8_t buf[256];
  while (!stop_) {
    int fd;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fd = master_;
    }
    if (fd < 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    pollfd p[2] = {{fd, POLLIN, 0}, {wake_[0], POLLIN, 0}};
    if (::poll(p, 2, 20) <= 0 || (p[1].revents & POLLIN)) continue;
    if ((p[0].revents & POLLIN) == 0) {
      // No slave open yet (POLLHUP on a fresh pty): wait for the host.
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) continue;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      received_.insert(received_.end(), buf, buf + n);
    }
    for (ssize_t i = 0; i < n; ++i) {
      const std::uint8_t b = buf[i];
      if (in_sysex) {
        msg.push_back(b);
        if (b == 0xF7) {
          in_sysex = false;
          handle(msg);
        }
      } else if (b == 0xF0) {
        in_sysex = true;
        msg.assign(1, b);
      } else if (b >= 0x80) {
        msg.assign(1, b);
        const std::uint8_t high = b & 0xF0;
        expected = (b == 0xF9) ? 0 : (high == 0xC0 || high == 0xD0) ? 1 : (b == 0xFF) ? 0 : 2;
        if (expected == 0) handle(msg);
      } else if (expected > 0) {
        msg.push_back(b);
        if (--expected == 0) handle(msg);
      }
    }
  }
}

}  // namespace air::dev::testing
