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

// A depth lens whose principal point is 0.2 px off sees its rays turned by 0.2 / fx (0.03 deg)
// about its y axis (paraxially): a calibration that carried color_from_depth and the projector's
// pose into that turned frame alike draws nearly the same on every surface. The registration sees
// little of it (what is left grows with the square of the angle off axis), the rays figures, which
// compare directions in each rig's own depth frame, count the turn (0.56 colour px). A projector
// principal point 1 px off is 1 projector px of registration wherever it lights, and nothing of the
// colour camera's.
TEST(RigComparison, RegistrationSeesLittleOfATurnedDepthFrameAndAllOfTheProjector) {
  const RigCalibration truth = aRig();
  RigCalibration turned = truth;
  const double theta = 0.2 / truth.front.depth.fx;
  turned.front.depth.cx += 0.2;
  // Est rays are the true ones turned by -theta about y: points in the turned frame are
  // turn * (points in the true frame).
  const Eigen::Isometry3d turn =
      poseFromRotationVector(Eigen::Vector3d(0.0, -theta, 0.0), Eigen::Vector3d::Zero());
  turned.front.color_from_depth = truth.front.color_from_depth * turn.inverse();
  turned.front_from_projector = turn * truth.front_from_projector;
  const RigErrors g = compareRigs(turned, truth);
  EXPECT_GT(g.front_color_rays_px, 0.4);
  // What is left: a shifted principal point turns a ray at tan(angle) x off axis by theta (1 + x²),
  // not theta, so ~0.5 theta more at the 512 px image's edges (x ~ 0.7), 0.29 colour px there.
  EXPECT_LT(g.front_registration_px, 0.2);
  EXPECT_LT(g.front_registration_px, 0.4 * g.front_color_rays_px);
  EXPECT_LT(g.projector_registration_px, 0.15);
  RigCalibration off = truth;
  off.projector.cx += 1.0;
  const RigErrors p = compareRigs(off, truth);
  EXPECT_NEAR(p.projector_registration_px, 1.0, 1e-6);
  EXPECT_LT(p.front_registration_px, 1e-9);
  const RigErrors same = compareRigs(truth, truth);
  EXPECT_LT(same.front_registration_px, 1e-9);
  EXPECT_LT(same.projector_registration_px, 1e-9);
}

// `rig` re-expressed in frames turned by `b` (world <- world and front <- front alike): the same
// rig physically, calibrated in a world its depth camera perceives turned.
RigCalibration carriedInto(const RigCalibration& rig, const Eigen::Isometry3d& b) {
  RigCalibration out = rig;
  out.front.color_from_depth = rig.front.color_from_depth * b.inverse();
  out.front_from_projector = b * rig.front_from_projector;
  for (MotorAxis* a : {&out.motors.pan, &out.motors.tilt}) {
    a->direction = b.linear() * a->direction;
    a->point = b * a->point;
  }
  out.world_from_rear = b * rig.world_from_rear;
  out.world_up = b.linear() * rig.world_up;
  return out;
}

// The end to end compares where a calibrated rig draws the points of the true world as it
// perceives them (believedFromTrueWorld). A rig whose world is turned 0.05 deg about its pan axis
// (a pan offset: the zero pose turned) but whose depth camera is exact perceives the turn exactly
// and draws every point right; handed the points as they are it would be 0.05 deg x fx off (1.9
// px at this projector).
TEST(RigComparison, TheEndToEndComparesTheWorldAsTheRigPerceivesIt) {
  const RigCalibration truth = aRig();
  RigCalibration turned = truth;
  turned.motors.pan.offset = degToRad(0.05);
  const Eigen::Isometry3d b = believedFromTrueWorld(turned, inCommandedZeroGauge(truth));
  EXPECT_TRUE(b.isApprox(turned.worldFromFront(0.0, 0.0), 1e-9));
  EXPECT_NEAR(radToDeg(rotationAngleBetween(b.linear(), Eigen::Matrix3d::Identity())), 0.05, 1e-9);
  const RigErrors e = compareRigs(turned, truth);
  EXPECT_LT(e.end_to_end_max_px, 1e-6);
  EXPECT_LT(e.end_to_end_motors_max_px, 1e-6);
  EXPECT_LT(e.end_to_end_projector_max_px, 1e-6);
}

// A depth principal point 0.2 px off: the rig perceives the world turned (a shifted principal
// point is a shear, x - 0.2 z / fx: the best rigid map over the depth image at 1-3 m turns by
// about half of 0.2 / fx and shifts), and a calibration carried into that frame, as the
// calibration's own fits carry color_from_depth, draws the world's points within the shear's
// non-rigid rest of where they belong: better than one carried into the paraxial turn 0.2 / fx.
TEST(RigComparison, ARigCalibratedInItsPerceivedFrameIsRightEndToEnd) {
  const RigCalibration truth = aRig();
  const double theta = 0.2 / truth.front.depth.fx;
  RigCalibration shifted = truth;
  shifted.front.depth.cx += 0.2;
  const Eigen::Isometry3d b = believedFromTrueWorld(shifted, inCommandedZeroGauge(truth));
  const double turn = rotationAngleBetween(b.linear(), Eigen::Matrix3d::Identity());
  EXPECT_GT(turn, 0.3 * theta);
  EXPECT_LT(turn, 1.5 * theta);
  const RigErrors e = compareRigs(carriedInto(shifted, b), truth);
  const double paraxial = theta * truth.projector.fx;  // 0.83 px
  EXPECT_LT(e.end_to_end_max_px, 0.25 * paraxial);
  const Eigen::Isometry3d turned_by_theta =
      poseFromRotationVector(Eigen::Vector3d(0.0, -theta, 0.0), Eigen::Vector3d::Zero());
  EXPECT_LT(e.end_to_end_max_px,
            compareRigs(carriedInto(shifted, turned_by_theta), truth).end_to_end_max_px);
  // An error that is no turn stays: the same rig with its projector 2 mm off sideways.
  RigCalibration off = carriedInto(shifted, b);
  off.front_from_projector.translation().x() += 0.002;
  const double expected = truth.projector.fx * 0.002 / 2.0;
  EXPECT_NEAR(compareRigs(off, truth).end_to_end_max_px, expected, 0.2 * expected);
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
