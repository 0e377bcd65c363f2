#include "sim/virtual_servo.hpp"

#include <algorithm>
#include <cmath>

namespace air::sim {

VirtualServo::VirtualServo(const ServoConfig& config, double minimum, double maximum,
                           double initial, Timestamp start)
    : config_(config),
      minimum_(minimum),
      maximum_(maximum),
      start_position_(0.0),
      target_(0.0),
      start_time_(start),
      arrival_(start) {
  start_position_ = target_ = commandable(initial);
  // Already at rest at the start: no settling pending.
  arrival_ = start - fromSeconds(std::max(0.0, config_.settle_time)) - 1;
}

double VirtualServo::commandable(double target) const {
  // Quantize to the servo's steps, then clamp: a limit need not be a whole number of steps.
  double q = target;
  if (config_.quantization > 0.0)
    q = std::round(target / config_.quantization) * config_.quantization;
  return std::clamp(q, minimum_, maximum_);
}

double VirtualServo::command(double target, Timestamp when) {
  const double from = position(when);
  start_position_ = from;
  start_time_ = when;
  target_ = commandable(target);
  const double distance = std::abs(target_ - from);
  const double travel = config_.max_speed > 0.0 ? distance / config_.max_speed : 0.0;
  arrival_ = when + fromSeconds(travel);
  return target_;
}

double VirtualServo::position(Timestamp t) const {
  if (t <= start_time_ || config_.max_speed <= 0.0)
    return t <= start_time_ ? start_position_ : target_;
  if (t >= arrival_) return target_;
  const double moved = config_.max_speed * toSeconds(t - start_time_);
  return target_ > start_position_ ? std::min(target_, start_position_ + moved)
                                   : std::max(target_, start_position_ - moved);
}

bool VirtualServo::moving(Timestamp t) const {
  return t < arrival_ + fromSeconds(std::max(0.0, config_.settle_time));
}

}  // namespace air::sim
