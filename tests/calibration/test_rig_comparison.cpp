// The rig comparison's end-to-end figure and its split into the motors' and the projector's
// shares, on rigs that differ in one known way.
#include <gtest/gtest.h>

#include <cmath>

#include "calibration/rig_comparison.hpp"
#include "geometry/pose.hpp"

namespace air {
namespace {

RigCalibration aRig() {
  RigCalibration r;
  r.front.depth = PinholeCamera::fromFov(512, 424, 70.6);
  r.front.color = PinholeCamera::fromFov(1920, 1080, 84.1);
  r.front.color_from_depth = poseFromRotationVector({0.001, -0.002, 0.0005}, {-0.052, 0.0, 0.0});
  r.rear = r.front;
  r.projector = PinholeCamera::fromFov(1280, 800, 46.2);
  r.projector.cy = 760;
  r.motors.pan.point = Eigen::Vector3d(0.01, 0.0, -0.03);
  r.motors.tilt.point = Eigen::Vector3d(0.0, 0.045, -0.015);
  r.front_from_projector = poseFromRotationVector({-0.017, 0.01, 0.005}, {0.012, -0.07, 0.005});
  return r;
}

TEST(RigComparison, AnIdenticalRigHasNoError) {
  const RigErrors e = compareRigs(aRig(), aRig());
  EXPECT_LT(e.end_to_end_max_px, 1e-6);
  EXPECT_LT(e.end_to_end_motors_max_px, 1e-6);
  EXPECT_LT(e.end_to_end_projector_max_px, 1e-6);
  EXPECT_GT(e.end_to_end_samples, 100);
}

// A projector 2 mm off sideways: all of the end-to-end error is the projector's; at 2 m a 2 mm
// shift is fx * 0.002 / 2 pixels (about 1.5 px at this throw), the motors' share none.
TEST(RigComparison, AProjectorOffSidewaysIsTheProjectorsShare) {
  RigCalibration est = aRig();
  est.front_from_projector.translation().x() += 0.002;
  const RigErrors e = compareRigs(est, aRig());
  EXPECT_NEAR(e.projector_translation_mm, 2.0, 1e-9);
  const double expected = est.projector.fx * 0.002 / 2.0;
  EXPECT_NEAR(e.end_to_end_max_px, expected, 0.15 * expected);  // the wall's rays are oblique
  EXPECT_NEAR(e.end_to_end_projector_max_px, e.end_to_end_max_px, 1e-6);
  EXPECT_LT(e.end_to_end_motors_max_px, 1e-6);
}

// An axis 3 mm off: the motors' share, growing with the angle; the projector's none.
TEST(RigComparison, AnAxisOffIsTheMotorsShare) {
  RigCalibration est = aRig();
  est.motors.pan.point.z() += 0.003;
  const RigErrors e = compareRigs(est, aRig());
  EXPECT_GT(e.end_to_end_motors_max_px, 0.3);
  EXPECT_NEAR(e.end_to_end_motors_max_px, e.end_to_end_max_px, 0.05 * e.end_to_end_max_px);
  EXPECT_LT(e.end_to_end_projector_max_px, 1e-6);
}

}  // namespace
}  // namespace air
