#include "devices/serial_port.hpp"

#include <fcntl.h>
#include <libserialport.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "ports/device_ports.hpp"

namespace air::dev {

namespace {

std::string spError(const std::string& path, const char* what) {
  std::string msg = path + ": " + what;
  char* last = sp_last_error_message();
  if (last != nullptr) {
    msg += ": ";
    msg += last;
    sp_free_error_message(last);
  }
  return msg;
}

speed_t posixBaud(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    default:
      return B0;
  }
}

}  // namespace

SerialPort::SerialPort(const std::string& path, int baud) : path_(path) {
  if (::access(path.c_str(), F_OK) != 0)
    throw DeviceError(path +
                      ": no such serial port (is the board plugged in? `air devices` lists "
                      "the ports)");
  if (::access(path.c_str(), R_OK | W_OK) != 0)
    throw DeviceError(path +
                      ": permission denied (add yourself to the dialout group: sudo "
                      "usermod -aG dialout $USER, then log in again)");
  if (::pipe(wake_pipe_) != 0) throw DeviceError(path + ": cannot create a pipe");
  if (sp_get_port_by_name(path.c_str(), &port_) == SP_OK) {
    if (sp_open(port_, SP_MODE_READ_WRITE) != SP_OK) {
      const std::string msg = spError(path, "cannot be opened");
      sp_free_port(port_);
      port_ = nullptr;
      throw DeviceError(msg);
    }
    const bool configured =
        sp_set_baudrate(port_, baud) == SP_OK && sp_set_bits(port_, 8) == SP_OK &&
        sp_set_parity(port_, SP_PARITY_NONE) == SP_OK && sp_set_stopbits(port_, 1) == SP_OK &&
        sp_set_flowcontrol(port_, SP_FLOWCONTROL_NONE) == SP_OK;
    if (!configured || sp_get_port_handle(port_, &fd_) != SP_OK || fd_ < 0) {
      const std::string msg =
          spError(path, ("cannot be configured (8N1, " + std::to_string(baud) + " baud)").c_str());
      sp_close(port_);
      sp_free_port(port_);
      port_ = nullptr;
      throw DeviceError(msg);
    }
  } else {
    // libserialport (0.1.1) knows only ports that sysfs lists (ttyACM, ttyUSB, ttyS); a
    // pseudo-terminal (a simulated board, a socat link) gets the same 8N1 raw setup by hand.
    fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    termios t{};
    if (fd_ < 0 || ::isatty(fd_) == 0 || ::tcgetattr(fd_, &t) != 0) {
      if (fd_ >= 0) ::close(fd_);
      fd_ = -1;
      throw DeviceError(path + ": not a serial port");
    }
    ::cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
    if (const speed_t b = posixBaud(baud); b != B0) {
      ::cfsetispeed(&t, b);
      ::cfsetospeed(&t, b);
    }
    if (::tcsetattr(fd_, TCSANOW, &t) != 0) {
      ::close(fd_);
      fd_ = -1;
      throw DeviceError(path + ": cannot be configured (8N1, " + std::to_string(baud) + " baud)");
    }
  }
  ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) | O_NONBLOCK);
}

SerialPort::~SerialPort() {
  if (port_ != nullptr) {
    sp_close(port_);
    sp_free_port(port_);
  } else if (fd_ >= 0) {
    ::close(fd_);
  }
  for (int fd : wake_pipe_)
    if (fd >= 0) ::close(fd);
}

void SerialPort::interrupt() {
  const char byte = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_pipe_[1], &byte, 1);
}

void SerialPort::write(const std::uint8_t* data, std::size_t size, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd_, data + done, size - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR)
      throw DeviceError(path_ + ": write failed (" + std::strerror(errno) + "): the board is gone");
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    if (left <= 0)
      throw DeviceError(path_ + ": write timed out after " + std::to_string(timeout_ms) + " ms");
    pollfd p{fd_, POLLOUT, 0};
    if (::poll(&p, 1, static_cast<int>(left)) > 0 && (p.revents & (POLLHUP | POLLERR)) != 0)
      throw DeviceError(path_ + ": the port hung up: the board is gone");
  }
}

std::size_t SerialPort::read(std::uint8_t* data, std::size_t capacity, int timeout_ms) {
  pollfd p[2] = {{fd_, POLLIN, 0}, {wake_pipe_[0], POLLIN, 0}};
  int r;
  do {
    r = ::poll(p, 2, timeout_ms);
  } while (r < 0 && errno == EINTR);
  if (r < 0) throw DeviceError(path_ + ": poll failed (" + std::strerror(errno) + ")");
  if (r == 0 || (p[1].revents & POLLIN) != 0) return 0;
  // Data first: a board that sent bytes and then hung up still delivers them.
  const ssize_t n = ::read(fd_, data, capacity);
  if (n > 0) return static_cast<std::size_t>(n);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  if (n == 0 || (p[0].revents & (POLLHUP | POLLERR)) != 0 || n < 0)
    throw DeviceError(path_ + ": the port hung up" +
                      (n < 0 ? std::string(" (") + std::strerror(errno) + ")" : std::string()) +
                      ": the board is gone");
  return 0;
}

}  // namespace air::dev
