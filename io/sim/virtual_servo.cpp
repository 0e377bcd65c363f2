#include "sim/virtual_servo.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/pose.hpp"
#include "rig/motor_track.hpp"
#include "sim/noise_hash.hpp"

namespace air::sim {

namespace {

// Commands kept: a live loop commands at its frame rate, so 256 cover seconds, far more than any
// lag; a time before the oldest kept gets the oldest's start.
constexpr std::size_t kKept = 256;

}  // namespace

VirtualServo::VirtualServo(const ServoConfig& config, double minimum, double maximum,
                           double initial, Timestamp start, std::uint64_t seed)
    : config_(config), minimum_(minimum), maximum_(maximum), seed_(seed) {
  Segment s;
  s.speed = config_.max_speed;
  s.sent_from = s.target = s.motor_from = s.out_from = s.stop = commandable(initial);
  // Already at rest at the start: no settling pending.
  s.when = start - fromSeconds(std::max(0.0, config_.settle_time)) - 1;
  s.arrival = s.when;
  segments_.push_back(s);
}

double VirtualServo::commandable(double target) const {
  // Quantize to the servo's steps, then clamp: a limit need not be a whole number of steps.
  double q = target;
  if (config_.quantization > 0.0)
    q = std::round(target / config_.quantization) * config_.quantization;
  return std::clamp(q, minimum_, maximum_);
}

const VirtualServo::Segment& VirtualServo::segmentAt(Timestamp t) const {
  // The last command at or before t (commands are in time order, few are kept).
  for (auto it = segments_.rbegin(); it != segments_.rend(); ++it)
    if (it->when <= t) return *it;
  return segments_.front();
}

double VirtualServo::motorAt(const Segment& s, Timestamp tau) const {
  if (tau <= s.when || s.speed <= 0.0) return tau <= s.when ? s.motor_from : s.stop;
  const double moved = s.speed * toSeconds(tau - s.when);
  return s.stop > s.motor_from ? std::min(s.stop, s.motor_from + moved)
                               : std::max(s.stop, s.motor_from - moved);
}

double VirtualServo::outputAt(const Segment& s, Timestamp tau) const {
  const double m = motorAt(s, tau);
  const double half_play = 0.5 * config_.backlash;
  if (s.stop > s.motor_from) return std::max(s.out_from, m - half_play);
  if (s.stop < s.motor_from) return std::min(s.out_from, m + half_play);
  return s.out_from;
}

double VirtualServo::command(double target, Timestamp when, double speed) {
  Segment s;
  s.when = std::max(when, segments_.back().when);
  s.speed = speed > 0.0 ? std::min(speed, config_.max_speed) : config_.max_speed;
  s.sent_from = position(s.when);
  s.target = commandable(target);
  const double distance = std::abs(s.target - s.sent_from);
  s.arrival = s.when + fromSeconds(s.speed > 0.0 ? distance / s.speed : 0.0);
  s.direction = s.target > s.sent_from   ? 1
                : s.target < s.sent_from ? -1
                                         : segments_.back().direction;
  s.moves = segments_.back().moves + (s.target != segments_.back().target ? 1 : 0);
  // The platform, in effective time: where its motor and output are when it sees this command.
  const Segment& before = segmentAt(s.when);
  s.motor_from = motorAt(before, s.when);
  s.out_from = outputAt(before, s.when);
  // A servo whose error is inside its dead band does not move (a command repeated, or one a
  // fraction of the band away); otherwise it stops once within the band: between 60 % and all
  // of the half band short of the target (where, drawn per command: friction and inertia).
  const double u =
      static_cast<double>(mix64(seed_ ^ mix64(++commands_)) >> 11) / 9007199254740992.0;
  const double short_by = 0.5 * config_.dead_band * (0.6 + 0.4 * u);
  const double gap = s.target - s.motor_from;
  s.stop = std::abs(gap) <= 0.5 * config_.dead_band ? s.motor_from
                                                    : s.target - std::copysign(short_by, gap);
  segments_.push_back(s);
  while (segments_.size() > kKept) segments_.pop_front();
  return s.target;
}

double VirtualServo::position(Timestamp t) const {
  const Segment& s = segmentAt(t);
  if (t <= s.when || s.speed <= 0.0) return t <= s.when ? s.sent_from : s.target;
  if (t >= s.arrival) return s.target;
  const double moved = s.speed * toSeconds(t - s.when);
  return s.target > s.sent_from ? std::min(s.target, s.sent_from + moved)
                                : std::max(s.target, s.sent_from - moved);
}

double VirtualServo::truePosition(Timestamp t) const {
  const Timestamp tau = t - fromSeconds(std::max(0.0, config_.lag_s));
  return outputAt(segmentAt(tau), tau);
}

bool VirtualServo::moving(Timestamp t) const {
  return t < segments_.back().arrival + fromSeconds(std::max(0.0, config_.settle_time));
}

ServoConfig activeServoConfig(const SceneDescription& scene) {
  ServoConfig c = scene.servos;
  if (!scene.imperfections.servo_backlash) c.backlash = c.dead_band = 0.0;
  if (!scene.imperfections.servo_lag) c.lag_s = 0.0;
  return c;
}

double believedAngleErrorDeg(const ServoConfig& truth, const MotorAxis& model, double span_deg,
                             std::uint64_t seed, double reading_period_s) {
  const Timestamp t0 = fromSeconds(1.0);
  VirtualServo servo(truth, -kPi, kPi, 0.0, t0, seed);
  PanTiltKinematics k;
  k.pan = model;
  MotorTrack track;
  const Timestamp period = fromSeconds(reading_period_s);
  const Timestamp ms = fromSeconds(0.001);
  Timestamp now = t0 + fromSeconds(0.5);
  double ss = 0.0;
  std::size_t n = 0;
  const auto read = [&](Timestamp t) {
    MotorReading r;
    r.time = t;
    r.pan = servo.position(t);
    r.moving = servo.moving(t);
    r.pan_direction = servo.direction(t);
    track.push(r);
  };
  Timestamp next_reading = t0;
  // First to rest a little below the start, unsampled: the servo's state (its play taken up,
  // stopped short) is then what a running rig's is, not a fresh one's.
  servo.command(degToRad(-2.0), now);
  now = servo.arrivalTime() + fromSeconds(truth.lag_s + truth.settle_time + 0.3);
  while (next_reading < now) {
    read(next_reading);
    next_reading += period;
  }
  for (const double target : {span_deg, -span_deg, 0.0, span_deg}) {
    const Timestamp start = now;
    servo.command(degToRad(target), start);
    const Timestamp end = servo.arrivalTime() + fromSeconds(truth.lag_s + truth.settle_time);
    // Millisecond by millisecond, the readings up to that moment only (as a live frame has them).
    for (Timestamp t = start; t <= end; t += ms) {
      while (next_reading <= t) {
        read(next_reading);
        next_reading += period;
      }
      const auto believed = track.platformAt(t, k);
      if (!believed) continue;
      const double e = radToDeg(believed->pan - servo.truePosition(t));
      ss += e * e;
      ++n;
    }
    now = end + fromSeconds(0.3);
    while (next_reading < now) {
      read(next_reading);
      next_reading += period;
    }
  }
  return n > 0 ? std::sqrt(ss / static_cast<double>(n)) : 0.0;
}

}  // namespace air::sim
