// Simulated hobby servos: quantization, speed limit, settling, limits; and the rig's drive port.
// Checks sensors.md "Hobby servos" (gain and offset errors; speed about 60 degrees per 0.1-0.2 s)
// through ServoConfig's figures and design.md §6 "Servos: commanded versus true angle (gain,
// offset, quantization), speed limit, settling".
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "geometry/pose.hpp"
#include "sim/virtual_rig.hpp"
#include "sim/virtual_servo.hpp"
#include "sim/world.hpp"
#include "test_sensor_scenes.hpp"

namespace air::sim {
namespace {

ServoConfig config() {
  ServoConfig c;
  c.quantization = degToRad(0.1);
  c.max_speed = degToRad(300.0);  // 60 degrees per 0.2 s
  c.settle_time = 0.15;
  return c;
}

TEST(VirtualServo, MovesAtItsSpeedLimitThenSettles) {
  VirtualServo servo(config(), -degToRad(170), degToRad(170));
  const double target = servo.command(degToRad(60.0), 0);
  EXPECT_DOUBLE_EQ(target, std::round(degToRad(60.0) / degToRad(0.1)) * degToRad(0.1));
  // Halfway in time, halfway there: 300 deg/s x 0.1 s = 30 deg (exact up to nanosecond stamps).
  EXPECT_NEAR(servo.position(fromSeconds(0.1)), degToRad(30.0), 1e-8);
  EXPECT_TRUE(servo.moving(fromSeconds(0.1)));
  // Arrives at 0.2 s, still settling until 0.35 s, then at rest at the target.
  EXPECT_NEAR(toSeconds(servo.arrivalTime()), 0.2, 1e-8);
  EXPECT_DOUBLE_EQ(servo.position(fromSeconds(0.21)), target);
  EXPECT_TRUE(servo.moving(fromSeconds(0.34)));
  EXPECT_FALSE(servo.moving(fromSeconds(0.36)));
  // A new command mid-way starts from where the servo is, and reverses at the same speed.
  servo.command(degToRad(0.0), fromSeconds(1.0));
  servo.command(degToRad(90.0), fromSeconds(1.1));  // it was at 30 deg, going down
  EXPECT_NEAR(servo.position(fromSeconds(1.1)), degToRad(30.0), 1e-8);
  EXPECT_NEAR(servo.position(fromSeconds(1.2)), degToRad(60.0), 1e-8);
}

TEST(VirtualServo, RampsASlowMoveAtTheSpeedAskedAndTheMotorFollowsIt) {
  ServoConfig c = config();
  c.backlash = c.dead_band = 0.0;
  c.lag_s = 0.05;
  VirtualServo servo(c, -degToRad(170), degToRad(170));
  servo.command(degToRad(30.0), 0, degToRad(30.0));  // 30 deg/s: 1 s
  EXPECT_NEAR(servo.position(fromSeconds(0.5)), degToRad(15.0), 1e-8);
  EXPECT_NEAR(toSeconds(servo.arrivalTime()), 1.0, 1e-8);
  // The platform follows the slow ramp lag_s late, at the same speed.
  EXPECT_NEAR(servo.truePosition(fromSeconds(0.55)), degToRad(15.0), 1e-8);
  // A speed above the limit is the limit; 0 is the limit.
  servo.command(0.0, fromSeconds(2.0), degToRad(1000.0));
  EXPECT_NEAR(toSeconds(servo.arrivalTime()) - 2.0, 30.0 / 300.0, 1e-8);
  servo.command(degToRad(30.0), fromSeconds(3.0), 0.0);
  EXPECT_NEAR(toSeconds(servo.arrivalTime()) - 3.0, 30.0 / 300.0, 1e-8);
}

// The live loop's servo model (MotorAxis, MotorTrack::platformAt) against the virtual servo
// itself through full-speed moves with three reversals: with the servo's own figures (hysteresis
// = backlash + 0.8 dead band, shortfall 0.4 dead band, its lag) the belief is within what the
// dead band's draw per command leaves (where in the band it stops: +-0.075 deg uniform, 0.043
// deg RMS; measured 0.039 with readings at 1 kHz) and the readings' 10 ms cut across the ramps'
// corners (0.068 at 100 Hz); with the whole hysteresis taken as backlash (no shortfall) the moves
// that reverse are believed 2 x 0.3 deg off (0.31), with no lag 9 deg.
TEST(VirtualServo, TheServoModelFollowsItThroughReversals) {
  ServoConfig c = config();  // backlash 0.5, dead band 0.75 deg, lag 60 ms (the defaults)
  MotorAxis model;
  model.hysteresis = c.backlash + 0.8 * c.dead_band;
  model.shortfall = 0.4 * c.dead_band;
  model.lag_s = c.lag_s;
  const double right = believedAngleErrorDeg(c, model);
  MotorAxis backlash_only = model;
  backlash_only.shortfall = 0.0;
  const double wrong = believedAngleErrorDeg(c, backlash_only);
  MotorAxis no_lag = model;
  no_lag.lag_s = 0.0;
  const double lagless = believedAngleErrorDeg(c, no_lag);
  const double fine = believedAngleErrorDeg(c, model, 25.0, 1, 0.001);
  ServoConfig steady = c;
  steady.quantization = 0.0;
  const double exact_stops = believedAngleErrorDeg(steady, model, 25.0, 1, 0.001);
  std::printf(
      "[ figures  ] believed angle at full speed: %.3f deg RMS with the servo's model, "
      "%.3f with no shortfall, %.3f with no lag; %.3f with readings at 1 kHz, %.3f "
      "without command steps as well\n",
      right, wrong, lagless, fine, exact_stops);
  EXPECT_LT(right, 0.1);
  EXPECT_LT(fine, 0.06);
  EXPECT_NEAR(exact_stops, fine, 0.01);  // the command steps (0.1 deg) add nothing worth the name
  EXPECT_GT(wrong, 3.0 * right);
  EXPECT_GT(lagless, 10.0 * right);
}

TEST(VirtualServo, QuantizesCommandsToItsStep) {
  VirtualServo servo(config(), -degToRad(170), degToRad(170));
  const double step = degToRad(0.1);
  for (double deg : {0.04, 0.06, 12.34, -7.77}) {
    const double got = servo.command(degToRad(deg), 0);
    EXPECT_NEAR(got / step, std::round(got / step), 1e-9);       // on the step grid
    EXPECT_LE(std::abs(got - degToRad(deg)), step / 2 + 1e-12);  // the nearest step
  }
}

TEST(VirtualServo, ClampsCommandsBeyondItsLimits) {
  VirtualServo servo(config(), -degToRad(60), degToRad(60));
  EXPECT_DOUBLE_EQ(servo.command(degToRad(75.0), 0), degToRad(60));
  EXPECT_DOUBLE_EQ(servo.position(fromSeconds(5.0)), degToRad(60));
  EXPECT_DOUBLE_EQ(servo.command(-4.0, fromSeconds(5.0)), -degToRad(60));
}

TEST(VirtualRigDrive, ReportsLimitsReadingsAndMovesTheFrontCamera) {
  SceneDescription scene = test::baseScene("servo rig");
  scene.front_sensor.model = DepthModel::Ideal;
  scene.shapes.push_back(test::wall(2.0));
  scene.servos = config();
  // Gain and offset alone: servos without backlash, dead band or lag (test_imperfections.cpp
  // checks those).
  scene.imperfections.servo_backlash = false;
  scene.imperfections.servo_lag = false;
  // The true pan is 2% faster than commanded and 0.5 degrees off (sensors.md: "a few per cent
  // and degrees").
  scene.truth.motors.pan.gain = 1.02;
  scene.truth.motors.pan.offset = degToRad(0.5);
  VirtualRig rig(scene, 1);
  PanTiltDrive& drive = rig.motors();
  const PanTiltLimits limits = drive.limits();
  EXPECT_NEAR(limits.pan_max, degToRad(170), 1e-12);
  EXPECT_NEAR(limits.pan_min, -degToRad(170), 1e-12);
  EXPECT_NEAR(limits.tilt_max, degToRad(60), 1e-12);
  EXPECT_NEAR(limits.tilt_min, -degToRad(60), 1e-12);

  drive.command(degToRad(20.0), degToRad(80.0));  // tilt beyond its limit: clamped to 60
  rig.advance(0.05);
  MotorReading r = drive.read();
  EXPECT_EQ(r.time, rig.now());
  EXPECT_TRUE(r.moving);
  EXPECT_NEAR(r.pan, degToRad(15.0), 1e-8);  // 300 deg/s x 50 ms
  rig.advance(1.0);
  r = drive.read();
  EXPECT_FALSE(r.moving);
  EXPECT_NEAR(r.pan, degToRad(20.0), 1e-12);
  EXPECT_NEAR(r.tilt, degToRad(60.0), 1e-12);
  EXPECT_NEAR(rig.servoPosition().pan, r.pan, 1e-15);

  // The front camera's true pose follows the true angle: with tilt 0 and the pan axis vertical
  // through the camera, the centre ray meets the wall at z = 2 / cos(true pan) in the camera.
  VirtualRig rig2(scene, 1);
  rig2.motors().command(degToRad(20.0), 0.0);
  rig2.advance(1.0);
  const double true_pan = 1.02 * degToRad(20.0) + degToRad(0.5);
  EXPECT_TRUE(rig2.trueWorldFromFront().isApprox(
      rig2.truth().motors.worldFromFront(degToRad(20.0), 0.0), 1e-12));
  const RgbdFrame frame = *rig2.front().grab();
  const PinholeCamera& cam = rig2.truth().front.depth;
  // The pixel whose ray is the optical axis: (cx, cy) lies between pixels; use the ray through
  // pixel (256, 212) and its exact direction.
  const Eigen::Vector3d ray = cam.rayThrough(Eigen::Vector2d(256, 212));
  const Eigen::Vector3d dir_world = Eigen::AngleAxisd(true_pan, Eigen::Vector3d(0, -1, 0)) * ray;
  const double z_expected = 2.0 / dir_world.z();  // depth = t along a z = 1 camera ray
  EXPECT_NEAR(frame.depth.at<float>(212, 256), z_expected, 1e-4);  // float ray casting
  // And not what the commanded angle alone would give (the test can tell them apart).
  const Eigen::Vector3d dir_cmd =
      Eigen::AngleAxisd(degToRad(20.0), Eigen::Vector3d(0, -1, 0)) * ray;
  EXPECT_GT(std::abs(2.0 / dir_cmd.z() - z_expected), 1e-3);
}

}  // namespace
}  // namespace air::sim
