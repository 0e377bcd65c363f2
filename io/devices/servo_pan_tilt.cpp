#include "devices/servo_pan_tilt.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <utility>

#include "geometry/errors.hpp"

namespace air::dev {

namespace {

constexpr double kPi = 3.14159265358979323846;

double degrees(double rad) {
  return rad * 180.0 / kPi;
}

std::string deg(double rad) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f deg", degrees(rad));
  return buf;
}

std::string axisReason(const char* axis, const ServoAxisConfig& a, double lo, double hi) {
  const std::string p = std::string(axis) + ".";
  if (a.channel < 0 || a.channel > 127) return p + "channel: must be in [0, 127]";
  if (!(a.min_us > 0.0) || !(a.max_us > a.min_us) || !std::isfinite(a.max_us))
    return p + "min_us/max_us: need 0 < min_us < max_us";
  if (!(a.us_per_rad > 0.0) || !std::isfinite(a.us_per_rad))
    return p + "us_per_rad: must be positive";
  if (!(a.centre_us >= a.min_us && a.centre_us <= a.max_us))
    return p + "centre_us: must lie in [min_us, max_us]";
  for (double limit : {lo, hi}) {
    const double us = a.pulseFor(limit);
    if (us < a.min_us - 1e-9 || us > a.max_us + 1e-9)
      return p + "limits: the limit " + deg(limit) + " needs a pulse of " +
             std::to_string(static_cast<int>(std::lround(us))) +
             " us, outside the servo's range [min_us, max_us]";
  }
  return "";
}

}  // namespace

double ServoAxisConfig::pulseFor(double angle) const {
  return centre_us + (reversed ? -1.0 : 1.0) * us_per_rad * angle;
}

std::string ServoPanTiltOptions::invalidReason() const {
  const PanTiltLimits& l = limits;
  for (double v : {l.pan_min, l.pan_max, l.tilt_min, l.tilt_max, l.max_speed, park_pan, park_tilt,
                   tick_seconds})
    if (!std::isfinite(v)) return "limits/park/tick_seconds: must be finite";
  if (!(l.pan_min < l.pan_max)) return "limits.pan_min: must be below pan_max";
  if (!(l.tilt_min < l.tilt_max)) return "limits.tilt_min: must be below tilt_max";
  if (!(l.max_speed > 0.0)) return "limits.max_speed: must be positive";
  if (park_pan < l.pan_min || park_pan > l.pan_max) return "park_pan: must lie within the limits";
  if (park_tilt < l.tilt_min || park_tilt > l.tilt_max)
    return "park_tilt: must lie within the limits";
  if (!(tick_seconds > 0.0) || tick_seconds > 1.0) return "tick_seconds: must be in (0, 1]";
  if (pan.channel == tilt.channel) return "tilt.channel: must differ from pan.channel";
  if (std::string why = axisReason("pan", pan, l.pan_min, l.pan_max); !why.empty()) return why;
  return axisReason("tilt", tilt, l.tilt_min, l.tilt_max);
}

const Clock& ServoPanTilt::steadyClock() {
  static const SteadyClock clock;
  return clock;
}

ServoPanTilt::ServoPanTilt(std::unique_ptr<ServoBus> bus, ServoPanTiltOptions options,
                           const Clock& clock)
    : bus_(std::move(bus)), options_(std::move(options)), clock_(clock) {
  if (!bus_) throw InvalidInput("ServoPanTilt: no servo board given");
  if (const std::string why = options_.invalidReason(); !why.empty())
    throw InvalidInput("ServoPanTiltOptions." + why);
  const PanTiltLimits& l = options_.limits;
  // The board gets the pulse range of the limits, so a board that can clamp clamps there too.
  for (const auto& [axis, lo, hi] : {std::tuple{&options_.pan, l.pan_min, l.pan_max},
                                     std::tuple{&options_.tilt, l.tilt_min, l.tilt_max}}) {
    const double a = axis->pulseFor(lo);
    const double b = axis->pulseFor(hi);
    bus_->configureServo(axis->channel, std::min(a, b), std::max(a, b));
    bus_->setSpeedLimit(axis->channel, l.max_speed * axis->us_per_rad);
  }
  // Hobby servos report nothing: the rig is assumed to rest where close() left it, at park.
  target_pan_ = sent_pan_ = options_.park_pan;
  target_tilt_ = sent_tilt_ = options_.park_tilt;
  speed_ = l.max_speed;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    sendLocked(sent_pan_, sent_tilt_);
    last_step_ = clock_.now();
  }
  if (options_.run_thread) thread_ = std::thread([this] { threadMain(); });
}

ServoPanTilt::~ServoPanTilt() {
  try {
    if (thread_.joinable() && connected()) {
      const PanTiltLimits& l = options_.limits;
      // Long enough for the longest move at the speed limit, plus a margin.
      const double travel = std::max(l.pan_max - l.pan_min, l.tilt_max - l.tilt_min);
      parkAndWait(std::min(30.0, travel / l.max_speed + 1.0));
    } else if (!thread_.joinable() && connected()) {
      park();
    }
  } catch (const std::exception&) {
    // Parking is best effort on the way out; a lost board was logged already.
  }
  if (thread_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
}

std::string ServoPanTilt::name() const {
  return "pan/tilt on " + bus_->name();
}

PanTiltLimits ServoPanTilt::limits() const {
  return options_.limits;
}

void ServoPanTilt::logLine(const std::string& line) {
  log_lines_.push_back(line);
  if (options_.log) options_.log(line);
}

std::vector<std::string> ServoPanTilt::logLines() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return log_lines_;
}

