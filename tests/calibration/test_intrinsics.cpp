#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <filesystem>
#include <opencv2/core/persistence.hpp>
#include <random>

#include "calibration/intrinsics_calibration.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "synthetic_views.hpp"

namespace air {
namespace {

std::vector<BoardView> views(const PinholeCamera& cam, const BoardSpec& board, int n, double noise,
                             unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<BoardView> out;
  for (int i = 0; out.size() < static_cast<size_t>(n) && i < 1000; ++i) {
    const Eigen::Isometry3d pose =
        poseFromRotationVector({0.5 * u(rng), 0.5 * u(rng), 0.3 * u(rng)},
                               {-0.2 + 0.4 * u(rng), -0.15 + 0.2 * u(rng), 0.9 + 0.5 * u(rng)});
    BoardView v;
    v.name = "view" + std::to_string(out.size()) + ".png";
    if (testing::synthesizeCorners(cam, pose, board, noise, rng, &v.image_points, &v.object_points))
      out.push_back(v);
  }
  return out;
}

TEST(Intrinsics, RecoversTheCameraAndNamesTheOutlier) {
  const PinholeCamera truth = testing::kinectV2Color();
  BoardSpec board;
  board.square = 0.04;
  std::vector<BoardView> v = views(truth, board, 15, 0.1, 3);
  ASSERT_EQ(v.size(), 15u);
  // One view with a gross error (wrongly ordered corners), which must be found and named.
  std::reverse(v[4].image_points.begin(), v[4].image_points.begin() + 9);
  const IntrinsicsResult r = calibrateIntrinsics(v, truth.size(), {});
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].name, "view4.png");
  EXPECT_NE(r.rejected[0].reason.find("outlier"), std::string::npos);
  // 0.1 px noise over 14 views: the focal length to well under 0.1 %, centre under 1 px.
  EXPECT_NEAR(r.camera.fx, truth.fx, 1.0);
  EXPECT_NEAR(r.camera.fy, truth.fy, 1.0);
  EXPECT_NEAR(r.camera.cx, truth.cx, 1.0);
  EXPECT_NEAR(r.camera.cy, truth.cy, 1.0);
  EXPECT_LT(r.rms, 0.2);
}

TEST(Intrinsics, RefusesTooFewViews) {
  const PinholeCamera truth = testing::kinectV2Color();
  BoardSpec board;
  EXPECT_THROW(calibrateIntrinsics(views(truth, board, 3, 0.1, 1), truth.size(), {}), InvalidInput);
}

// Zhang's degenerate case: boards that all face one way (here moved about in one plane, and
// moved in depth) leave the focal length undetermined; refused, saying why.
TEST(Intrinsics, RefusesBoardsThatAllFaceOneWay) {
  const PinholeCamera truth = testing::kinectV2Color();
  BoardSpec board;
  std::mt19937 rng(4);
  std::vector<BoardView> parallel;
  const Eigen::Vector3d rotation(0.2, -0.1, 0.05);
  for (const Eigen::Vector3d& t :
       {Eigen::Vector3d(-0.3, -0.1, 0.9), Eigen::Vector3d(0.1, -0.1, 0.9),
        Eigen::Vector3d(-0.2, 0.1, 1.0), Eigen::Vector3d(0.1, 0.05, 1.2),
        Eigen::Vector3d(-0.1, -0.05, 1.4), Eigen::Vector3d(0.0, 0.0, 0.8)}) {
    BoardView v;
    v.name = "view" + std::to_string(parallel.size());
    ASSERT_TRUE(testing::synthesizeCorners(truth, poseFromRotationVector(rotation, t), board, 0.1,
                                           rng, &v.image_points, &v.object_points));
    parallel.push_back(v);
  }
  try {
    calibrateIntrinsics(parallel, truth.size(), {});
    FAIL() << "parallel boards must be refused";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("coplanar or parallel"), std::string::npos) << e.what();
  }
  // One tilted view among them is enough to determine the camera.
  BoardView tilted;
  tilted.name = "tilted";
  ASSERT_TRUE(
      testing::synthesizeCorners(truth, poseFromRotationVector({0.6, 0.3, 0.0}, {-0.1, 0.0, 1.0}),
                                 board, 0.1, rng, &tilted.image_points, &tilted.object_points));
  parallel.push_back(tilted);
  EXPECT_NO_THROW(calibrateIntrinsics(parallel, truth.size(), {}));
}

