#pragma once
// What a servo board driver does, and nothing more: send pulse widths to numbered channels. The
// policy (angle limits, speed, park, what to do when the connection is lost) lives in one place
// for every board, ServoPanTilt; a board only turns pulses into its protocol's bytes.
#include <string>

namespace air::dev {

class ServoBus {
 public:
  virtual ~ServoBus() = default;
  /// The board and where it is, e.g. "StandardFirmata 2.5 on /dev/ttyACM0".
  virtual std::string name() const = 0;
  /// Prepares `channel` to drive a servo whose pulses stay within [min_us, max_us] (boards that
  /// can enforce the range themselves are told it). Throws DeviceError.
  virtual void configureServo(int channel, double min_us, double max_us) = 0;
  /// Sets the pulse width of `channel` (microseconds). Throws DeviceError when the board is lost.
  virtual void setPulse(int channel, double microseconds) = 0;
  /// A hardware speed limit for `channel` in microseconds per second (0: none), for boards that
  /// smooth between the commands they get; boards without one ignore it.
  virtual void setSpeedLimit(int /*channel*/, double /*us_per_second*/) {}
  /// False once the connection is known to be lost.
  virtual bool connected() const = 0;
};

}  // namespace air::dev
