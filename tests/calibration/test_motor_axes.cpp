#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "calibration/calibration_steps.hpp"
#include "calibration/motor_axis_calibration.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "synthetic_views.hpp"

namespace air {
namespace {

// The imperfect rig of the virtual rig's scenes: axes ~1-2 deg off, points a few cm off the
// camera centre, gains a few per cent off, offsets of a degree or two.
PanTiltKinematics trueRig() {
  PanTiltKinematics k;
  k.pan.direction = Eigen::Vector3d(0.026, -0.9993, 0.021).normalized();
  k.pan.point = Eigen::Vector3d(0.035, 0.06, -0.045);
  k.pan.gain = 1.027;
  k.pan.offset = degToRad(1.3);
  k.tilt.direction = Eigen::Vector3d(0.9994, 0.017, -0.028).normalized();
  k.tilt.point = Eigen::Vector3d(-0.01, 0.04, -0.03);
  k.tilt.gain = 0.968;
  k.tilt.offset = degToRad(-1.7);
  return k;
}

struct Captures {
  MotorCalibrationInput input;
};

// What every synthetic sweep here starts from: the Kinect v2 colour camera 52 mm beside the front
// (depth) frame, the truth's chain order, no captures yet.
MotorCalibrationInput sweepInput(const PanTiltKinematics& truth) {
  MotorCalibrationInput in;
  in.camera = testing::kinectV2Color();
  in.color_from_front.translation() = Eigen::Vector3d(-0.052, 0.0, 0.0);
  in.order = truth.order;
  return in;
}

// A 9x6 printed board of `square` metres.
BoardSpec nineBySix(double square) {
  BoardSpec board;
  board.cols = 9;
  board.rows = 6;
  board.square = square;
  return board;
}

Captures makeCaptures(const PanTiltKinematics& truth, double pan_span_deg, double noise_px,
                      unsigned seed) {
  Captures c;
  c.input = sweepInput(truth);
  MotorCalibrationInput& in = c.input;
  const BoardSpec board = nineBySix(0.06);
  // The board hangs 1.6 m in front of the rig at its zero pose, slightly turned.
  const Eigen::Isometry3d world_from_board =
      poseFromRotationVector({0.05, 0.15, 0.02}, {-0.24, -0.15, 1.6});
  std::mt19937 rng(seed);
  auto add = [&](std::vector<AxisSample>* list, double pan, double tilt) {
    AxisSample s;
    s.label = "pan " + std::to_string(radToDeg(pan)) + " tilt " + std::to_string(radToDeg(tilt));
    s.commanded = {pan, tilt};
    const Eigen::Isometry3d color_from_board =
        in.color_from_front * truth.worldFromFront(pan, tilt).inverse() * world_from_board;
    if (testing::synthesizeCorners(in.camera, color_from_board, board, noise_px, rng,
                                   &s.image_points, &s.object_points))
      list->push_back(s);
  };
  for (double d = -pan_span_deg / 2; d <= pan_span_deg / 2 + 1e-9; d += pan_span_deg / 12)
    add(&in.pan_sweep, degToRad(d), 0.0);
  for (double d = -20.0; d <= 20.0 + 1e-9; d += 4.0) add(&in.tilt_sweep, 0.0, degToRad(d));
  for (double p : {-20.0, 20.0})
    for (double t : {-12.0, 12.0}) add(&in.extra, degToRad(p), degToRad(t));
  // Which servo stop each capture saw, numbered as the drivers count moves
  // (MotorReading::pan_moves): a new stop whenever that axis's command changes.
  int pan_stop = 0, tilt_stop = 0;
  PanTilt at{0.0, 0.0};
  for (auto* list : {&in.pan_sweep, &in.tilt_sweep, &in.extra})
    for (AxisSample& s : *list) {
      if (s.commanded.pan != at.pan) ++pan_stop;
      if (s.commanded.tilt != at.tilt) ++tilt_stop;
      at = s.commanded;
      s.pan_stop = pan_stop;
      s.tilt_stop = tilt_stop;
    }
  return c;
}

double lineDistanceMm(const MotorAxis& a, const MotorAxis& b) {
  // Distance between the points closest to the origin of each line.
  const Eigen::Vector3d pa = a.point - a.direction * a.direction.dot(a.point);
  const Eigen::Vector3d pb = b.point - b.direction * b.direction.dot(b.point);
  return 1000.0 * (pa - pb).norm();
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return radToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

TEST(MotorAxisCalibration, GaugeChangeKeepsEveryPose) {
  const PanTiltKinematics truth = trueRig();
  Eigen::Isometry3d world_from_new;
  const PanTiltKinematics g = toCommandedZeroGauge(truth, &world_from_new);
  for (double pan : {-0.5, 0.0, 0.3})
    for (double tilt : {-0.3, 0.2}) {
      const Eigen::Isometry3d a = truth.worldFromFront(pan, tilt);
      const Eigen::Isometry3d b = world_from_new * g.worldFromFront(pan, tilt);
      EXPECT_LT((a.matrix() - b.matrix()).norm(), 1e-12);
    }
  EXPECT_LT((g.worldFromFront(0, 0).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
}

// Issue 3's targets for the full model: direction <= 0.05 deg, point <= 1 mm, gain <= 0.2 %.
// Corner noise 0.1 px is what findChessboardCornersSB reaches on sharp images.
TEST(MotorAxisCalibration, FullModelRecoversTheTrueAxes) {
  const PanTiltKinematics truth = toCommandedZeroGauge(trueRig());
  const Captures c = makeCaptures(trueRig(), 60.0, 0.1, 5);
  ASSERT_GE(c.input.pan_sweep.size(), 10u);
  ASSERT_GE(c.input.tilt_sweep.size(), 8u);
  // These servos stop exactly where commanded, and the model is told so (repeatability 0): a
  // stop free within the default 0.05 deg costs information that only the commands give here
  // (the tilt point then 1.03 mm off, 0.70 mm exact).
  MotorCalibrationOptions exact_servos;
  exact_servos.servo_repeatability_deg = 0.0;
  // The intrinsics are exact here.
  const MotorCalibrationResult r = calibrateMotorAxes(c.input, exact_servos);
  const PanTiltKinematics& k = r.full.kinematics;
  EXPECT_LT(angleDeg(k.pan.direction, truth.pan.direction), 0.05);
  EXPECT_LT(angleDeg(k.tilt.direction, truth.tilt.direction), 0.05);
  EXPECT_LT(lineDistanceMm(k.pan, truth.pan), 1.0);
  EXPECT_LT(lineDistanceMm(k.tilt, truth.tilt), 1.0);
  EXPECT_LT(std::abs(k.pan.gain / truth.pan.gain - 1.0), 0.002);
  EXPECT_LT(std::abs(k.tilt.gain / truth.tilt.gain - 1.0), 0.002);
  // The fit reaches the noise floor (0.1 px per coordinate = 0.14 px per corner).
  EXPECT_LT(r.full.rms_px, 0.2);
  // The paper's model cannot explain offset axes and gain errors: clearly worse, and said so.
  EXPECT_GT(r.paper.rms_px, 3.0 * r.full.rms_px);
  EXPECT_TRUE(r.full_model_supported) << r.verdict;
  // Forcing the axes through the camera centre with gain 1 bends the directions away from the
  // truth.
  EXPECT_GT(angleDeg(r.paper.kinematics.pan.direction, truth.pan.direction),
            3.0 * angleDeg(k.pan.direction, truth.pan.direction));
}

// Hobby servos (design.md §6, sensors.md): the platform rests short of each command on the side
// it came from (hysteresis: backlash 0.5 deg + dead band), and where in the dead band it stops
// scatters from command to command (here uniform +-0.075 deg, as the virtual rig's servos). The
// sweeps go up, then back through every other pose. Captures of one stop of an axis (the held
// axis through a whole sweep) say so, as the drivers' move counts do.
MotorCalibrationInput scatteredServoCaptures(const PanTiltKinematics& truth, unsigned seed) {
  const double hysteresis = degToRad(1.1);
  MotorCalibrationInput in = sweepInput(truth);
  const BoardSpec board = nineBySix(0.06);
  const Eigen::Isometry3d world_from_board =
      poseFromRotationVector({0.05, 0.15, 0.02}, {-0.24, -0.15, 1.6});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> scatter(-degToRad(0.075), degToRad(0.075));
  PanTilt at{0.0, 0.0};
  int pan_dir = 0, tilt_dir = 0;
  double pan_scatter = 0.0, tilt_scatter = 0.0;  // an axis not commanded anew stays put
  int pan_stop = 0, tilt_stop = 0;               // and the captures say so
  auto visit = [&](std::vector<AxisSample>* list, double pan, double tilt) {
    if (pan != at.pan) {
      pan_dir = pan > at.pan ? 1 : -1;
      pan_scatter = scatter(rng);
      ++pan_stop;
    }
    if (tilt != at.tilt) {
      tilt_dir = tilt > at.tilt ? 1 : -1;
      tilt_scatter = scatter(rng);
      ++tilt_stop;
    }
    at = {pan, tilt};
    // Where the platform really rests (commanded units).
    const PanTilt rest{pan - pan_dir * (0.5 * hysteresis + pan_scatter),
                       tilt - tilt_dir * (0.5 * hysteresis + tilt_scatter)};
    AxisSample s;
    s.label = std::to_string(list->size());
    s.commanded = {pan, tilt};
    s.pan_direction = pan_dir;
    s.tilt_direction = tilt_dir;
    s.pan_stop = pan_stop;
    s.tilt_stop = tilt_stop;
    const Eigen::Isometry3d color_from_board =
        in.color_from_front * truth.worldFromFront(rest).inverse() * world_from_board;
    if (testing::synthesizeCorners(in.camera, color_from_board, board, 0.1, rng, &s.image_points,
                                   &s.object_points))
      list->push_back(s);
  };
  for (int i = 0; i <= 12; ++i) visit(&in.pan_sweep, degToRad(-30.0 + 5.0 * i), 0.0);
  for (int i = 11; i >= 1; i -= 2) visit(&in.pan_sweep, degToRad(-30.0 + 5.0 * i), 0.0);
  for (int i = 0; i <= 12; ++i) visit(&in.tilt_sweep, 0.0, degToRad(-18.0 + 3.0 * i));
  for (int i = 11; i >= 1; i -= 2) visit(&in.tilt_sweep, 0.0, degToRad(-18.0 + 3.0 * i));
  for (double p : {-20.0, 20.0})
    for (double t : {-12.0, 12.0}) visit(&in.extra, degToRad(p), degToRad(t));
  return in;
}

// The full model fits the hysteresis, and each stop's own deviation (held to the servos'
// repeatability by a prior weighed against the corners' noise) keeps the scatter out of the
// axes. Over twelve draws of the scatter and the noise (one draw is a poor figure: the tilt
// axis's point, seen over a 36 deg sweep from 1.6 m, moves 0.9 mm RMS between draws, up to
// 2.2 mm), against the truthful-rig issue's targets: points within 2 mm RMS, every gain within
// 0.2 %.
TEST(MotorAxisCalibration, FullModelFitsTheServosHysteresisDespiteTheirScatter) {
  const PanTiltKinematics truth = trueRig();
  // The truth in the gauge: world at commanded (0, 0) before any motion (direction 0).
  const PanTiltKinematics g = toCommandedZeroGauge(truth);
  // The truth's axes are lines here and the figures below are the directions': with the wobble
  // fitted as well (on by default), a direction trades against its axis's wobble (0.031 deg RMS
  // with shared stops, the pose they give as good), which is not what this test is about.
  MotorCalibrationOptions lines;
  lines.fit_wobble = false;
  MotorCalibrationOptions rigid = lines;
  rigid.servo_repeatability_deg = 0.0;
  double ss_point = 0.0, ss_direction = 0.0, ss_direction_own = 0.0, ss_hysteresis = 0.0;
  double point_sum = 0.0, point_sum_rigid = 0.0, ss_gain_z = 0.0;
  const int draws = 12;
  for (int seed = 1; seed <= draws; ++seed) {
    SCOPED_TRACE("draw " + std::to_string(seed));
    MotorCalibrationInput in = scatteredServoCaptures(truth, static_cast<unsigned>(seed));
    ASSERT_GE(in.pan_sweep.size(), 17u);
    const MotorModelFit full = calibrateMotorAxes(in, lines).full;
    const PanTiltKinematics& k = full.kinematics;
    // The gains' standard errors, against what each draw's gains really missed by.
    ASSERT_GT(full.pan_gain_sd, 0.0);
    ASSERT_GT(full.tilt_gain_sd, 0.0);
    ss_gain_z += std::pow((k.pan.gain - g.pan.gain) / full.pan_gain_sd, 2) +
                 std::pow((k.tilt.gain - g.tilt.gain) / full.tilt_gain_sd, 2);
    // The servos stopped 0.043 deg RMS off the mean stop (uniform +-0.075).
    EXPECT_NEAR(full.stop_rms_deg, 0.043, 0.02);
    EXPECT_LT(full.rms_with_stops_px, full.rms_px);
    // The hysteresis is the difference of the stops from above and below: 13 and 6 of them, each
    // +-0.075 deg uniform (0.043 RMS), know it to 0.042 deg RMS; 0.15 is 3.5 of those.
    EXPECT_NEAR(radToDeg(k.pan.hysteresis), 1.1, 0.15);
    EXPECT_NEAR(radToDeg(k.tilt.hysteresis), 1.1, 0.15);
    ss_hysteresis += std::pow(radToDeg(k.pan.hysteresis) - 1.1, 2) +
                     std::pow(radToDeg(k.tilt.hysteresis) - 1.1, 2);
    EXPECT_LT(std::abs(k.pan.gain / g.pan.gain - 1.0), 0.002);
    EXPECT_LT(std::abs(k.tilt.gain / g.tilt.gain - 1.0), 0.002);
    ss_point +=
        std::pow(lineDistanceMm(k.pan, g.pan), 2) + std::pow(lineDistanceMm(k.tilt, g.tilt), 2);
    ss_direction += std::pow(angleDeg(k.pan.direction, g.pan.direction), 2) +
                    std::pow(angleDeg(k.tilt.direction, g.tilt.direction), 2);
    point_sum += lineDistanceMm(k.pan, g.pan) + lineDistanceMm(k.tilt, g.tilt);
    // Without the deviations the scatter bends the axes: the servo model must not be fitted as
    // if the servos stopped exactly where the model says.
    const PanTiltKinematics bent = calibrateMotorAxes(in, rigid).full.kinematics;
    point_sum_rigid += lineDistanceMm(bent.pan, g.pan) + lineDistanceMm(bent.tilt, g.tilt);
    // A deviation of its own for every capture lets the held axis's deviations grow with the
    // swept angle, which turns the held axis's direction (only the prior holds them back).
    for (auto* list : {&in.pan_sweep, &in.tilt_sweep, &in.extra})
      for (AxisSample& s : *list) s.pan_stop = s.tilt_stop = -1;
    const PanTiltKinematics own = calibrateMotorAxes(in, lines).full.kinematics;
    ss_direction_own += std::pow(angleDeg(own.pan.direction, g.pan.direction), 2) +
                        std::pow(angleDeg(own.tilt.direction, g.tilt.direction), 2);
  }
  const double point_rms = std::sqrt(ss_point / (2 * draws));
  const double direction_rms = std::sqrt(ss_direction / (2 * draws));
  const double direction_rms_own = std::sqrt(ss_direction_own / (2 * draws));
  // Measured: points 0.76 mm RMS; directions 0.008 deg RMS with shared stops, 0.022 with a stop
  // per capture (issue 3's target 0.05 deg); hysteresis 0.019 deg RMS.
  EXPECT_LT(point_rms, 2.0);
  EXPECT_LT(std::sqrt(ss_hysteresis / (2 * draws)), 0.042);
  EXPECT_LT(direction_rms, 0.05);
  EXPECT_LT(direction_rms, 0.5 * direction_rms_own);
  EXPECT_GT(point_sum_rigid, point_sum);
  // The gains' reported standard errors are their errors' size: over 24 gains the RMS of error /
  // standard error is 1 within its own spread (a chi with 24 degrees of freedom: 0.72-1.28 at
  // 95 %); 0.6-1.5 leaves room for the prior's weighing, and fails an error off by half or more.
  const double gain_z = std::sqrt(ss_gain_z / (2 * draws));
  EXPECT_GT(gain_z, 0.6);
  EXPECT_LT(gain_z, 1.5);
}

// The largest angle (deg) between two kinematics' front poses over the working range (pan
// +-30, tilt +-20 deg): at 2 m, 0.01 deg is 0.34 projector px at fx 1920.
double worstPoseDeg(const PanTiltKinematics& a, const PanTiltKinematics& b) {
  double worst = 0.0;
  for (double pan = -30.0; pan <= 30.0; pan += 5.0)
    for (double tilt = -20.0; tilt <= 20.0; tilt += 5.0) {
      const Eigen::Isometry3d d = a.worldFromFront(degToRad(pan), degToRad(tilt)).inverse() *
                                  b.worldFromFront(degToRad(pan), degToRad(tilt));
      worst =
          std::max(worst, radToDeg(rotationAngleBetween(d.linear(), Eigen::Matrix3d::Identity())));
    }
  return worst;
}

// Captures of the motor-axes step's own plan (SweepPlan::poses) of the calibration scene's axis
// board (9x6, 55 mm, 1.5 m ahead, turned 25 deg), the servos stopping where commanded.
MotorCalibrationInput planCaptures(const PanTiltKinematics& truth, double noise_px, unsigned seed) {
  MotorCalibrationInput in = sweepInput(truth);
  const BoardSpec board = nineBySix(0.055);
  const Eigen::Isometry3d world_from_board =
      poseFromRotationVector({0.0, degToRad(25.0), 0.0}, {-0.15, -0.15, 1.5});
  std::mt19937 rng(seed);
  int pan_stop = 0, tilt_stop = 0;
  PanTilt at{0.0, 0.0};
  for (const SweepPose& p : SweepPlan{}.poses()) {
    AxisSample s;
    s.label = std::to_string(radToDeg(p.pose.pan)) + " " + std::to_string(radToDeg(p.pose.tilt));
    s.commanded = p.pose;
    if (p.pose.pan != at.pan) ++pan_stop;
    if (p.pose.tilt != at.tilt) ++tilt_stop;
    at = p.pose;
    s.pan_stop = pan_stop;
    s.tilt_stop = tilt_stop;
    const Eigen::Isometry3d color_from_board =
        in.color_from_front * truth.worldFromFront(p.pose.pan, p.pose.tilt).inverse() *
        world_from_board;
    if (testing::synthesizeCorners(in.camera, color_from_board, board, noise_px, rng,
                                   &s.image_points, &s.object_points))
      (p.sweep == SweepPose::Sweep::Pan    ? in.pan_sweep
       : p.sweep == SweepPose::Sweep::Tilt ? in.tilt_sweep
                                           : in.extra)
          .push_back(s);
  }
  return in;
}

// Axes that wobble as the virtual rig's do (0.05 deg, each in its own direction square to the
// axis), seen through the step's own plan: the full model estimates each wobble's size and
// direction, and the platform's pose then follows the truth over the working range far better
// than the best line the images allow (fit_wobble off): a wobble tilts the link by sin(angle),
// a turned line by angle and 1 - cos(angle), and the corners weigh the two unevenly (a scratch
// study of this plan, 0.1 px corners: 0.0248 deg off as lines, 0.0082 with the wobble; with no
// wobble in the truth the wobble fit costs 0.0046 against 0.0030 deg). Over four draws.
TEST(MotorAxisCalibration, FullModelEstimatesTheAxesWobble) {
  PanTiltKinematics truth = trueRig();
  truth.pan.wobble = degToRad(0.05);
  truth.pan.wobble_phase = 0.4;
  truth.tilt.wobble = degToRad(0.05);
  truth.tilt.wobble_phase = -1.1;
  const PanTiltKinematics g = toCommandedZeroGauge(truth);
  MotorCalibrationOptions exact;  // the servos stop where commanded here
  exact.servo_repeatability_deg = 0.0;
  MotorCalibrationOptions lines = exact;
  lines.fit_wobble = false;
  double with = 0.0, without = 0.0, ss_wobble = 0.0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE(seed);
    const MotorCalibrationInput in = planCaptures(truth, 0.1, seed);
    // This rig's axes and offsets are not the scene's: at the plan's far end one capture may
    // lose a corner of the board (and is left out, as the step leaves it).
    ASSERT_GE(in.pan_sweep.size() + in.tilt_sweep.size() + in.extra.size() + 2,
              SweepPlan{}.poses().size());
    const PanTiltKinematics k = calibrateMotorAxes(in, exact).full.kinematics;
    const PanTiltKinematics l = calibrateMotorAxes(in, lines).full.kinematics;
    EXPECT_EQ(l.pan.wobble, 0.0);
    with = std::max(with, worstPoseDeg(k, g));
    without = std::max(without, worstPoseDeg(l, g));
    for (const auto& [fitted, true_axis] : {std::pair{k.pan, g.pan}, std::pair{k.tilt, g.tilt}})
      ss_wobble += (fitted.wobbleVector() - true_axis.wobbleVector()).squaredNorm();
  }
  EXPECT_GT(without, 0.015);
  EXPECT_LT(with, 0.5 * without);
  // The wobble itself is known coarsely (it trades against its axis's direction, from which it
  // differs by 1 - cos(angle): 0.031 deg RMS measured, size and direction together), but nearer
  // the truth than a line's none (0.05).
  EXPECT_LT(radToDeg(std::sqrt(ss_wobble / 8.0)), 0.05);
}

// A lens model from a few hand-held views is off at the image edges, where the sweeps put the
// board; refining it with the axes recovers the gain that the wrong lens model would bias.
TEST(MotorAxisCalibration, RefiningTheLensRemovesItsBiasFromTheAxes) {
  const PanTiltKinematics truth = toCommandedZeroGauge(trueRig());
  Captures c = makeCaptures(trueRig(), 60.0, 0.1, 6);
  c.input.camera.fx *= 1.002;  // 0.2 % focal error and a distortion error, typical of a quick
  c.input.camera.fy *= 1.002;  // intrinsics calibration that missed the image corners
  c.input.camera.dist[0] += 0.01;
  MotorCalibrationOptions fixed_lens;
  fixed_lens.refine_intrinsics = false;
  fixed_lens.fit_wobble =
      false;  // line axes here: a fitted wobble only adds variance (fx 0.1006 %)
  const MotorCalibrationResult biased = calibrateMotorAxes(c.input, fixed_lens);
  MotorCalibrationOptions refine_lens;
  refine_lens.refine_intrinsics = true;
  refine_lens.fit_wobble = false;
  const MotorCalibrationResult refined = calibrateMotorAxes(c.input, refine_lens);
  const double biased_gain = std::abs(biased.full.kinematics.pan.gain / truth.pan.gain - 1.0);
  const double refined_gain = std::abs(refined.full.kinematics.pan.gain / truth.pan.gain - 1.0);
  EXPECT_GT(biased_gain, 0.002);   // the wrong lens shows as a gain error over the target
  EXPECT_LT(refined_gain, 0.002);  // refined: within issue 3's 0.2 %
  // Started 0.2 % off: refined to within 0.1 % (the focal length trades a little with the gains).
  EXPECT_LT(std::abs(refined.full.camera.fx / testing::kinectV2Color().fx - 1.0), 0.001);
  EXPECT_LT(refined.full.rms_px, 0.2);  // back at the noise floor
}

// The servo-lag step reads each frame's angle from the board's corners through the rig's model
// (anglesFromCorners). On the virtual rig a corner detector's errors scale a board's corners by up
// to 1.3e-4 about their centre, frame by frame (seed 3, detected against projected); a board
// pose's own rotation turns that into 0.01 deg, which read the servo-lag step's travel up to 0.05 %
// short. The bearing does not scale: from the same corners the angles stay within 0.002 deg
// (0.03 px of noise over 54 corners at f = 1060 px is 3e-4 deg; the scale moves the
// foreshortened board's centre by a little), and the travel's slope within 0.01 %.
TEST(MotorAxisCalibration, AnglesFromCornersReadTheTurnFromTheBoardsBearing) {
  const PanTiltKinematics truth = trueRig();
  const MotorCalibrationInput in = sweepInput(truth);
  const BoardSpec board = nineBySix(0.055);
  // As the calibration scene's axis board: 1.5 m ahead, turned 25 deg about the vertical.
  const Eigen::Isometry3d world_from_board =
      poseFromRotationVector({0.0, degToRad(25.0), 0.0}, {-0.2, -0.15, 1.5});
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> scale(0.0, 1.3e-4);
  double worst_fit = 0.0;
  double worst_pose = 0.0;
  std::vector<std::pair<double, double>> travel;  // (true, read by the bearing) pan, degrees
  for (double d = -12.5; d <= 12.5 + 1e-9; d += 1.0) {
    const PanTilt a{degToRad(d), degToRad(3.0)};
    const Eigen::Isometry3d color_from_board =
        in.color_from_front * truth.worldFromFront(a).inverse() * world_from_board;
    std::vector<cv::Point2f> corners;
    std::vector<cv::Point3f> points;
    ASSERT_TRUE(testing::synthesizeCorners(in.camera, color_from_board, board, 0.03, rng, &corners,
                                           &points));
    // Exact corners: the angles come back.
    std::vector<cv::Point2f> exact;
    std::mt19937 none(1);
    ASSERT_TRUE(
        testing::synthesizeCorners(in.camera, color_from_board, board, 0.0, none, &exact, &points));
    const PanTilt start{a.pan + degToRad(0.3), a.tilt - degToRad(0.2)};
    double rms = 1.0;
    const auto back = anglesFromCorners(truth, in.color_from_front, in.camera, world_from_board,
                                        points, exact, start, &rms);
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR(back->pan, a.pan, 1e-7);
    EXPECT_NEAR(back->tilt, a.tilt, 1e-7);
    EXPECT_LT(rms, 1e-3);
    // The detector's scale about the corners' centre, then the angles from the bearing and from
    // the board pose's rotation.
    cv::Point2f centre(0.0f, 0.0f);
    for (const cv::Point2f& c : corners) centre += c;
    centre *= 1.0f / static_cast<float>(corners.size());
    const float k = static_cast<float>(scale(rng));
    for (cv::Point2f& c : corners) c = centre + (c - centre) * (1.0f + k);
    const auto fit = anglesFromCorners(truth, in.color_from_front, in.camera, world_from_board,
                                       points, corners, start);
    ASSERT_TRUE(fit.has_value());
    worst_fit = std::max(worst_fit, std::abs(radToDeg(fit->pan - a.pan)));
    travel.emplace_back(d, radToDeg(fit->pan));
    const auto pose = cameraFromBoard(points, corners, in.camera);
    ASSERT_TRUE(pose.has_value());
    const Eigen::Isometry3d world_from_front =
        world_from_board * (in.color_from_front.inverse() * *pose).inverse();
    const auto by_pose = truth.anglesFor(world_from_front.linear(), 0.02);
    ASSERT_TRUE(by_pose.has_value());
    worst_pose = std::max(worst_pose, std::abs(radToDeg(by_pose->pan - a.pan)));
  }
  EXPECT_LT(worst_fit, 0.002);
  double mx = 0.0, my = 0.0;
  for (const auto& [x, y] : travel) {
    mx += x;
    my += y;
  }
  mx /= static_cast<double>(travel.size());
  my /= static_cast<double>(travel.size());
  double sxx = 0.0, sxy = 0.0;
  for (const auto& [x, y] : travel) {
    sxx += (x - mx) * (x - mx);
    sxy += (x - mx) * (y - my);
  }
  EXPECT_NEAR(sxy / sxx, 1.0, 1e-4);  // the travel's gain within 0.01 %
  // The second reading, for contrast: the same corners, several times further off.
  EXPECT_GT(worst_pose, 3.0 * worst_fit) << "pose " << worst_pose << " fit " << worst_fit;
}

TEST(MotorAxisCalibration, PerfectRigIsExplainedByThePaperModel) {
  PanTiltKinematics ideal;
  ideal.pan = MotorAxis::pure(Eigen::Vector3d(0.0, -1.0, 0.0));
  ideal.tilt = MotorAxis::pure(Eigen::Vector3d(1.0, 0.0, 0.0));
  const Captures c = makeCaptures(ideal, 60.0, 0.1, 9);
  const MotorCalibrationResult r = calibrateMotorAxes(c.input);
  EXPECT_FALSE(r.full_model_supported) << r.verdict;
  EXPECT_LT(r.paper.rms_px, 0.2);
}

TEST(MotorAxisCalibration, RefusesASweepTooSmall) {
  Captures c = makeCaptures(trueRig(), 6.0, 0.1, 1);
  try {
    calibrateMotorAxes(c.input);
    FAIL() << "a 6 degree pan sweep must be refused";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("pan sweep spans"), std::string::npos) << e.what();
  }
}

// The wizard refuses such a sweep before anything is captured.
TEST(MotorAxisCalibration, TheStepRefusesASweepPlanTooSmallUpFront) {
  SweepPlan plan;
  EXPECT_EQ(plan.invalidReason(), "");
  plan.tilt_span_deg = 8.0;
  EXPECT_NE(plan.invalidReason().find("tilt sweep spans 8.0 deg"), std::string::npos)
      << plan.invalidReason();
  EXPECT_THROW(makeMotorAxesStep(BoardSpec{}, plan), InvalidInput);
  plan = SweepPlan{};
  plan.steps = 2;
  EXPECT_NE(plan.invalidReason().find("steps"), std::string::npos) << plan.invalidReason();
  EXPECT_NO_THROW(makeMotorAxesStep(BoardSpec{}, SweepPlan{}));
}

TEST(MotorAxisCalibration, RefusesTooFewCaptures) {
  Captures c = makeCaptures(trueRig(), 60.0, 0.1, 1);
  c.input.tilt_sweep.resize(2);
  try {
    calibrateMotorAxes(c.input);
    FAIL() << "two tilt captures must be refused";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("tilt sweep has 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace air
