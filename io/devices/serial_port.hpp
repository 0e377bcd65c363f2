#pragma once
// A serial port opened and configured through libserialport (8N1, no flow control, raw; a
// pseudo-terminal, which libserialport 0.1.1 does not list, gets the same termios setup), with
// byte I/O on its file descriptor so that a lost device (a USB adapter pulled out, the other end
// of a pseudo-terminal closed) is told apart from silence: read() returns 0 on a timeout and
// throws DeviceError on hang-up or I/O error.
#include <cstddef>
#include <cstdint>
#include <string>

struct sp_port;

namespace air::dev {

class SerialPort {
 public:
  /// Opens `path` (e.g. /dev/ttyACM0) at `baud`. Throws DeviceError naming the port and what to
  /// do (missing port, no permission: the dialout group).
  SerialPort(const std::string& path, int baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  const std::string& path() const { return path_; }
  /// Writes all of `data` within `timeout_ms`. Throws DeviceError when it cannot.
  void write(const std::uint8_t* data, std::size_t size, int timeout_ms);
  /// Reads what is there, waiting up to `timeout_ms` for the first byte; 0 on timeout.
  std::size_t read(std::uint8_t* data, std::size_t capacity, int timeout_ms);
  /// Unblocks a read() waiting in another thread (it returns 0) and makes later reads return 0.
  void interrupt();

 private:
  std::string path_;
  sp_port* port_ = nullptr;
  int fd_ = -1;
  int wake_pipe_[2] = {-1, -1};
};

}  // namespace air::dev
