#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "calibration/projector_calibration.hpp"
#include "calibration/rear_camera_calibration.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "synthetic_views.hpp"

namespace air {
namespace {

PinholeCamera trueProjector() {
  PinholeCamera p;
  p.width = 1280;
  p.height = 800;
  p.fx = 1.5 * 1280;  // throw ratio 1.5
  p.fy = 1.5 * 1280;
  p.cx = 642.0;
  p.cy = 0.95 * 800;  // strong lens shift: the image goes above the optical axis
  p.dist = {-0.03, 0.02, 0.0, 0.0, 0.0};
  return p;
}

// A wall 2 m ahead of the rig at its zero pose, seen at several platform angles: in the front
// frame its plane differs per view, which is what makes one flat wall enough.
std::vector<ProjectorView> wallViews(const PinholeCamera& proj,
                                     const Eigen::Isometry3d& front_from_proj,
                                     const std::vector<Eigen::Vector2d>& pan_tilt_deg,
                                     double depth_noise_m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, depth_noise_m);
  std::vector<ProjectorView> views;
  int pattern = 0;
  for (const Eigen::Vector2d& a : pan_tilt_deg) {
    const Eigen::Matrix3d world_from_front_r =
        (Eigen::AngleAxisd(degToRad(a.x()), -Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(degToRad(a.y()), Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    // Wall z = 2 in world -> in front: n_f . p = d.
    const Eigen::Vector3d n_f = world_from_front_r.transpose() * Eigen::Vector3d::UnitZ();
    for (int size : {8, 12}) {  // two chessboard sizes per plane, as Kimura et al. do
      ProjectorView v;
      v.label = "view" + std::to_string(pattern++);
      const double step_x = proj.width / (size + 1.0);
      const double step_y = proj.height / (size * 0.625 + 1.0);
      for (double y = step_y; y < proj.height - 1; y += step_y)
        for (double x = step_x; x < proj.width - 1; x += step_x) {
          const Eigen::Vector3d ray_p = proj.rayThrough({x, y});
          const Eigen::Vector3d o = front_from_proj.translation();
          const Eigen::Vector3d dir = front_from_proj.linear() * ray_p;
          const double t = (2.0 - n_f.dot(o)) / n_f.dot(dir);
          const Eigen::Vector3d p = o + dir * t;
          v.projector_points.emplace_back(static_cast<float>(x), static_cast<float>(y));
          v.front_points.push_back(p + n_f * noise(rng));
        }
      views.push_back(v);
    }
  }
  return views;
}

// Issue 3's projector targets: focal <= 0.5 %, principal point <= 2 px, rotation <= 0.1 deg,
// translation <= 2 mm, RMS <= 0.3 px. A 3D noise of 0.5 mm per corner is conservative for the
// plane fit: ~150 depth pixels of ~2 mm noise average to ~0.2 mm, and 0.1 px of color corner error
// at 2 m is another ~0.2 mm.
TEST(ProjectorCalibration, KimuraMethodOnOneWallWithTheMotors) {
  const PinholeCamera truth = trueProjector();
  const Eigen::Isometry3d front_from_proj =
      poseFromRotationVector({0.02, -0.03, 0.01}, {0.09, -0.06, 0.02});
  const auto views = wallViews(truth, front_from_proj,
                               {{0, 0}, {-25, 0}, {25, 0}, {0, 15}, {0, -15}, {15, 10}}, 0.0005, 4);
  const ProjectorCalibrationResult r = calibrateProjector(views, truth.size());
  EXPECT_LT(std::abs(r.projector.fx / truth.fx - 1.0), 0.005);
  EXPECT_LT(std::abs(r.projector.fy / truth.fy - 1.0), 0.005);
  EXPECT_LT(std::abs(r.projector.cx - truth.cx), 2.0);
  EXPECT_LT(std::abs(r.projector.cy - truth.cy), 2.0);
  EXPECT_LT(
      radToDeg(rotationAngleBetween(r.front_from_projector.linear(), front_from_proj.linear())),
      0.1);
  EXPECT_LT((r.front_from_projector.translation() - front_from_proj.translation()).norm(), 0.002);
  EXPECT_LT(r.rms_px, 0.3);
}

// A projection lens with thin-prism terms (the virtual rig's lens_mismatch size, 1e-3: a fraction
// of a pixel over this lens-shifted image) on the same views. The image lies on one side of the
// lens's axis, so the terms are first order a focal length, principal point and pose change: the
// default (terms held at zero) keeps the rotation and translation targets with the principal
// point taking up the prism (within 3 px, not the clean lens's 2: reported), and freeing the terms
// without a prior is worse, which is why they are held.
TEST(ProjectorCalibration, KimuraMethodWithAThinPrismLens) {
  PinholeCamera truth = trueProjector();
  truth.dist.resize(12, 0.0);
  truth.dist[8] = -6e-4;
  truth.dist[9] = 1e-3;
  truth.dist[10] = 8e-4;
  truth.dist[11] = -3e-4;
  const Eigen::Isometry3d front_from_proj =
      poseFromRotationVector({0.02, -0.03, 0.01}, {0.09, -0.06, 0.02});
  const auto views = wallViews(truth, front_from_proj,
                               {{0, 0}, {-25, 0}, {25, 0}, {0, 15}, {0, -15}, {15, 10}}, 0.0005, 4);
  const ProjectorCalibrationResult r = calibrateProjector(views, truth.size());
  ProjectorCalibrationOptions free_prism;
  free_prism.estimate_thin_prism = true;
  free_prism.thin_prism_sigma = 0.0;
  const ProjectorCalibrationResult freed = calibrateProjector(views, truth.size(), free_prism);
  ASSERT_EQ(r.projector.dist.size(), 5u);
  ASSERT_EQ(freed.projector.dist.size(), 12u);
  const auto rotation = [&](const ProjectorCalibrationResult& x) {
    return radToDeg(
        rotationAngleBetween(x.front_from_projector.linear(), front_from_proj.linear()));
  };
  std::printf(
      "[ figures  ] thin-prism projector: rotation %.3f deg held, %.3f freed; cy %.2f / "
      "%.2f px off; RMS %.3f / %.3f px\n",
      rotation(r), rotation(freed), r.projector.cy - truth.cy, freed.projector.cy - truth.cy,
      r.rms_px, freed.rms_px);
  EXPECT_LT(rotation(r), 0.1);
  EXPECT_LT(std::abs(r.projector.cy - truth.cy), 3.0);
  EXPECT_LT((r.front_from_projector.translation() - front_from_proj.translation()).norm(), 0.002);
  EXPECT_LT(r.rms_px, 0.3);
  EXPECT_GT(rotation(freed), 2.0 * rotation(r));
}

TEST(ProjectorCalibration, RefusesCoplanarViews) {
  const PinholeCamera truth = trueProjector();
  const auto views =
      wallViews(truth, Eigen::Isometry3d::Identity(), {{0, 0}, {0, 0}, {0, 0}}, 0.001, 2);
  try {
    calibrateProjector(views, truth.size());
    FAIL() << "views of one plane from one pose must be refused";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("coplanar"), std::string::npos) << e.what();
  }
}

TEST(ProjectorCalibration, RefusesTooFewViews) {
  const PinholeCamera truth = trueProjector();
  auto views = wallViews(truth, Eigen::Isometry3d::Identity(), {{0, 0}}, 0.001, 2);
  EXPECT_THROW(calibrateProjector(views, truth.size()), InvalidInput);  // 2 views < 3
}

// The corner's 3D point from depth: a plane fitted over the neighbourhood beats any single pixel.
TEST(ProjectorCalibration, CornerPointFromDepthFitsThePlane) {
  RgbdIntrinsics cam;
  cam.depth = PinholeCamera::fromFov(512, 424, 70.6);
  cam.color = testing::kinectV2Color();
  cam.color_from_depth.translation() = Eigen::Vector3d(0.052, 0.0, 0.0);
  // A plane tilted 30 deg, 1.8 m away, with 3 mm depth noise (Kinect v2 at that range, a bit high).
  const Eigen::Vector3d n =
      Eigen::Vector3d(std::sin(degToRad(30.0)), 0.0, -std::cos(degToRad(30.0)));
  const double d0 = -1.8 * std::cos(degToRad(30.0));  // n . p = d0 through (0, 0, 1.8)
  cv::Mat depth(424, 512, CV_32F);
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.003);
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const Eigen::Vector3d ray = cam.depth.rayThrough({x, y});
      depth.at<float>(y, x) = static_cast<float>(d0 / n.dot(ray) + noise(rng));
    }
  for (const cv::Point2f corner :
       {cv::Point2f(960, 540), cv::Point2f(500, 300), cv::Point2f(1500, 800)}) {
    Eigen::Vector3d p;
    ASSERT_TRUE(cornerPointFromDepth(corner, depth, cam, &p));
    // Exact: the color ray through the corner meets the plane.
    const Eigen::Isometry3d d_from_c = cam.color_from_depth.inverse();
    const Eigen::Vector3d o = d_from_c.translation();
    const Eigen::Vector3d dir = d_from_c.linear() * cam.color.rayThrough({corner.x, corner.y});
    const Eigen::Vector3d exact = o + dir * ((d0 - n.dot(o)) / n.dot(dir));
    EXPECT_LT((p - exact).norm(), 0.001) << corner;  // ~100 pixels of 3 mm noise: well under 1 mm
  }
}

// Rear camera: targets rotation <= 0.1 deg, translation <= 3 mm.
TEST(RearCameraCalibration, RecoversWorldFromRear) {
  PanTiltKinematics motors;  // the calibrated motors (exact here; their error is tested apart)
  motors.pan.direction = Eigen::Vector3d(0.02, -1.0, 0.01).normalized();
  motors.pan.point = Eigen::Vector3d(0.03, 0.05, -0.04);
  motors.pan.gain = 1.02;
  RgbdIntrinsics front;
  front.color = testing::kinectV2Color();
  front.depth = PinholeCamera::fromFov(512, 424, 70.6);
  front.color_from_depth.translation() = Eigen::Vector3d(0.052, 0.0, 0.0);
  RgbdIntrinsics rear;
  rear.color = PinholeCamera::fromFov(640, 480, 62.0);
  rear.depth = PinholeCamera::fromFov(640, 480, 58.5);
  rear.color_from_depth.translation() = Eigen::Vector3d(0.025, 0.0, 0.0);
  // The rear camera sits on the base, looking backwards, 15 cm below and behind the front camera.
  const Eigen::Isometry3d world_from_rear = poseFromRotationVector(
      Eigen::Vector3d(0.0, kPi - 0.03, 0.0) + Eigen::Vector3d(0.05, 0.0, 0.0), {0.02, 0.15, -0.12});
  BoardSpec board;
  board.square = 0.05;
  std::mt19937 rng(8);
  std::vector<SharedBoardView> views;
  const double pan_cmd = kPi / 1.02 * 0.93;  // the platform turned round, about 170 deg
  for (int i = 0; i < 4; ++i) {
    // Boards 1.2-1.6 m behind the rig, tilted differently.
    const Eigen::Isometry3d world_from_board = poseFromRotationVector(
        Eigen::Vector3d(0.0, kPi, 0.0) + Eigen::Vector3d(0.1 * i - 0.15, 0.1, 0.05),
        {0.2 - 0.05 * i, -0.1, -1.3 - 0.1 * i});
    SharedBoardView v;
    v.label = "placement " + std::to_string(i);
    v.commanded = {pan_cmd + 0.05 * (i - 2), 0.0};
    std::vector<cv::Point3f> obj;
    const Eigen::Isometry3d fc =
        front.color_from_depth * motors.worldFromFront(v.commanded).inverse() * world_from_board;
    const Eigen::Isometry3d rc =
        rear.color_from_depth * world_from_rear.inverse() * world_from_board;
    ASSERT_TRUE(
        testing::synthesizeCorners(front.color, fc, board, 0.1, rng, &v.front_points, &obj));
    ASSERT_TRUE(testing::synthesizeCorners(rear.color, rc, board, 0.1, rng, &v.rear_points,
                                           &v.object_points));
    views.push_back(v);
  }
  const RearCalibrationResult r = calibrateRearCamera(views, motors, front, rear);
  EXPECT_LT(radToDeg(rotationAngleBetween(r.world_from_rear.linear(), world_from_rear.linear())),
            0.1);
  EXPECT_LT((r.world_from_rear.translation() - world_from_rear.translation()).norm(), 0.003);
  EXPECT_LT(r.rear_rms_px, 0.2);
  EXPECT_THROW(calibrateRearCamera({}, motors, front, rear), InvalidInput);
}

}  // namespace
}  // namespace air