// A board bowed by a millimetre at its centre (printed boards on plates are flat to about that):
// with its shape estimated the lens model is not bent by it and the bow is measured; assumed flat,
// the focal length takes some of it and the residuals carry the rest.
TEST(Intrinsics, ABowedBoardIsEstimatedNotAbsorbed) {
  const PinholeCamera truth = testing::kinectV2Color();
  BoardSpec board;
  board.square = 0.04;
  const double bow = 0.001;
  const double w = (board.cols - 1) * board.square, h = (board.rows - 1) * board.square;
  const auto bowed = [&](const cv::Point3f& p) {
    const double xi = 2.0 * static_cast<double>(p.x) / w - 1.0;
    const double eta = 2.0 * static_cast<double>(p.y) / h - 1.0;
    return Eigen::Vector3d(p.x, p.y, -bow * (1.0 - xi * xi) * (1.0 - eta * eta));
  };
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<BoardView> v;
  for (int i = 0; v.size() < 20u && i < 1000; ++i) {
    const Eigen::Isometry3d pose =
        poseFromRotationVector({0.6 * u(rng), 0.6 * u(rng), 0.3 * u(rng)},
                               {-0.2 + 0.4 * u(rng), -0.15 + 0.2 * u(rng), 0.9 + 0.4 * u(rng)});
    BoardView view;
    view.name = "view" + std::to_string(v.size());
    view.object_points = board.objectPoints();
    bool inside = true;
    for (const cv::Point3f& p : view.object_points) {
      const Eigen::Vector3d c = pose * bowed(p);
      const Eigen::Vector2d px = truth.project(c);
      inside = inside && c.z() > 0.1 && px.x() > 0 && px.y() > 0 && px.x() < truth.width &&
               px.y() < truth.height;
      view.image_points.emplace_back(static_cast<float>(px.x() + noise(rng)),
                                     static_cast<float>(px.y() + noise(rng)));
    }
    if (inside) v.push_back(view);
  }
  ASSERT_EQ(v.size(), 20u);
  IntrinsicsOptions flat;
  flat.estimate_board_shape = false;
  const IntrinsicsResult assumed = calibrateIntrinsics(v, truth.size(), flat);
  const IntrinsicsResult released = calibrateIntrinsics(v, truth.size(), {});
  ASSERT_EQ(released.board_shape.size(), 4u);
  EXPECT_TRUE(assumed.board_shape.empty());
  // The bow's own figure: its corners' largest distance from their best plane.
  std::vector<Eigen::Vector3d> corners;
  for (const cv::Point3f& p : v[0].object_points) corners.push_back(bowed(p));
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& c : corners) centroid += c / static_cast<double>(corners.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& c : corners) scatter += (c - centroid) * (c - centroid).transpose();
  const Eigen::Vector3d normal =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0);
  double true_flatness = 0.0;
  for (const auto& c : corners)
    true_flatness = std::max(true_flatness, std::abs((c - centroid).dot(normal)));
  std::printf(
      "[ figures  ] bowed board: fx %.2f px off assumed flat, %.2f px with its shape; RMS %.3f / "
      "%.3f px; out of flat %.3f mm measured, %.3f mm true\n",
      assumed.camera.fx - truth.fx, released.camera.fx - truth.fx, assumed.rms, released.rms,
      released.board_flatness_max * 1e3, true_flatness * 1e3);
  // Estimated: the residual is the corners' noise (0.05 px per axis: 0.07 px RMS), and the bow is
  // measured to within a quarter of it (0.05 px at ~1 m is ~0.04 mm of a point's position).
  EXPECT_LT(released.rms, 0.09);
  EXPECT_GT(assumed.rms, released.rms);
  EXPECT_NEAR(released.board_flatness_max, true_flatness, 0.25 * true_flatness);
  EXPECT_LT(std::abs(released.camera.fx - truth.fx), std::abs(assumed.camera.fx - truth.fx));
  // Four shape terms cost the principal point nothing worth the name (the flat board's 1 px).
  EXPECT_NEAR(released.camera.fx, truth.fx, 1.0);
  EXPECT_NEAR(released.camera.cx, truth.cx, 1.0);
  EXPECT_NEAR(released.camera.cy, truth.cy, 1.0);
}

TEST(Intrinsics, WritesOpenCvSampleLayout) {
  const PinholeCamera truth = testing::kinectV2Color();
  BoardSpec board;
  const IntrinsicsResult r = calibrateIntrinsics(views(truth, board, 8, 0.1, 2), truth.size(), {});
  const std::string path =
      (std::filesystem::temp_directory_path() / "air_test_intrinsics.yaml").string();
  saveOpenCvIntrinsics(path, r, board, {});
  cv::FileStorage fs(path, cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat k;
  cv::Mat d;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  EXPECT_NEAR(k.at<double>(0, 0), r.camera.fx, 1e-9);
  EXPECT_EQ(d.total(), 5u);
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 1920);
  EXPECT_EQ(static_cast<int>(fs["image_height"]), 1080);
  EXPECT_NEAR(static_cast<double>(fs["avg_reprojection_error"]), r.rms, 1e-12);
  cv::Mat per_view;
  fs["per_view_reprojection_errors"] >> per_view;
  EXPECT_EQ(per_view.total(), 8u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace air
