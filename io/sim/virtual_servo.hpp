#pragma once
// One simulated hobby servo (design.md §6, "servos"). A command is quantized to the servo's step
// (ServoConfig.quantization) and clamped to its limits; the servo then moves towards it at
// max_speed and holds still settle_time after it arrives. Positions are in commanded units
// (radians as commanded): the true angle is the rig's motor model applied to them.
// The motion is computed in closed form from the last command, so any time can be asked for
// (from that command's time on) and the answer does not depend on how often it is asked.
#include "ports/clock.hpp"
#include "sim/scene.hpp"

namespace air::sim {

class VirtualServo {
 public:
  VirtualServo(const ServoConfig& config, double minimum, double maximum, double initial = 0.0,
               Timestamp start = 0);

  /// Commands `target` (radians) at time `when`; returns the target actually used (quantized,
  /// clamped). The servo starts from where it is at `when`.
  double command(double target, Timestamp when);
  /// Position at time t (t at or after the last command; earlier times give the start position).
  double position(Timestamp t) const;
  /// Still travelling, or within settle_time of arrival, at time t.
  bool moving(Timestamp t) const;
  /// When the servo reaches its target (before settling).
  Timestamp arrivalTime() const { return arrival_; }
  double target() const { return target_; }
  double minimum() const { return minimum_; }
  double maximum() const { return maximum_; }
  const ServoConfig& config() const { return config_; }

  /// quantize(clamp(x)) as command() applies it.
  double commandable(double target) const;

 private:
  ServoConfig config_;
  double minimum_;
  double maximum_;
  double start_position_;
  double target_;
  Timestamp start_time_;
  Timestamp arrival_;
};

}  // namespace air::sim
