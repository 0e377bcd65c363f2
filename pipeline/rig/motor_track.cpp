#include "rig/motor_track.hpp"

#include <algorithm>
#include <iterator>
#include <limits>

#include "geometry/errors.hpp"

namespace air {

namespace {

PanTilt lerp(const MotorReading& a, const MotorReading& b, Timestamp t) {
  const double s = static_cast<double>(t - a.time) / static_cast<double>(b.time - a.time);
  return {a.pan + s * (b.pan - a.pan), a.tilt + s * (b.tilt - a.tilt)};
}

}  // namespace

std::string MotorTrackOptions::invalidReason() const {
  if (capacity < 2) return "capacity: must be at least 2 (interpolation needs two readings)";
  if (max_extrapolation < 0) return "max_extrapolation: must not be negative";
  if (max_gap <= 0) return "max_gap: must be positive";
  return {};
}

MotorTrack::MotorTrack(MotorTrackOptions options) : options_(options) {
  const std::string reason = options_.invalidReason();
  if (!reason.empty()) throw InvalidInput("MotorTrackOptions: " + reason);
}

void MotorTrack::push(const MotorReading& reading) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (readings_.empty() || reading.time > readings_.back().time) {
    readings_.push_back(reading);
  } else {
    const auto it = std::lower_bound(readings_.begin(), readings_.end(), reading.time,
                                     [](const MotorReading& r, Timestamp t) { return r.time < t; });
    if (it != readings_.end() && it->time == reading.time) {
      *it = reading;
    } else {
      readings_.insert(it, reading);
    }
  }
  while (readings_.size() > options_.capacity) readings_.pop_front();
}

std::optional<PanTilt> MotorTrack::at(Timestamp t) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return atLocked(t);
}

std::optional<PanTilt> MotorTrack::atLocked(Timestamp t) const {
  if (readings_.empty()) return std::nullopt;
  const MotorReading& first = readings_.front();
  const MotorReading& last = readings_.back();
  if (t <= first.time) {
    if (first.time - t > options_.max_extrapolation) return std::nullopt;
    return PanTilt{first.pan, first.tilt};
  }
  if (t >= last.time) {
    if (t - last.time > options_.max_extrapolation) return std::nullopt;
    // Extrapolate only a moving platform, with the velocity of the last two readings.
    if (last.moving && readings_.size() >= 2) {
      const MotorReading& before = readings_[readings_.size() - 2];
      if (last.time - before.time <= options_.max_gap) return lerp(before, last, t);
    }
    return PanTilt{last.pan, last.tilt};
  }
  const auto after =
      std::upper_bound(readings_.begin(), readings_.end(), t,
                       [](Timestamp time, const MotorReading& r) { return time < r.time; });
  const MotorReading& b = *after;
  const MotorReading& a = *std::prev(after);
  if (b.time - a.time <= options_.max_gap) return lerp(a, b, t);
  // A gap in the readings (a stalled reader) around a platform at rest on both sides: where it
  // stood (a servo model looking a lag back lands in such gaps when the first frame was slow).
  if (!a.moving && !b.moving && a.pan == b.pan && a.tilt == b.tilt) return PanTilt{a.pan, a.tilt};
  // A gap in the readings: only near one of its ends.
  if (t - a.time <= options_.max_extrapolation) return PanTilt{a.pan, a.tilt};
  if (b.time - t <= options_.max_extrapolation) return PanTilt{b.pan, b.tilt};
  return std::nullopt;
}

