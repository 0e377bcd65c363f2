// The virtual rig's imperfections (resources/scenes/README.md, "Imperfections"): each present by
// default, of its documented size, and gone when its scene key turns it off. Design.md §6,
// "Truth and factory": devices report only what real ones report.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "sim/factory_models.hpp"
#include "sim/virtual_rig.hpp"
#include "sim/virtual_servo.hpp"
#include "test_sensor_scenes.hpp"

namespace air::sim {
namespace {

SceneDescription calibrationScene() {
  setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
  return loadScene("calibration");
}

double rotationDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return radToDeg(rotationAngleBetween(a.linear(), b.linear()));
}

// Each error is its size times a factor in [0.5, 1] (factory_models.hpp); a bound a hair wider
// absorbs rounding.
void expectSized(double error, double size, const char* what) {
  SCOPED_TRACE(what);
  EXPECT_GE(std::abs(error), 0.5 * size - 1e-9);
  EXPECT_LE(std::abs(error), size + 1e-9);
}

TEST(FactoryModels, DifferFromTheTruthByTheDocumentedSizes) {
  const SceneDescription scene = calibrationScene();
  ASSERT_TRUE(scene.imperfections.factory_models);  // on by default in every shipped scene
  const FactoryErrors& e = scene.imperfections.factory;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    for (const FactoryCamera cam : {FactoryCamera::Front, FactoryCamera::Rear}) {
      SCOPED_TRACE("seed " + std::to_string(seed) +
                   (cam == FactoryCamera::Front ? " front" : " rear"));
      const RgbdIntrinsics& t = cam == FactoryCamera::Front ? scene.truth.front : scene.truth.rear;
      const RgbdIntrinsics f = factoryModel(t, e, seed, cam);
      const double s = cam == FactoryCamera::Rear ? e.rear_scale : 1.0;
      expectSized(100.0 * (f.depth.fx / t.depth.fx - 1.0), s * e.depth_focal_pct, "depth fx");
      expectSized(100.0 * (f.depth.fy / t.depth.fy - 1.0), s * e.depth_focal_pct, "depth fy");
      expectSized(f.depth.cx - t.depth.cx, s * e.depth_principal_px, "depth cx");
      expectSized(f.depth.cy - t.depth.cy, s * e.depth_principal_px, "depth cy");
      expectSized(f.depth.dist[0] - (t.depth.dist.empty() ? 0.0 : t.depth.dist[0]), s * e.depth_k1,
                  "depth k1");
      expectSized(100.0 * (f.color.fx / t.color.fx - 1.0), s * e.color_focal_pct, "colour fx");
      expectSized(f.color.cx - t.color.cx, s * e.color_principal_px * t.color.width / 1920.0,
                  "colour cx");
      expectSized(rotationDeg(f.color_from_depth, t.color_from_depth), s * e.color_from_depth_deg,
                  "color_from_depth rotation");
      // The rotation error also turns the true baseline (5 cm at most 0.8 deg: 0.7 mm).
      const double shift_mm =
          1000.0 * (f.color_from_depth.translation() - t.color_from_depth.translation()).norm();
      EXPECT_GE(shift_mm, 0.5 * s * e.color_from_depth_mm - 0.75);
      EXPECT_LE(shift_mm, s * e.color_from_depth_mm + 0.75);
    }
  }
  // One camera's factory model is the same for one seed in every scene, and differs by seed.
  const RgbdIntrinsics a = factoryModel(scene.truth.front, e, 3, FactoryCamera::Front);
  const RgbdIntrinsics b = factoryModel(scene.truth.front, e, 3, FactoryCamera::Front);
  const RgbdIntrinsics c = factoryModel(scene.truth.front, e, 4, FactoryCamera::Front);
  EXPECT_EQ(a.depth.fx, b.depth.fx);
  EXPECT_NE(a.depth.fx, c.depth.fx);
}

TEST(FactoryModels, AreWhatTheVirtualCamerasReportNeverTheTruth) {
  SceneDescription scene = calibrationScene();
  {
    VirtualRig rig(scene, 2);
    const RgbdIntrinsics front = rig.front().intrinsics();
    const RgbdIntrinsics expected =
        factoryModel(scene.truth.front, scene.imperfections.factory, 2, FactoryCamera::Front);
    EXPECT_EQ(front.depth.fx, expected.depth.fx);
    EXPECT_EQ(front.color.cy, expected.color.cy);
    EXPECT_NE(front.depth.fx, rig.truth().front.depth.fx);
    EXPECT_NE(rig.rear().intrinsics().color.fx, rig.truth().rear.color.fx);
    // ... while the images are rendered with the truth: a frame is the size the truth says.
    const auto frame = rig.front().grab();
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->depth.cols, rig.truth().front.depth.width);
  }
  scene.imperfections.factory_models = false;  // a test that needs the truth says so
  VirtualRig ideal(scene, 2);
  EXPECT_EQ(ideal.front().intrinsics().depth.fx, scene.truth.front.depth.fx);
  EXPECT_EQ(ideal.rear().intrinsics().color_from_depth.translation(),
            scene.truth.rear.color_from_depth.translation());
}

