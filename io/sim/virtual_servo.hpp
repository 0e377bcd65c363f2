#pragma once
// One simulated hobby servo (design.md §6, "servos"), seen from both sides:
//  - the driver's side, position(): a command is quantized to the servo's step
//    (ServoConfig.quantization) and clamped to its limits, and the angle sent ramps towards it at
//    max_speed; moving() holds settle_time after the ramp arrives. This is all a real driver
//    (io/devices' ServoPanTilt) knows: hobby servos report nothing back.
//  - the platform's side, truePosition(): the servo follows the sent angle lag_s late, stops
//    once within its dead band of the target (where in the band is drawn per command), and its
//    gears have backlash (on a reversal the output stays put until the play is taken up). So the
//    platform comes to rest short of the command by an amount that depends on the direction it
//    came from.
// Positions are in commanded units (radians as commanded): the true angle is the rig's motor
// model (gain, offset) applied to them. Motion is computed in closed form from the commands, so
// any time can be asked for and the answer does not depend on how often it is asked.
#include <cstdint>
#include <deque>

#include "ports/clock.hpp"
#include "rig/motor_axis.hpp"
#include "sim/scene.hpp"

namespace air::sim {

class VirtualServo {
 public:
  /// `seed` draws where in the dead band each command stops.
  VirtualServo(const ServoConfig& config, double minimum, double maximum, double initial = 0.0,
               Timestamp start = 0, std::uint64_t seed = 0);

  /// Commands `target` (radians) at time `when` (not before the last command's); returns the
  /// target actually used (quantized, clamped). The ramp starts from where it is at `when` and
  /// runs at `speed` (rad/s, at most max_speed; 0 = max_speed); the motor follows it at that speed.
  double command(double target, Timestamp when, double speed = 0.0);
  /// The angle sent at time t: the ramp towards the last command (what the driver reports).
  double position(Timestamp t) const;
  /// Where the platform really is at time t, in commanded units (lag, dead band, backlash).
  double truePosition(Timestamp t) const;
  /// The sign of the last motion sent at or before t (+1, -1; 0 before any): the side the
  /// platform comes from, as the driver knows it.
  int direction(Timestamp t) const { return segmentAt(t).direction; }
  /// Commands up to time t that changed the target (MotorReading::pan_moves).
  int moves(Timestamp t) const { return segmentAt(t).moves; }
  /// Still ramping, or within settle_time of the ramp's arrival, at time t (the driver's view).
  bool moving(Timestamp t) const;
  /// When the ramp reaches its target (before settling).
  Timestamp arrivalTime() const { return segments_.back().arrival; }
  double target() const { return segments_.back().target; }
  double minimum() const { return minimum_; }
  double maximum() const { return maximum_; }
  const ServoConfig& config() const { return config_; }

  /// quantize(clamp(x)) as command() applies it.
  double commandable(double target) const;

 private:
  // One command: the sent ramp from `when`, and the platform's response to it in effective time
  // (t - lag_s): the motor moves from motor_from to `stop` at max_speed, the output follows it
  // through the gear play from out_from.
  struct Segment {
    Timestamp when = 0;
    double speed = 0.0;  // rad/s of this ramp
    double sent_from = 0.0;
    double target = 0.0;
    Timestamp arrival = 0;
    double motor_from = 0.0;
    double out_from = 0.0;
    double stop = 0.0;
    int direction = 0;  // of this ramp, or the last one that moved
    int moves = 0;      // commands so far that changed the target (MotorReading::pan_moves)
  };
  const Segment& segmentAt(Timestamp t) const;
  double motorAt(const Segment& s, Timestamp tau) const;
  double outputAt(const Segment& s, Timestamp tau) const;

  ServoConfig config_;
  double minimum_;
  double maximum_;
  std::uint64_t seed_;
  std::uint64_t commands_ = 0;
  std::deque<Segment> segments_;  // in time order; the oldest dropped beyond kKept
};

/// The scene's servos with the imperfections it turned off taken out (what its VirtualServos run).
ServoConfig activeServoConfig(const SceneDescription& scene);

/// How far the platform is from where a servo model believes it while it moves (degrees RMS,
/// commanded units x gain 1): the true servo `truth`, come to rest at -2 deg, driven through
/// full-speed moves to +span, -span, 0 and +span (three reversals and one move on the way it
/// came), its readings (what a
/// driver reports, every `reading_period_s`: 100 Hz) in a MotorTrack as they come, the belief
/// MotorTrack::platformAt with `model` (as the pan axis; the live loop's) sampled every millisecond
/// from each command until the platform has settled. The figure for issue 14's "believed angle
/// within 0.2 deg while it pans at full speed": no camera can see it (at 300 deg/s a 20 ms exposure
/// smears 6 deg), the truth can.
double believedAngleErrorDeg(const ServoConfig& truth, const MotorAxis& model,
                             double span_deg = 25.0, std::uint64_t seed = 1,
                             double reading_period_s = 0.01);

}  // namespace air::sim
