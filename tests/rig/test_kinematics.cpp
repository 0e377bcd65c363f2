#include <gtest/gtest.h>

#include <algorithm>

#include <opencv2/calib3d.hpp>
#include <random>

#include "geometry/axis_rotation.hpp"
#include "geometry/pose.hpp"
#include "rig/motor_track.hpp"
#include "rig/pan_tilt_kinematics.hpp"

namespace air {
namespace {

// The paper's eq. 1 (P_world = R(beta) R(alpha) P_front), written from the paper's matrix.
Eigen::Matrix3d paperEquation1(const Eigen::Vector3d& pan_axis, const Eigen::Vector3d& tilt_axis,
                               double alpha, double beta) {
  return rotationAboutAxis(tilt_axis, beta) * rotationAboutAxis(pan_axis, alpha);
}

PanTiltKinematics imperfectRig(ChainOrder order) {
  PanTiltKinematics k;
  k.order = order;
  k.pan.direction = Eigen::Vector3d(0.021, -0.9995, 0.017).normalized();
  k.pan.point = Eigen::Vector3d(0.031, 0.052, -0.044);
  k.pan.gain = 1.031;
  k.pan.offset = degToRad(1.4);
  k.tilt.direction = Eigen::Vector3d(0.9993, 0.012, -0.031).normalized();
  k.tilt.point = Eigen::Vector3d(-0.012, 0.071, -0.022);
  k.tilt.gain = 0.972;
  k.tilt.offset = degToRad(-0.8);
  return k;
}

// Paper's special case: axes through the camera centre, gain 1, offset 0, the paper's order.
// Exact: the same floating-point operations must give bit-identical matrices.
TEST(Kinematics, PaperSpecialCaseIsEquationOneExactly) {
  PanTiltKinematics k;
  k.order = ChainOrder::TiltOuter;
  k.pan = MotorAxis::pure(Eigen::Vector3d(0.02, -0.999, 0.03).normalized());
  k.tilt = MotorAxis::pure(Eigen::Vector3d(0.998, 0.01, -0.05).normalized());
  for (double alpha : {-0.9, -0.1, 0.0, 0.35, 1.2}) {
    for (double beta : {-0.6, 0.0, 0.25, 0.7}) {
      const Eigen::Isometry3d t = k.worldFromFront(alpha, beta);
      const Eigen::Matrix3d expected =
          paperEquation1(k.pan.direction, k.tilt.direction, alpha, beta);
      EXPECT_EQ(t.linear(), expected) << alpha << " " << beta;
      EXPECT_EQ(t.translation(), Eigen::Vector3d::Zero());
    }
  }
}

// With the pan servo on the base (PanOuter) the same pure rig is eq. 1 with the tilt axis carried
// by the pan rotation: R_pan(a) R_tilt(b) = R_{R_pan(a) tilt}(b) R_pan(a).
TEST(Kinematics, PanOuterIsEquationOneWithTheTiltAxisRidingOnPan) {
  PanTiltKinematics k;
  k.pan = MotorAxis::pure(Eigen::Vector3d(0.0, -1.0, 0.0));
  k.tilt = MotorAxis::pure(Eigen::Vector3d(1.0, 0.0, 0.0));
  const double a = 0.6;
  const double b = -0.3;
  const Eigen::Vector3d carried = rotationAboutAxis(k.pan.direction, a) * k.tilt.direction;
  const Eigen::Matrix3d expected = paperEquation1(k.pan.direction, carried, a, b);
  EXPECT_LT((k.worldFromFront(a, b).linear() - expected).norm(), 1e-15);
}

// Independent numeric reference: 4x4 homogeneous matrices with OpenCV's Rodrigues, translate to
// the axis point, rotate, translate back; composed in the chain order.
cv::Matx44d referenceAxisMotion(const MotorAxis& axis, double commanded) {
  const double theta = axis.gain * commanded + axis.offset;
  cv::Matx33d r;
  cv::Rodrigues(cv::Vec3d(axis.direction.x(), axis.direction.y(), axis.direction.z()) * theta, r);
  const cv::Matx44d to_origin(1, 0, 0, -axis.point.x(), 0, 1, 0, -axis.point.y(), 0, 0, 1,
                              -axis.point.z(), 0, 0, 0, 1);
  const cv::Matx44d back(1, 0, 0, axis.point.x(), 0, 1, 0, axis.point.y(), 0, 0, 1, axis.point.z(),
                         0, 0, 0, 1);
  const cv::Matx44d rot(r(0, 0), r(0, 1), r(0, 2), 0, r(1, 0), r(1, 1), r(1, 2), 0, r(2, 0),
                        r(2, 1), r(2, 2), 0, 0, 0, 0, 1);
  return back * rot * to_origin;
}

TEST(Kinematics, FullChainMatchesIndependentReference) {
  for (ChainOrder order : {ChainOrder::PanOuter, ChainOrder::TiltOuter}) {
    const PanTiltKinematics k = imperfectRig(order);
    for (double pan = -2.5; pan <= 2.5; pan += 0.5) {
      for (double tilt = -1.0; tilt <= 1.0; tilt += 0.25) {
        const cv::Matx44d p = referenceAxisMotion(k.pan, pan);
        const cv::Matx44d t = referenceAxisMotion(k.tilt, tilt);
        const cv::Matx44d ref = order == ChainOrder::PanOuter ? p * t : t * p;
        const cv::Matx44d got = toCv(k.worldFromFront(pan, tilt));
        EXPECT_LT(cv::norm(got - ref), 1e-12) << toString(order) << " " << pan << " " << tilt;
      }
    }
  }
}

TEST(Kinematics, OrientationInverseRoundTrips) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pan_u(-2.8, 2.8);
  std::uniform_real_distribution<double> tilt_u(-1.2, 1.2);
  for (ChainOrder order : {ChainOrder::PanOuter, ChainOrder::TiltOuter}) {
    const PanTiltKinematics k = imperfectRig(order);
    for (int i = 0; i < 500; ++i) {
      const PanTilt a{pan_u(rng), tilt_u(rng)};
      const Eigen::Isometry3d pose = k.worldFromFront(a);
      const auto back = k.anglesFor(pose.linear());
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR(back->pan, a.pan, 1e-9);
      EXPECT_NEAR(back->tilt, a.tilt, 1e-9);
      EXPECT_LT((k.worldFromFront(*back).matrix() - pose.matrix()).norm(), 1e-9);
    }
  }
}

TEST(Kinematics, UnreachableOrientationIsRefused) {
  const PanTiltKinematics k = imperfectRig(ChainOrder::PanOuter);
  // A roll about the optical axis is not something a pan/tilt head can do.
  EXPECT_FALSE(k.anglesFor(rotationAboutAxis(Eigen::Vector3d::UnitZ(), 0.5)).has_value());
}

TEST(Kinematics, LookAtPointsTheOpticalAxisAtTheTarget) {
  const PanTiltKinematics k = imperfectRig(ChainOrder::PanOuter);
  for (const Eigen::Vector3d& target :
       {Eigen::Vector3d(0.0, 0.0, 2.0), Eigen::Vector3d(1.5, -0.4, 2.0),
        Eigen::Vector3d(-2.0, 0.6, 0.5)}) {
    const auto a = k.anglesToLookAt(target);
    ASSERT_TRUE(a.has_value());
    const Eigen::Vector3d q = k.worldFromFront(*a).inverse() * target;
    EXPECT_GT(q.z(), 0.0);
    EXPECT_LT(std::hypot(q.x(), q.y()) / q.z(), 1e-9);
  }
}

TEST(Kinematics, ServoGainAndOffsetRoundTrip) {
  const PanTiltKinematics k = imperfectRig(ChainOrder::PanOuter);
  for (double c = -2.0; c <= 2.0; c += 0.1)
    EXPECT_NEAR(k.pan.commandedAngle(k.pan.trueAngle(c)), c, 1e-12);
}

}  // namespace
}  // namespace air