TEST(FactoryModels, SceneKeysTurnThemOffAndSizeThem) {
  const std::string path = ::testing::TempDir() + "imperfect.yaml";
  test::writeTextFile(path,
                      "name: t\nimperfections: {factory_models: false, servo_backlash: false, "
                      "servo_lag: false, factory_errors: {depth_focal_pct: 2.0}}\n");
  const SceneDescription s = loadScene(path);
  EXPECT_FALSE(s.imperfections.factory_models);
  EXPECT_FALSE(s.imperfections.servo_backlash);
  EXPECT_FALSE(s.imperfections.servo_lag);
  EXPECT_DOUBLE_EQ(s.imperfections.factory.depth_focal_pct, 2.0);
  EXPECT_EQ(s.truth.motors.pan.hysteresis, 0.0);
  EXPECT_EQ(s.truth.motors.pan.lag_s, 0.0);
  test::writeTextFile(path, "name: t\nimperfections: {factory_model: false}\n");
  try {
    loadScene(path);
    FAIL() << "a misspelt imperfection key was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("imperfections.factory_model"), std::string::npos)
        << e.what();
  }
}

// ------------------------------------------------------------------ lens model mismatch

// lens_mismatch is on by default (scene.hpp, since session 13): every shipped scene's true camera
// lenses have the terms, the projector's with its lens model (projector_distortion, on by default
// since session 21), and the keys turn them off.
TEST(LensMismatch, EveryTrueLensHasThinPrismTermsTheFactoryModelLacks) {
  setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
  for (const std::string& name : shippedScenes()) {
    SCOPED_TRACE(name);
    const SceneDescription scene = loadScene(name);
    ASSERT_TRUE(scene.imperfections.lens_mismatch);  // the documented default
    const double size = scene.imperfections.thin_prism;
    EXPECT_DOUBLE_EQ(size, 1e-3);                           // the documented size
    ASSERT_TRUE(scene.imperfections.projector_distortion);  // the documented default
    const SceneDescription without_projector_lens = test::loadWithImperfections(
        resourceDir() + "/scenes/" + name + ".yaml", "projector_distortion: false");
    EXPECT_TRUE(without_projector_lens.truth.projector.dist.empty());  // no lens model, no prism
    const RigCalibration& t = scene.truth;
    for (const PinholeCamera* c :
         {&t.front.color, &t.front.depth, &t.rear.color, &t.rear.depth, &t.projector}) {
      ASSERT_EQ(c->dist.size(), 12u);
      double largest = 0.0;
      for (std::size_t i = 8; i < 12; ++i) {
        EXPECT_LE(std::abs(c->dist[i]), size + 1e-15);
        EXPECT_GE(std::abs(c->dist[i]), 0.2 * size - 1e-15);  // weights 0.2-1
        largest = std::max(largest, std::abs(c->dist[i]));
      }
      EXPECT_GE(largest, 0.8 * size);  // each lens's largest weight is 0.8-1
    }
    for (const FactoryCamera cam : {FactoryCamera::Front, FactoryCamera::Rear}) {
      const RgbdIntrinsics f = reportedIntrinsics(scene, 1, cam);
      EXPECT_EQ(f.color.dist.size(), 5u);  // what a device reports: 5 coefficients
      EXPECT_EQ(f.depth.dist.size(), 5u);
    }
  }
  // Off: the scene's own distortion, as written.
  const SceneDescription off = test::loadWithImperfections(
      resourceDir() + "/scenes/calibration.yaml", "lens_mismatch: false");
  EXPECT_FALSE(off.imperfections.lens_mismatch);
  EXPECT_LE(off.truth.front.color.dist.size(), 8u);
  EXPECT_LE(off.truth.projector.dist.size(), 8u);
}

