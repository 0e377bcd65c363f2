#pragma once
// The one place where pan/tilt safety is enforced, whatever the servo board (design.md §7):
// angle limits (a command beyond one is clamped to it and logged, and the pulse for the angle
// beyond is never sent), a speed limit (the angle sent moves towards the command at most
// max_speed, in steps of tick_seconds), a park position (where the rig starts, since hobby
// servos report no position, and where close() returns it), and a lost connection (motion stops,
// it is logged, and every later command throws DeviceError naming the board).
//
// Angles are the commanded servo angles of the pan/tilt port, radians; each axis maps them to a
// pulse width linearly (centre_us at 0, us_per_rad, optionally reversed).
//
// step() does the work; with run_thread it is called every tick_seconds by an internal thread on
// the given clock, otherwise the caller calls it (tests do, with a ManualClock).
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "devices/servo_bus.hpp"
#include "ports/device_ports.hpp"

namespace air::dev {

struct ServoAxisConfig {
  int channel = 0;            ///< board channel (Firmata pin, Maestro channel)
  double centre_us = 1500.0;  ///< pulse at commanded angle 0
  /// Pulse change per radian: 1000 us over 180 degrees, the hobby-servo norm (sensors.md).
  double us_per_rad = 1000.0 / 3.14159265358979323846;
  double min_us = 1000.0;  ///< the servo's safe pulse range; limits must map inside it
  double max_us = 2000.0;
  bool reversed = false;  ///< positive angles give shorter pulses

  /// Pulse width for a commanded angle (no clamping).
  double pulseFor(double angle) const;
};

struct ServoPanTiltOptions {
  ServoAxisConfig pan{};
  ServoAxisConfig tilt{1};  ///< channel 1
  /// Commanded-angle limits and the speed limit (rad/s). Defaults: +-80 deg pan, +-45 deg tilt,
  /// 1 rad/s (a loaded projector platform, far below a hobby servo's unloaded ~5 rad/s).
  PanTiltLimits limits{-1.396, 1.396, -0.785, 0.785, 1.0};
  double park_pan = 0.0;  ///< radians, within the limits
  double park_tilt = 0.0;
  double tick_seconds = 0.02;  ///< one servo frame (50 Hz)
  bool run_thread = true;
  /// Where clamping, losses and parking are reported (one line each; the app prints them).
  std::function<void(const std::string&)> log;

  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;
};

class ServoPanTilt final : public PanTiltDrive {
 public:
  /// Configures both channels and sends the park position. Throws InvalidInput for invalid
  /// options and DeviceError when the board fails.
  ServoPanTilt(std::unique_ptr<ServoBus> bus, ServoPanTiltOptions options,
               const Clock& clock = steadyClock());
  /// Parks (with the speed limit, when the thread runs) and stops the thread.
  ~ServoPanTilt() override;
  ServoPanTilt(const ServoPanTilt&) = delete;
  ServoPanTilt& operator=(const ServoPanTilt&) = delete;

  std::string name() const override;
  PanTiltLimits limits() const override;
  /// Clamps to the limits (logging any clamp) and sets the target; motion follows in step().
  /// Throws DeviceError once the connection is lost, InvalidInput for a non-finite angle.
  using PanTiltDrive::command;
  void command(double pan, double tilt, double speed) override;
  MotorReading read() override;

  /// Moves the sent angles towards the target by what the speed limit allows since the last
  /// step, and sends them. A DeviceError from the board stops all motion (see connected()).
  void step();
  /// Commands the park position.
  void park();
  /// Parks and waits (up to `timeout_seconds`, on the steady clock) until the angles sent reach
  /// it; true when they did. Needs run_thread (or someone else calling step()).
  bool parkAndWait(double timeout_seconds);

  bool connected() const;
  /// Why the connection was lost ("" while connected).
  std::string lostReason() const override;
  /// Every line logged so far (also passed to options.log).
  std::vector<std::string> logLines() const;

  static const Clock& steadyClock();

 private:
  void logLine(const std::string& line);
  void sendLocked(double pan, double tilt);
  void threadMain();

  std::unique_ptr<ServoBus> bus_;
  ServoPanTiltOptions options_;
  const Clock& clock_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  double target_pan_, target_tilt_;
  double sent_pan_, sent_tilt_;
  double speed_ = 0.0;     ///< rad/s the angles sent ramp at (the last command's; full at park)
  int pan_direction_ = 0;  ///< sign of the last change sent (0: none since the park)
  int tilt_direction_ = 0;
  int pan_moves_ = 0;  ///< changes sent (MotorReading::pan_moves)
  int tilt_moves_ = 0;
  Timestamp last_step_ = 0;
  bool lost_ = false;
  std::string lost_reason_;
  bool stopping_ = false;
  std::vector<std::string> log_lines_;
  std::thread thread_;
};

}  // namespace air::dev