namespace air {
namespace {

// The servo model the live loop places the platform with (MotorTrack::platformAt): the readings
// are what was sent; the platform follows them lag_s late and rests half its hysteresis short of
// the command on the side it came from.
TEST(ServoModel, PlatformAtAppliesTheLagAndTheHysteresis) {
  PanTiltKinematics k;
  k.pan.hysteresis = degToRad(1.0);
  k.pan.lag_s = 0.05;
  k.tilt.hysteresis = degToRad(0.6);
  k.tilt.lag_s = 0.02;
  MotorTrack track;
  // A ramp sent up from 0 to 10 deg in pan over 0.1 s (tilt coming down to -2 deg), at rest after.
  for (int i = 0; i <= 30; ++i) {
    MotorReading r;
    r.time = fromSeconds(0.01 * i);
    r.pan = degToRad(std::min(10.0, 100.0 * 0.01 * i));
    r.tilt = degToRad(-std::min(2.0, 20.0 * 0.01 * i));
    r.pan_direction = i > 0 ? 1 : 0;
    r.tilt_direction = i > 0 ? -1 : 0;
    r.moving = i <= 10;
    track.push(r);
  }
  // Mid-ramp: 50 ms late the ramp was at 3 deg; half the hysteresis short, from below.
  const std::optional<PanTilt> mid = track.platformAt(fromSeconds(0.08), k);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(radToDeg(mid->pan), 3.0 - 0.5, 1e-9);
  EXPECT_NEAR(radToDeg(mid->tilt), -1.2 + 0.3, 1e-9);  // 20 ms late, coming from above
  // At rest: the command, half the hysteresis short.
  const std::optional<PanTilt> rest = track.platformAt(fromSeconds(0.3), k);
  ASSERT_TRUE(rest);
  EXPECT_NEAR(radToDeg(rest->pan), 9.5, 1e-9);
  EXPECT_NEAR(radToDeg(rest->tilt), -1.7, 1e-9);
  // Before any motion (direction 0) the platform stands where it was sent.
  EXPECT_NEAR(track.platformAt(fromSeconds(0.0), k)->pan, 0.0, 1e-12);
  // No servo model: exactly the readings.
  const PanTiltKinematics plain;
  EXPECT_NEAR(track.platformAt(fromSeconds(0.055), plain)->pan, track.at(fromSeconds(0.055))->pan,
              1e-15);
}

// A servo that rested at 10 deg (come from below) sent back down to 0 at 100 deg/s: the dead
// band's shortfall (0.3 deg of its 1.1 deg hysteresis, the rest 0.5 deg of backlash) left the
// motor short of 10 on the way up, so on the way down it leads the command; the output stands
// where it rested until the play is taken up, and stops half the hysteresis short of 0. As the
// virtual rig's servo (sim::VirtualServo) does it, worked by hand.
TEST(ServoModel, AReversalWaitsForThePlayThenLeadsByTheShortfall) {
  PanTiltKinematics k;
  k.pan.hysteresis = degToRad(1.1);
  k.pan.shortfall = degToRad(0.3);
  EXPECT_NEAR(radToDeg(k.pan.backlash()), 0.5, 1e-12);
  MotorTrack track;
  for (int i = 0; i <= 40; ++i) {
    MotorReading r;
    r.time = fromSeconds(0.01 * i);
    const double down = std::clamp(100.0 * 0.01 * (i - 10), 0.0, 10.0);  // from 0.1 s to 0.2 s
    r.pan = degToRad(10.0 - down);
    r.pan_direction = i <= 10 ? 1 : -1;
    r.moving = i > 10 && i <= 20;
    track.push(r);
  }
  const auto at = [&](double t) { return radToDeg(track.platformAt(fromSeconds(t), k)->pan); };
  EXPECT_NEAR(at(0.05), 9.45, 1e-9);   // at rest, come from below: 10 - 0.55
  EXPECT_NEAR(at(0.102), 9.45, 1e-9);  // sent 9.8: the play not yet taken up
  EXPECT_NEAR(at(0.15), 4.95, 1e-9);   // sent 5: the motor 0.3 ahead, the output 0.25 behind it
  EXPECT_NEAR(at(0.197), 0.55, 1e-9);  // sent 0.3: stopped where it rests
  EXPECT_NEAR(at(0.35), 0.55, 1e-9);   // at rest, come from above: 0 + 0.55
  // With the whole hysteresis taken as backlash (the model before the servo-lag step measured
  // the shortfall) the platform is believed half the hysteresis behind all the way: 5.55.
  k.pan.shortfall = 0.0;
  EXPECT_NEAR(at(0.15), 5.55, 1e-9);
}

TEST(ServoModel, ItsFieldsAreChecked) {
  MotorAxis a = MotorAxis::pure(Eigen::Vector3d(0, -1, 0));
  a.hysteresis = degToRad(1.1);
  a.lag_s = 0.058;
  EXPECT_EQ(a.invalidReason(), "");
  a.hysteresis = degToRad(12.0);
  EXPECT_NE(a.invalidReason().find("hysteresis"), std::string::npos);
  a.hysteresis = 0.0;
  a.lag_s = 2.0;
  EXPECT_NE(a.invalidReason().find("lag_s"), std::string::npos);
  a.lag_s = 0.0;
  a.wobble = degToRad(6.0);
  EXPECT_NE(a.invalidReason().find("wobble"), std::string::npos);
  a.wobble = 0.0;
  a.hysteresis = degToRad(1.0);
  a.shortfall = degToRad(0.6);  // twice the shortfall is more than the hysteresis
  EXPECT_NE(a.invalidReason().find("shortfall"), std::string::npos);
}

TEST(ServoModel, AWobblingAxisTiltsTheLinkBySinOfTheAngle) {
  MotorAxis a = MotorAxis::pure(Eigen::Vector3d(0.02, -1, 0.01).normalized());
  a.point = Eigen::Vector3d(0.01, 0.05, -0.03);
  a.gain = 1.03;
  const MotorAxis line = a;
  a.wobble = degToRad(0.05);
  for (const double cmd : {-1.2, -0.4, 0.0, 0.3, 1.0}) {
    SCOPED_TRACE(cmd);
    const Eigen::Isometry3d w = a.motion(cmd);
    const Eigen::Isometry3d l = line.motion(cmd);
    // The extra rotation is wobble x sin(true angle), about a direction square to the axis,
    // through the axis point (which stays put).
    const double extra = radToDeg(rotationAngleBetween(w.linear(), l.linear()));
    EXPECT_NEAR(extra, 0.05 * std::abs(std::sin(a.trueAngle(cmd))), 1e-9);
    EXPECT_LT((w * a.point - a.point).norm(), 1e-12);
    const Eigen::AngleAxisd tilt(l.linear().transpose() * w.linear());
    if (extra > 1e-6) {
      EXPECT_LT(std::abs(tilt.axis().dot(a.direction)), 1e-6);
    }
  }
  EXPECT_TRUE(line.motion(0.7).isApprox(
      rotationAboutLine(line.direction, line.point, line.trueAngle(0.7)), 1e-15));
}

// The wobble's phase turns its tilt direction about the axis; setWobbleVector is its inverse
// (the part along the axis dropped), so a fitted rotation vector gives back the same motion.
TEST(ServoModel, TheWobblesPhaseTurnsItsTiltAboutTheAxis) {
  MotorAxis a = MotorAxis::pure(Eigen::Vector3d(0.02, -1, 0.01).normalized());
  a.wobble = degToRad(0.05);
  const Eigen::Vector3d a0 = MotorAxis::defaultAcross(a.direction);
  EXPECT_NEAR(a0.dot(a.direction), 0.0, 1e-12);
  EXPECT_TRUE(a.wobbleAcross().isApprox(a0, 1e-12));
  a.wobble_phase = 0.5 * M_PI;
  EXPECT_TRUE(a.wobbleAcross().isApprox(a.direction.cross(a0), 1e-12));
  a.wobble_phase = 0.8;
  MotorAxis b = MotorAxis::pure(a.direction);
  b.setWobbleVector(a.wobbleVector() + 0.3 * a.direction);  // along the axis: dropped
  EXPECT_NEAR(b.wobble, a.wobble, 1e-15);
  EXPECT_NEAR(b.wobble_phase, 0.8, 1e-12);
  EXPECT_TRUE(b.motion(0.6).isApprox(a.motion(0.6), 1e-14));
  a.wobble_phase = std::nan("");
  EXPECT_NE(a.invalidReason().find("wobble_phase"), std::string::npos);
}

}  // namespace
}  // namespace air