TEST(AxisWobble, TheTrueAxesWobbleByTheDocumentedSizeAndTheKeyTurnsItOff) {
  const SceneDescription scene = calibrationScene();
  ASSERT_TRUE(scene.imperfections.axis_wobble);
  EXPECT_NEAR(radToDeg(scene.servos.wobble), 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(scene.truth.motors.pan.wobble, scene.servos.wobble);
  EXPECT_DOUBLE_EQ(scene.truth.motors.tilt.wobble, scene.servos.wobble);
  // The virtual rig renders with it: the front camera's true pose at 40 deg of pan is off the
  // line axis's by the wobble's tilt.
  VirtualRig rig(scene, 1);
  rig.motors().command(degToRad(40.0), 0.0);
  rig.advance(1.0);
  MotorAxis line = scene.truth.motors.pan;
  line.wobble = 0.0;
  RigCalibration lines = scene.truth;
  lines.motors.pan = line;
  lines.motors.tilt.wobble = 0.0;
  const PanTilt at = rig.servoPosition();
  const double off = rotationDeg(rig.trueWorldFromFront(), lines.motors.worldFromFront(at));
  EXPECT_GT(off, 0.5 * 0.05 * std::sin(degToRad(35.0)));
  EXPECT_LT(off, 2.0 * 0.05);
  const std::string path = ::testing::TempDir() + "no_wobble.yaml";
  test::writeTextFile(path, "name: t\nimperfections: {axis_wobble: false}\n");
  EXPECT_EQ(loadScene(path).truth.motors.pan.wobble, 0.0);
}

// ------------------------------------------------------------------ servos

ServoConfig servoConfig() {
  ServoConfig c;  // the defaults every scene gets: 0.5 deg backlash, 0.75 deg dead band, 60 ms
  c.quantization = degToRad(0.1);
  c.max_speed = degToRad(300.0);
  return c;
}

TEST(ServoImperfections, ThePlatformRestsShortOfTheCommandOnTheSideItCameFrom) {
  const ServoConfig c = servoConfig();
  ASSERT_NEAR(radToDeg(c.backlash), 0.5, 1e-9);
  ASSERT_NEAR(radToDeg(c.dead_band), 0.75, 1e-9);
  // Where a servo rests: half the play plus 60-100 % of half the band short (virtual_servo.hpp).
  const double least = 0.5 * c.backlash + 0.6 * 0.5 * c.dead_band;
  const double most = 0.5 * c.backlash + 0.5 * c.dead_band;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    VirtualServo servo(c, -degToRad(170), degToRad(170), 0.0, 0, seed);
    Timestamp t = 0;
    for (const double target_deg : {20.0, -10.0, 5.0, 30.0, 12.5}) {
      const double from = servo.truePosition(t);
      const double target = servo.command(degToRad(target_deg), t);
      t += fromSeconds(1.0);
      const double rest = servo.truePosition(t);
      const double short_by = target > from ? target - rest : rest - target;
      EXPECT_GE(short_by, least - 1e-9) << target_deg;
      EXPECT_LE(short_by, most + 1e-9) << target_deg;
      // The drive reports what it sent: the command, not where the platform is.
      EXPECT_DOUBLE_EQ(servo.position(t), target);
      EXPECT_EQ(servo.direction(t), target > from ? 1 : -1);
    }
  }
}

TEST(ServoImperfections, ACommandInsideTheDeadBandDoesNotMoveIt) {
  VirtualServo servo(servoConfig(), -degToRad(170), degToRad(170), 0.0, 0, 7);
  servo.command(degToRad(10.0), 0);
  const double rest = servo.truePosition(fromSeconds(1.0));
  for (int k = 0; k < 10; ++k) servo.command(degToRad(10.0), fromSeconds(1.0 + k));  // repeated
  EXPECT_DOUBLE_EQ(servo.truePosition(fromSeconds(12.0)), rest);
  // The motor rests 0.225-0.375 deg short of 10 deg: 9.9 deg is inside its 0.375 deg half band.
  servo.command(degToRad(9.9), fromSeconds(12.0));
  EXPECT_DOUBLE_EQ(servo.truePosition(fromSeconds(13.0)), rest);
}

TEST(ServoImperfections, BacklashHoldsTheOutputOnAReversal) {
  ServoConfig c = servoConfig();
  c.dead_band = 0.0;  // backlash alone
  c.lag_s = 0.0;
  VirtualServo servo(c, -degToRad(170), degToRad(170));
  servo.command(degToRad(10.0), 0);
  EXPECT_NEAR(radToDeg(servo.truePosition(fromSeconds(1.0))), 9.75, 1e-9);  // half the play
  // Reversing: the motor turns 0.5 deg before the output moves at all.
  servo.command(0.0, fromSeconds(1.0));
  const double speed = degToRad(300.0);
  const Timestamp take_up = fromSeconds(1.0 + c.backlash / speed);
  EXPECT_NEAR(radToDeg(servo.truePosition(take_up - fromSeconds(0.0005))), 9.75, 1e-9);
  EXPECT_LT(servo.truePosition(take_up + fromSeconds(0.005)), degToRad(9.75));
  EXPECT_NEAR(radToDeg(servo.truePosition(fromSeconds(3.0))), 0.25, 1e-9);
}