std::optional<PanTilt> MotorTrack::platformAt(Timestamp t, const PanTiltKinematics& k) const {
  std::lock_guard<std::mutex> lock(mutex_);  // one look at the readings for both axes
  if (readings_.empty()) return std::nullopt;
  const Timestamp first = readings_.front().time;
  // A lagged moment before the first reading, for a frame that at() answers for: the platform
  // was where the first reading has it (the readings start when the loop does, not when the
  // platform last moved). A frame older than that gets no angles, as from at().
  auto lagged = [&](double lag_s) {
    const Timestamp tp = t - fromSeconds(lag_s);
    return tp < first && t >= first - options_.max_extrapolation ? first : tp;
  };
  // Each axis by its servo model (MotorAxis::followingCommand): the leg of motion the lagged
  // moment falls in (readings of one direction), where it began and after which direction, and
  // where it ended when the readings already show it (they run a lag ahead of that moment).
  auto follow = [this](Timestamp when, double sent, const MotorAxis& axis, bool is_pan) {
    const auto dir = [is_pan](const MotorReading& r) {
      return is_pan ? r.pan_direction : r.tilt_direction;
    };
    const auto angle = [is_pan](const MotorReading& r) { return is_pan ? r.pan : r.tilt; };
    const auto after =
        std::upper_bound(readings_.begin(), readings_.end(), when,
                         [](Timestamp time, const MotorReading& r) { return time < r.time; });
    std::size_t i = after == readings_.begin()
                        ? 0
                        : static_cast<std::size_t>(std::prev(after) - readings_.begin());
    // Between a reading and the next that moved, the moment belongs to the next one's leg (the
    // reading before may still show the rest, or the last leg, it set off from).
    if (after != readings_.begin() && after != readings_.end() && when > readings_[i].time &&
        angle(*after) != angle(readings_[i]))
      i = static_cast<std::size_t>(after - readings_.begin());
    const int e = dir(readings_[i]);
    if (e == 0 || (axis.shortfall == 0.0 && axis.hysteresis == 0.0)) return sent;
    // A leg ends where the direction changes or the angle sent stands still (a rest, after which
    // the servo sets off afresh from where it stopped).
    const auto sameLeg = [&](std::size_t a, std::size_t b) {
      return dir(readings_[a]) == dir(readings_[b]) && angle(readings_[a]) != angle(readings_[b]);
    };
    std::size_t j = i;  // the leg's first reading
    while (j > 0 && sameLeg(j - 1, j)) --j;
    const int previous = j > 0 ? dir(readings_[j - 1]) : 0;
    const double start = j > 0 ? angle(readings_[j - 1]) : angle(readings_[0]);
    std::size_t last = i;  // the leg's last reading so far
    while (last + 1 < readings_.size() && sameLeg(last, last + 1)) ++last;
    const bool ended = last + 1 < readings_.size() || !readings_[last].moving;
    const double target = ended ? angle(readings_[last]) : std::numeric_limits<double>::quiet_NaN();
    return axis.followingCommand(sent, e, start, previous, target);
  };
  const Timestamp t_pan = lagged(k.pan.lag_s);
  const Timestamp t_tilt = lagged(k.tilt.lag_s);
  const std::optional<PanTilt> pan = atLocked(t_pan);
  const std::optional<PanTilt> tilt = atLocked(t_tilt);
  if (!pan || !tilt) return std::nullopt;
  return PanTilt{follow(t_pan, pan->pan, k.pan, true), follow(t_tilt, tilt->tilt, k.tilt, false)};
}

bool MotorTrack::movingAt(Timestamp t) const {
  if (!at(t)) return true;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto after =
      std::upper_bound(readings_.begin(), readings_.end(), t,
                       [](Timestamp time, const MotorReading& r) { return time < r.time; });
  const MotorReading& b = after == readings_.end() ? readings_.back() : *after;
  const MotorReading& a = after == readings_.begin() ? readings_.front() : *std::prev(after);
  return a.moving || b.moving || a.pan != b.pan || a.tilt != b.tilt;
}

std::optional<MotorReading> MotorTrack::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (readings_.empty()) return std::nullopt;
  return readings_.back();
}

std::size_t MotorTrack::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return readings_.size();
}

void MotorTrack::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  readings_.clear();
}

}  // namespace air