bool ServoPanTilt::connected() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return !lost_;
}

std::string ServoPanTilt::lostReason() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return lost_reason_;
}

void ServoPanTilt::command(double pan, double tilt, double speed) {
  if (!std::isfinite(pan) || !std::isfinite(tilt))
    throw InvalidInput(name() + ": pan and tilt commands must be finite");
  if (!std::isfinite(speed) || speed < 0.0)
    throw InvalidInput(name() + ": a move's speed must be finite and not negative (0: full speed)");
  std::lock_guard<std::mutex> lock(mutex_);
  if (lost_) throw DeviceError(name() + ": connection lost (" + lost_reason_ + ")");
  const PanTiltLimits& l = options_.limits;
  const auto clamp = [&](const char* axis, double v, double lo, double hi) {
    const double c = std::clamp(v, lo, hi);
    if (c != v)
      logLine(std::string(axis) + " command " + deg(v) + " is beyond the limit " + deg(c) +
              ": clamped to " + deg(c));
    return c;
  };
  const double p = clamp("pan", pan, l.pan_min, l.pan_max);
  const double t = clamp("tilt", tilt, l.tilt_min, l.tilt_max);
  // Idle until now: the speed limit counts from this command, not from the last motion.
  if (sent_pan_ == target_pan_ && sent_tilt_ == target_tilt_) last_step_ = clock_.now();
  target_pan_ = p;
  target_tilt_ = t;
  speed_ = speed > 0.0 ? std::min(speed, l.max_speed) : l.max_speed;
}

void ServoPanTilt::park() {
  command(options_.park_pan, options_.park_tilt);
}

bool ServoPanTilt::parkAndWait(double timeout_seconds) {
  try {
    park();
  } catch (const DeviceError&) {
    return false;
  }
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration<double>(std::max(0.0, timeout_seconds));
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (lost_) return false;
      if (sent_pan_ == options_.park_pan && sent_tilt_ == options_.park_tilt) {
        logLine("parked at pan " + deg(sent_pan_) + ", tilt " + deg(sent_tilt_));
        return true;
      }
    }
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::duration<double>(options_.tick_seconds));
  }
}

MotorReading ServoPanTilt::read() {
  std::lock_guard<std::mutex> lock(mutex_);
  MotorReading r;
  r.time = clock_.now();
  r.pan = sent_pan_;
  r.tilt = sent_tilt_;
  r.moving = !lost_ && (sent_pan_ != target_pan_ || sent_tilt_ != target_tilt_);
  r.pan_direction = pan_direction_;
  r.tilt_direction = tilt_direction_;
  r.pan_moves = pan_moves_;
  r.tilt_moves = tilt_moves_;
  return r;
}

void ServoPanTilt::sendLocked(double pan, double tilt) {
  const PanTiltLimits& l = options_.limits;
  // The last guard: whatever happens above, no pulse for an angle beyond a limit leaves here.
  pan = std::clamp(pan, l.pan_min, l.pan_max);
  tilt = std::clamp(tilt, l.tilt_min, l.tilt_max);
  bus_->setPulse(options_.pan.channel, options_.pan.pulseFor(pan));
  bus_->setPulse(options_.tilt.channel, options_.tilt.pulseFor(tilt));
}

void ServoPanTilt::step() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (lost_) return;
  const Timestamp now = clock_.now();
  // A stalled caller slows motion down rather than letting one step jump.
  const double dt = std::clamp(toSeconds(now - last_step_), 0.0, 5.0 * options_.tick_seconds);
  last_step_ = now;
  const double max_delta = speed_ * dt;
  const auto towards = [max_delta](double from, double to) {
    // Arrive exactly (from + (to - from) need not equal to in floating point).
    return std::abs(to - from) <= max_delta ? to
                                            : from + std::clamp(to - from, -max_delta, max_delta);
  };
  const double pan = towards(sent_pan_, target_pan_);
  const double tilt = towards(sent_tilt_, target_tilt_);
  try {
    if (pan == sent_pan_ && tilt == sent_tilt_) {
      // Idle: nothing to send, but a board known to be gone stops the drive all the same.
      if (!bus_->connected()) throw DeviceError(bus_->name() + " is gone");
      return;
    }
    sendLocked(pan, tilt);
    // The side each axis comes from: what a servo's dead band and backlash depend on.
    if (pan != sent_pan_) {
      pan_direction_ = pan > sent_pan_ ? 1 : -1;
      ++pan_moves_;
    }
    if (tilt != sent_tilt_) {
      tilt_direction_ = tilt > sent_tilt_ ? 1 : -1;
      ++tilt_moves_;
    }
    sent_pan_ = pan;
    sent_tilt_ = tilt;
  } catch (const DeviceError& e) {
    lost_ = true;
    lost_reason_ = e.what();
    target_pan_ = sent_pan_;
    target_tilt_ = sent_tilt_;
    logLine(name() + ": connection lost (" + lost_reason_ + "); motion stopped at pan " +
            deg(sent_pan_) + ", tilt " + deg(sent_tilt_));
  }
}

void ServoPanTilt::threadMain() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    wake_.wait_for(lock, std::chrono::duration<double>(options_.tick_seconds));
    if (stopping_) break;
    lock.unlock();
    step();
    lock.lock();
  }
}

}  // namespace air::dev
