#pragma once
// One motor axis of the pan/tilt platform (design.md §4): a line (unit direction and a point on
// it, in the frame the axis is fixed in) plus the servo's gain and offset, which map the
// commanded angle to the true one: true = gain * commanded + offset.
#include <Eigen/Geometry>
#include <string>

namespace air {

struct MotorAxis {
  Eigen::Vector3d direction =
      Eigen::Vector3d::UnitY();                     ///< unit; rotation is right-handed about it
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< metres
  double gain = 1.0;
  double offset = 0.0;  ///< radians
  /// Hobby servos stop short of a command (a dead band) and have gear play (backlash): coming
  /// from below the platform rests lower than coming from above. This is the difference, in
  /// commanded radians (dead band and backlash together; 0: none).
  double hysteresis = 0.0;
  /// The dead band's part of the hysteresis: a servo stops `shortfall` short of a command on
  /// average (commanded radians), and its gears' backlash is the rest (hysteresis = 2 shortfall +
  /// backlash). At rest the two look alike; they part when the platform reverses: the motor sets
  /// off from where it stopped short, ahead of the command in the new direction, and the output
  /// waits for the gears' play. 0: all of it backlash (the platform moves as it rests, half the
  /// hysteresis behind the command: the model before the servo-lag step measured it).
  double shortfall = 0.0;
  /// The platform follows the angle sent this late (seconds): the servo's control loop.
  double lag_s = 0.0;
  /// Bearing play: the rotating part tilts by wobble x sin(true angle) about a direction square
  /// to the axis, fixed to the base (wobbleAcross; radians; 0: a perfect line axis). The virtual
  /// rig's true axes have it; the motor-axis fit estimates it (MotorCalibrationOptions::
  /// fit_wobble): a line fitted to such an axis by its images leaves 0.02 deg over pan +-30 deg.
  double wobble = 0.0;
  /// Which direction square to the axis the wobble tilts about: defaultAcross turned by this about
  /// the axis (radians).
  double wobble_phase = 0.0;

  /// Square to `direction`: direction x X, or direction x Z for an axis near X (unit).
  static Eigen::Vector3d defaultAcross(const Eigen::Vector3d& direction);
  /// The wobble's tilt direction (unit, square to the axis).
  Eigen::Vector3d wobbleAcross() const;
  /// Sets wobble and wobble_phase from the tilt per unit sin(angle) as a rotation vector (its
  /// part along the axis is dropped).
  void setWobbleVector(const Eigen::Vector3d& rotation_per_sin);
  /// wobble x wobbleAcross().
  Eigen::Vector3d wobbleVector() const { return wobble * wobbleAcross(); }

  double trueAngle(double commanded) const { return gain * commanded + offset; }
  /// The commanded angle the platform really stands at after coming from `came_from` (the
  /// sign of its last motion, MotorReading): half the hysteresis short of the command.
  double restingCommand(double commanded, int came_from) const {
    return commanded - 0.5 * hysteresis * (came_from > 0 ? 1.0 : came_from < 0 ? -1.0 : 0.0);
  }
  double backlash() const { return hysteresis - 2.0 * shortfall; }
  /// Where the platform is (commanded units) while the angle sent (`sent`, already lagged) moves
  /// in `moving_direction` (its sign): the move began at `start` after a motion in `previous`
  /// (sign; 0: not known) and goes to `target` (NaN: not known yet). Moving on the way it came, the
  /// platform trails the command by half the hysteresis, as it rests; reversing, it stands where it
  /// rested until the motor has taken up the gears' play, then follows the motor, which leads the
  /// command by the shortfall it stopped with, half the backlash behind it; it stops where it
  /// will rest, half the hysteresis short of the target.
  double followingCommand(double sent, int moving_direction, double start, int previous,
                          double target) const;
  double commandedAngle(double true_angle) const { return (true_angle - offset) / gain; }
  /// The rigid motion of the link when the servo is commanded to `commanded` radians.
  Eigen::Isometry3d motion(double commanded) const;
  /// Empty when valid; otherwise a reason naming the field.
  std::string invalidReason() const;

  /// The paper's axis: through the origin (the front camera centre), gain 1, offset 0.
  static MotorAxis pure(const Eigen::Vector3d& unit_direction);
};

}  // namespace air
