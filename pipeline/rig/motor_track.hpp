#pragma once
// The recent motor readings of the pan/tilt drive, so that a depth frame can be paired with the
// angles at its own capture time (design.md §3): the drive is read at its own rate, the camera
// captures at another, and while the platform moves the latest reading is already stale by the
// time a frame arrives. One writer (the motor thread) and one reader (the frame loop).
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

#include "ports/frames.hpp"
#include "rig/pan_tilt_kinematics.hpp"

namespace air {

struct MotorTrackOptions {
  /// Readings kept; the oldest is dropped beyond this (a bounded buffer, design.md §5).
  std::size_t capacity = 512;
  /// How far before the first or after the last reading a time may lie and still get angles:
  /// before the first the first is held, after the last the motion is extrapolated (or held when
  /// the last reading says the servos stand still). 50 ms: more than one 30 Hz frame period.
  Timestamp max_extrapolation = 50'000'000;
  /// Two readings further apart than this are not interpolated between (a stalled reader): a time
  /// inside such a gap gets angles only within max_extrapolation of either end.
  Timestamp max_gap = 500'000'000;

  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;
};

class MotorTrack {
 public:
  /// Throws InvalidInput naming the field when the options are invalid.
  explicit MotorTrack(MotorTrackOptions options = {});

  /// Adds a reading. Readings normally arrive in time order; an older one is inserted in order,
  /// one with the same time as a kept one replaces it.
  void push(const MotorReading& reading);

  /// Commanded angles at time `t`: linear between the readings around it; held or extrapolated a
  /// little at the ends (see MotorTrackOptions); nullopt when empty or too far from any reading.
  std::optional<PanTilt> at(Timestamp t) const;
  /// Whether the platform may be moving at `t`: a reading around t says so, or the angles of the
  /// readings around t differ. True when at(t) has no answer.
  bool movingAt(Timestamp t) const;
  /// Where the platform stands at `t`, in commanded units, by the servo model of `motors`: each
  /// axis at(t - lag_s), then where MotorAxis::followingCommand puts the platform for that sent
  /// angle: half its hysteresis short on the side it came from (the direction of the last reading
  /// at or before that moment), or, in a leg that reversed the one before, standing until the
  /// gears' play is taken up and then following the motor. With no lag and no hysteresis, at(t).
  std::optional<PanTilt> platformAt(Timestamp t, const PanTiltKinematics& motors) const;

  std::optional<MotorReading> latest() const;
  std::size_t size() const;
  void clear();
  const MotorTrackOptions& options() const { return options_; }

 private:
  std::optional<PanTilt> atLocked(Timestamp t) const;  // at(), the caller holding mutex_
  MotorTrackOptions options_;
  mutable std::mutex mutex_;
  std::deque<MotorReading> readings_;  // in time order
};

}  // namespace air