TEST(ServoImperfections, ThePlatformLagsTheCommand) {
  ServoConfig c = servoConfig();
  c.dead_band = c.backlash = 0.0;  // the lag alone
  ASSERT_NEAR(c.lag_s, 0.06, 1e-12);
  VirtualServo servo(c, -degToRad(170), degToRad(170));
  servo.command(degToRad(60.0), 0);
  for (const double t : {0.03, 0.08, 0.15, 0.2, 0.25}) {
    SCOPED_TRACE(t);
    EXPECT_NEAR(servo.truePosition(fromSeconds(t)), servo.position(fromSeconds(t - c.lag_s)), 1e-9);
  }
  EXPECT_EQ(servo.truePosition(fromSeconds(0.05)), 0.0);  // not yet moving
}

TEST(ServoImperfections, TheVirtualDriveReportsOnlyWhatItSent) {
  const SceneDescription scene = calibrationScene();
  ASSERT_TRUE(scene.imperfections.servo_backlash);
  ASSERT_TRUE(scene.imperfections.servo_lag);
  VirtualRig rig(scene, 1);
  rig.motors().command(degToRad(20.0), degToRad(-10.0));
  rig.advance(0.05);  // mid-way: the ramp has moved, the platform (60 ms late) has not
  MotorReading r = rig.motors().read();
  EXPECT_GT(r.pan, degToRad(10.0));
  EXPECT_NEAR(rig.servoPosition().pan, 0.0, 1e-12);
  EXPECT_EQ(r.pan_direction, 1);
  EXPECT_EQ(r.tilt_direction, -1);
  rig.advance(1.0);
  r = rig.motors().read();
  EXPECT_FALSE(r.moving);
  EXPECT_NEAR(r.pan, degToRad(20.0), 1e-12);                     // the command
  EXPECT_LT(rig.servoPosition().pan, degToRad(20.0) - 0.004);    // the platform: short of it
  EXPECT_GT(rig.servoPosition().tilt, degToRad(-10.0) + 0.004);  // ... on the side it came from
  // The scene's true rig carries the mean servo model a perfect calibration would find.
  EXPECT_NEAR(rig.truth().motors.pan.hysteresis,
              scene.servos.backlash + 0.8 * scene.servos.dead_band, 1e-12);
  EXPECT_NEAR(rig.truth().motors.pan.lag_s, scene.servos.lag_s, 1e-12);
}

// The drive counts the moves it sent each axis (MotorReading::pan_moves): while an axis's count
// stands it rests at one stop, however often the same angle is sent again, and the motor-axis
// fit gives the captures of that stop one deviation (AxisSample::pan_stop).
TEST(ServoImperfections, TheDriveCountsEachAxissMovesAndARepeatedCommandDoesNotMoveIt) {
  VirtualRig rig(calibrationScene(), 1);
  const auto settleAt = [&](double pan_deg, double tilt_deg) {
    rig.motors().command(degToRad(pan_deg), degToRad(tilt_deg));
    rig.advance(1.0);
    return rig.motors().read();
  };
  MotorReading r = settleAt(10.0, -5.0);
  EXPECT_EQ(r.pan_moves, 1);
  EXPECT_EQ(r.tilt_moves, 1);
  const PanTilt rest = rig.servoPosition();
  // Pan on, tilt sent its angle again: only the pan's count moves, and the tilt stays put.
  r = settleAt(15.0, -5.0);
  EXPECT_EQ(r.pan_moves, 2);
  EXPECT_EQ(r.tilt_moves, 1);
  EXPECT_EQ(rig.servoPosition().tilt, rest.tilt);
  EXPECT_GT(rig.servoPosition().pan, rest.pan + degToRad(4.0));
  // Both sent again as they are: nothing counts, nothing moves.
  const PanTilt second = rig.servoPosition();
  r = settleAt(15.0, -5.0);
  EXPECT_EQ(r.pan_moves, 2);
  EXPECT_EQ(r.tilt_moves, 1);
  EXPECT_EQ(rig.servoPosition().pan, second.pan);
  EXPECT_EQ(rig.servoPosition().tilt, second.tilt);
}

}  // namespace
}  // namespace air::sim
