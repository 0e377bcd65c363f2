#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>
#include <random>

#include "calibration/camera_projection.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "calibration/rig_comparison.hpp"
#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "synthetic_views.hpp"

namespace air {
namespace {

// In-plane offsets of a board's corners less their least-squares smooth part: a shift, a linear
// map and the two projective terms of a linearised homography over the grid.
Eigen::VectorXd withoutSmoothPart(const std::vector<cv::Point3f>& grid,
                                  const std::vector<cv::Point2f>& d) {
  Eigen::MatrixXd a(2 * grid.size(), 8);
  Eigen::VectorXd b(2 * grid.size());
  double x0 = 1e30, x1 = -1e30, y0 = 1e30, y1 = -1e30;
  for (const cv::Point3f& p : grid) {
    x0 = std::min(x0, static_cast<double>(p.x));
    x1 = std::max(x1, static_cast<double>(p.x));
    y0 = std::min(y0, static_cast<double>(p.y));
    y1 = std::max(y1, static_cast<double>(p.y));
  }
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const double x = (2.0 * static_cast<double>(grid[i].x) - x0 - x1) / (x1 - x0);
    const double y = (2.0 * static_cast<double>(grid[i].y) - y0 - y1) / (y1 - y0);
    const auto r = static_cast<Eigen::Index>(2 * i);
    a.row(r) << 1, x, y, 0, 0, 0, x * x, x * y;
    a.row(r + 1) << 0, 0, 0, 1, x, y, x * y, y * y;
    b(r) = static_cast<double>(d[i].x);
    b(r + 1) = static_cast<double>(d[i].y);
  }
  const Eigen::VectorXd sol = a.colPivHouseholderQr().solve(b);
  return b - a * sol;
}

// Board points, placed by `pose` in the camera's frame, projected by `cam` with Gaussian noise on
// each pixel coordinate (x then y per point); false when one falls behind or outside the image.
bool projectWithNoise(const PinholeCamera& cam, const Eigen::Isometry3d& pose,
                      const std::vector<Eigen::Vector3d>& points,
                      std::normal_distribution<double>& noise, std::mt19937& rng,
                      std::vector<cv::Point2f>* image) {
  bool inside = true;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d c = pose * p;
    const Eigen::Vector2d px = cam.project(c);
    inside = inside && c.z() > 0.1 && px.x() > 0 && px.y() > 0 && px.x() < cam.width &&
             px.y() < cam.height;
    image->emplace_back(static_cast<float>(px.x() + noise(rng)),
                        static_cast<float>(px.y() + noise(rng)));
  }
  return inside;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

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

// Views as a calibration guide asks for them: the board over the whole image (its centre aimed
// at a 6 x 4 grid from 12 % to 88 % of the width and height) at 0.8-1.2 m, tilted up to ~35 deg.
// Where a pose does not fit in the image the aim moves a tenth of the way to the centre.
std::vector<BoardView> coveringViews(const PinholeCamera& cam, const BoardSpec& board, double noise,
                                     unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d centre(0.5 * (board.cols - 1) * board.square,
                               0.5 * (board.rows - 1) * board.square, 0.0);
  std::vector<BoardView> out;
  for (int gy = 0; gy < 4; ++gy)
    for (int gx = 0; gx < 6; ++gx) {
      const Eigen::Vector3d rv(0.6 * u(rng), 0.6 * u(rng), 0.3 * u(rng));
      const double depth = 1.0 + 0.2 * u(rng);
      for (double pull = 0.0; pull < 1.0; pull += 0.1) {
        const double fx = 0.12 + 0.76 * gx / 5.0, fy = 0.12 + 0.76 * gy / 3.0;
        const Eigen::Vector2d aim((0.5 + (fx - 0.5) * (1.0 - pull)) * cam.width,
                                  (0.5 + (fy - 0.5) * (1.0 - pull)) * cam.height);
        const Eigen::Vector3d ray((aim.x() - cam.cx) / cam.fx, (aim.y() - cam.cy) / cam.fy, 1.0);
        Eigen::Isometry3d pose = poseFromRotationVector(rv, Eigen::Vector3d::Zero());
        pose.translation() = depth * ray - pose.linear() * centre;
        BoardView v;
        v.name = "view" + std::to_string(out.size()) + ".png";
        if (testing::synthesizeCorners(cam, pose, board, noise, rng, &v.image_points,
                                       &v.object_points)) {
          out.push_back(v);
          break;
        }
      }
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

// Releasing the print (the default) adds parameters a board printed exactly does not need, and
// the print's smooth part (a homography's worth) trades against the lens: what it costs such a
// board is scatter, not a bias. Over 12 seeds of 20 views at 0.05 px the principal point's RMS
// error grows by 31 % and the focal length's by 27 % (limits 40 % and 35 %); held at the nominal
// grid (hold_smooth_print) the smooth part costs 9 % and 14 %, but then a printed board's own
// smooth error stays in the lens (CalibrationScene.TheIntrinsicsBoardsPrintIsReleased: 3.1 px).
TEST(Intrinsics, ReleasingThePrintCostsAnExactBoardSomeScatter) {
  const PinholeCamera truth = testing::kinectV2Color();
  BoardSpec board;
  board.square = 0.04;
  double e0 = 0, e1 = 0, e2 = 0, f0 = 0, f1 = 0, f2 = 0;
  IntrinsicsOptions exact;
  exact.release_points = false;
  IntrinsicsOptions held;
  held.hold_smooth_print = true;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const std::vector<BoardView> v = views(truth, board, 20, 0.05, seed);
    const IntrinsicsResult a = calibrateIntrinsics(v, truth.size(), exact);
    const IntrinsicsResult b = calibrateIntrinsics(v, truth.size(), {});
    const IntrinsicsResult c = calibrateIntrinsics(v, truth.size(), held);
    ASSERT_TRUE(b.board.released());
    const auto centre = [&](const IntrinsicsResult& r) {
      return std::pow(r.camera.cx - truth.cx, 2) + std::pow(r.camera.cy - truth.cy, 2);
    };
    e0 += centre(a);
    e1 += centre(b);
    e2 += centre(c);
    f0 += std::pow(a.camera.fx - truth.fx, 2);
    f1 += std::pow(b.camera.fx - truth.fx, 2);
    f2 += std::pow(c.camera.fx - truth.fx, 2);
  }
  std::printf(
      "[ figures  ] exact board, 12 seeds: principal point %.3f px RMS taken as exact, "
      "%.3f released, %.3f released with the smooth part held; fx %.3f / %.3f / %.3f px\n",
      std::sqrt(e0 / 12), std::sqrt(e1 / 12), std::sqrt(e2 / 12), std::sqrt(f0 / 12),
      std::sqrt(f1 / 12), std::sqrt(f2 / 12));
  EXPECT_LT(e1, 1.4 * 1.4 * e0);
  EXPECT_LT(f1, 1.35 * 1.35 * f0);
  EXPECT_LT(e2, e1);  // what holding the smooth part buys on an exact board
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
    std::vector<Eigen::Vector3d> surface;
    for (const cv::Point3f& p : view.object_points) surface.push_back(bowed(p));
    if (projectWithNoise(truth, pose, surface, noise, rng, &view.image_points)) v.push_back(view);
  }
  ASSERT_EQ(v.size(), 20u);
  IntrinsicsOptions flat;
  flat.estimate_board_shape = false;
  flat.release_points = false;  // the nominal board exactly: the bow alone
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
  // Four shape terms cost the principal point nothing worth the name (the flat board's 1 px),
  // with the print taken as exact; released as well (the default) it scatters more
  // (ReleasingThePrintCostsAnExactBoardSomeScatter: 1.1 -> 1.4 px RMS over seeds; here cx +0.66,
  // cy -0.97 px), so the default gets 1.5 px, about that scatter's RMS.
  IntrinsicsOptions shape_only;
  shape_only.release_points = false;
  const IntrinsicsResult shaped = calibrateIntrinsics(v, truth.size(), shape_only);
  EXPECT_NEAR(shaped.camera.fx, truth.fx, 1.0);
  EXPECT_NEAR(shaped.camera.cx, truth.cx, 1.0);
  EXPECT_NEAR(shaped.camera.cy, truth.cy, 1.0);
  std::printf(
      "[ figures  ] bowed board, released: cx %+.2f cy %+.2f px; shape only: cx %+.2f cy "
      "%+.2f px\n",
      released.camera.cx - truth.cx, released.camera.cy - truth.cy, shaped.camera.cx - truth.cx,
      shaped.camera.cy - truth.cy);
  EXPECT_NEAR(released.camera.fx, truth.fx, 1.0);
  EXPECT_NEAR(released.camera.cx, truth.cx, 1.5);
  EXPECT_NEAR(released.camera.cy, truth.cy, 1.5);
}

// A board printed 0.1 mm off per corner (a laser print's accuracy; the virtual rig's
// board_print): the nominal grid's error is a fixed pattern every view repeats, so taken as exact
// it biases the lens; released (board_geometry.hpp) the corners are found with it and the lens
// is not bent. The views, seed and print are drawn once, before the figures were seen.
TEST(Intrinsics, AnInexactPrintIsReleasedNotAbsorbed) {
  const PinholeCamera truth = testing::kinectV2Color();
  BoardSpec board;
  board.square = 0.05;
  std::mt19937 rng(23);
  std::normal_distribution<double> print(0.0, 1e-4);
  const std::vector<cv::Point3f> nominal = board.objectPoints();
  std::vector<cv::Point3f> printed;
  for (const cv::Point3f& p : nominal)
    printed.emplace_back(p.x + static_cast<float>(print(rng)), p.y + static_cast<float>(print(rng)),
                         0.0f);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.03);  // the virtual rig's corners: ~0.03 px
  std::vector<BoardView> v;
  for (int i = 0; v.size() < 20u && i < 1000; ++i) {
    const Eigen::Isometry3d pose =
        poseFromRotationVector({0.6 * u(rng), 0.6 * u(rng), 0.3 * u(rng)},
                               {-0.25 + 0.5 * u(rng), -0.15 + 0.3 * u(rng), 1.0 + 0.3 * u(rng)});
    BoardView view;
    view.name = "view" + std::to_string(v.size());
    view.object_points = nominal;
    std::vector<Eigen::Vector3d> surface;
    for (const cv::Point3f& p : printed) surface.emplace_back(p.x, p.y, p.z);
    if (projectWithNoise(truth, pose, surface, noise, rng, &view.image_points)) v.push_back(view);
  }
  ASSERT_EQ(v.size(), 20u);
  IntrinsicsOptions exact;
  exact.release_points = false;
  const IntrinsicsResult assumed = calibrateIntrinsics(v, truth.size(), exact);
  const IntrinsicsResult released = calibrateIntrinsics(v, truth.size(), {});
  ASSERT_TRUE(released.board.released());
  EXPECT_FALSE(assumed.board.released());
  // The print as found, against the truth's, both less their smooth part (a linearised
  // homography of the grid: the poses' gauge and what the estimate leaves by design, see
  // board_geometry.cpp).
  const auto residualOf = [&](const std::vector<cv::Point2f>& d) {
    return withoutSmoothPart(nominal, d);
  };
  std::vector<cv::Point2f> true_offsets, error;
  for (std::size_t i = 0; i < nominal.size(); ++i) {
    true_offsets.emplace_back(printed[i].x - nominal[i].x, printed[i].y - nominal[i].y);
    const cv::Point3f found = released.board.point(nominal[i]);
    error.emplace_back(found.x - printed[i].x, found.y - printed[i].y);
  }
  const double print_rms = residualOf(true_offsets).norm() / std::sqrt(double(nominal.size()));
  const double error_rms = residualOf(error).norm() / std::sqrt(double(nominal.size()));
  std::printf(
      "[ figures  ] inexact print (0.1 mm): cx %.2f / %.2f px off, cy %.2f / %.2f, fx %.2f / "
      "%.2f (nominal / released); RMS %.3f / %.3f px (OpenCV's on the nominal grid %.3f); the "
      "print %.4f mm RMS, found to %.4f mm\n",
      assumed.camera.cx - truth.cx, released.camera.cx - truth.cx, assumed.camera.cy - truth.cy,
      released.camera.cy - truth.cy, assumed.camera.fx - truth.fx, released.camera.fx - truth.fx,
      assumed.rms, released.rms, released.rms_nominal, 1e3 * print_rms, 1e3 * error_rms);
  // Released, the residual is the corners' noise (0.03 px per axis, 0.042 px RMS, less the
  // parameters fitted); taken as exact, the print's 0.1 mm (~0.1 px at 1 m) shows in it.
  EXPECT_LT(released.rms, 0.05);
  EXPECT_GT(released.rms_nominal, 0.07);
  // The print is found to well within its own size (the corners' noise is ~0.03 mm at 1 m, seen
  // 20 times; a third of the print's RMS leaves room for what the lens and shape take of it).
  EXPECT_LT(error_rms, print_rms / 3.0);
  // And the lens is nearer the truth than with the nominal grid taken as exact.
  const auto centreError = [&](const PinholeCamera& c) {
    return std::hypot(c.cx - truth.cx, c.cy - truth.cy);
  };
  EXPECT_LT(centreError(released.camera), centreError(assumed.camera));
  EXPECT_LT(centreError(released.camera), 1.0);
  EXPECT_NEAR(released.camera.fx, truth.fx, 1.0);
}

// A board's geometry from views by a calibrated camera (the later steps: depth-colour, motor
// axes, rear camera, Gray code): the print and the bow are found with the camera held.
TEST(Intrinsics, ABoardsGeometryIsEstimatedByACalibratedCamera) {
  const PinholeCamera truth = testing::kinectV2Color();
  BoardSpec board;
  board.square = 0.055;
  std::mt19937 rng(29);
  std::normal_distribution<double> print(0.0, 1e-4);
  const std::vector<cv::Point3f> nominal = board.objectPoints();
  const double w = (board.cols - 1) * board.square, h = (board.rows - 1) * board.square;
  std::vector<Eigen::Vector3d> printed;
  for (const cv::Point3f& p : nominal) {
    const double xi = 2.0 * static_cast<double>(p.x) / w - 1.0;
    const double eta = 2.0 * static_cast<double>(p.y) / h - 1.0;
    printed.emplace_back(static_cast<double>(p.x) + print(rng),
                         static_cast<double>(p.y) + print(rng),
                         -0.8e-3 * (1.0 - xi * xi) * (1.0 - eta * eta));
  }
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.03);
  std::vector<std::vector<cv::Point2f>> image;
  for (int i = 0; image.size() < 12u && i < 1000; ++i) {
    const Eigen::Isometry3d pose =
        poseFromRotationVector({0.5 * u(rng), 0.5 * u(rng), 0.2 * u(rng)},
                               {-0.3 + 0.6 * u(rng), -0.2 + 0.3 * u(rng), 1.6 + 0.5 * u(rng)});
    std::vector<cv::Point2f> pts;
    if (projectWithNoise(truth, pose, printed, noise, rng, &pts)) image.push_back(pts);
  }
  ASSERT_EQ(image.size(), 12u);
  std::vector<CameraBoardView> views;
  for (const auto& pts : image) views.push_back({&truth, &pts, &nominal});
  const BoardGeometry g = estimateBoardGeometry(views, {});
  ASSERT_TRUE(g.released());
  EXPECT_TRUE(estimateBoardGeometry(views, {}, 13).empty());  // fewer views than asked: nominal
  // Each corner where it was printed in the board's plane, both less their smooth part (the
  // poses' gauge, and what the estimate leaves by design), and the bow.
  std::vector<cv::Point2f> true_print, error;
  for (std::size_t i = 0; i < nominal.size(); ++i) {
    const cv::Point3f f = g.point(nominal[i]);
    true_print.emplace_back(static_cast<float>(printed[i].x()) - nominal[i].x,
                            static_cast<float>(printed[i].y()) - nominal[i].y);
    error.emplace_back(f.x - static_cast<float>(printed[i].x()),
                       f.y - static_cast<float>(printed[i].y()));
  }
  const double before =
      withoutSmoothPart(nominal, true_print).norm() / std::sqrt(double(nominal.size()));
  const double after = withoutSmoothPart(nominal, error).norm() / std::sqrt(double(nominal.size()));
  BoardGeometry bow;  // the truth's bow as a geometry, for its figure of flatness
  bow.nominal = nominal;
  bow.shape.x1 = w;
  bow.shape.y1 = h;
  bow.shape.terms = {0.8e-3, 0.8e-3, 0.0, -0.8e-3};  // -b (1 - xi^2)(1 - eta^2), less its constant
  std::printf(
      "[ figures  ] held camera, 12 views at 1.1-2.1 m: the print's scatter %.4f mm RMS, "
      "found to %.4f mm; out of flat %.3f mm, true %.3f; %s\n",
      1e3 * before, 1e3 * after, 1e3 * g.flatnessMax(), 1e3 * bow.flatnessMax(),
      g.summary().c_str());
  // Corners at 1.6 m are ~0.05 mm per 0.03 px, seen 12 times: well within the print's scatter.
  EXPECT_LT(after, before / 3.0);
  EXPECT_NEAR(g.flatnessMax(), bow.flatnessMax(), 0.25 * bow.flatnessMax());
}

// A lens with thin-prism terms (decentring and a tilted sensor: Weng et al. 1992), of the virtual
// rig's lens_mismatch size, up to ~1 px at the image's corner, seen in boards over the whole image.
// What matters is where the camera's rays go (a common rotation apart, which the extrinsics take
// up): the default model (12 coefficients, the thin-prism terms under their prior) puts them
// nearer the truth's than the 5-coefficient model, which bends its principal point and tangential
// terms to meet the prism. The principal point itself is not the measure: with either model it
// trades against the tangential and prism terms by about a pixel at this noise.
TEST(Intrinsics, AThinPrismLensIsFittedNotAbsorbed) {
  PinholeCamera truth = testing::kinectV2Color();
  truth.dist.resize(12, 0.0);
  truth.dist[8] = 1e-3;
  truth.dist[9] = -4e-4;
  truth.dist[10] = -7e-4;
  truth.dist[11] = 3e-4;
  BoardSpec board;
  board.square = 0.05;
  std::vector<double> rays5;
  std::vector<double> rays12;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const std::vector<BoardView> v = coveringViews(truth, board, 0.05, seed);
    ASSERT_EQ(v.size(), 24u);
    IntrinsicsOptions brown;
    brown.thin_prism = false;
    const IntrinsicsResult five = calibrateIntrinsics(v, truth.size(), brown);
    const IntrinsicsResult twelve = calibrateIntrinsics(v, truth.size(), {});
    ASSERT_EQ(five.camera.dist.size(), 5u);
    ASSERT_EQ(twelve.camera.dist.size(), 12u);
    EXPECT_LT(twelve.rms, 0.08);  // the corners' noise: 0.05 px per axis, 0.07 px RMS
    rays5.push_back(cameraRaysPx(five.camera, truth));
    rays12.push_back(cameraRaysPx(twelve.camera, truth));
    std::printf(
        "[ figures  ] thin-prism lens, seed %u: rays %.3f px RMS off the truth's with 5 "
        "coefficients, %.3f px with 12; RMS %.3f / %.3f px\n",
        seed, rays5.back(), rays12.back(), five.rms, twelve.rms);
  }
  // Over five draws of the views (medians: one unlucky draw is not the model's fault). The
  // 5-coefficient fit keeps a systematic 0.1-0.2 px; with the prism terms the rays are nearer
  // the noise's own reach, and no worse than 0.15 px.
  EXPECT_LT(median(rays12), 0.8 * median(rays5));
  EXPECT_LT(median(rays12), 0.15);
}

// The Ceres cost functors' projection (camera_projection.hpp) against OpenCV's projectPoints, for
// every length of OpenCV's model (a second implementation): to 1e-9 px.
TEST(CameraProjection, AgreesWithOpenCvForEveryModelLength) {
  const std::vector<double> full = {-0.05, 0.03,  1e-3, -5e-4, -0.01, 0.02,
                                    -0.01, 0.005, 1e-3, -4e-4, -7e-4, 3e-4};
  const double k[4] = {1050.0, 1052.0, 962.0, 541.0};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const std::size_t n : {0u, 4u, 5u, 8u, 12u}) {
    SCOPED_TRACE(n);
    const std::vector<double> dist(full.begin(), full.begin() + static_cast<long>(n));
    cv::Mat kc = (cv::Mat_<double>(3, 3) << k[0], 0, k[2], 0, k[1], k[3], 0, 0, 1);
    const std::array<double, kDistortionTerms> block = fullDistortion(dist);
    for (int i = 0; i < 50; ++i) {
      const double p[3] = {0.6 * u(rng), 0.4 * u(rng), 1.0 + 0.2 * u(rng)};
      std::vector<cv::Point2d> cv_uv;
      cv::projectPoints(std::vector<cv::Point3d>{{p[0], p[1], p[2]}}, cv::Vec3d(0, 0, 0),
                        cv::Vec3d(0, 0, 0), kc, dist, cv_uv);
      double uv[2];
      projectWithDistortion(k, dist, p, uv);
      EXPECT_NEAR(uv[0], cv_uv[0].x, 1e-9);
      EXPECT_NEAR(uv[1], cv_uv[0].y, 1e-9);
      double uv_block[2];
      projectWithDistortionParams(k, block.data(), p, uv_block);
      EXPECT_NEAR(uv_block[0], cv_uv[0].x, 1e-9);
      EXPECT_NEAR(uv_block[1], cv_uv[0].y, 1e-9);
    }
  }
  // Which terms a fit leaves out: a 5-term model all but k1 k2 p1 p2 k3; a thin-prism model
  // without the rational terms k4 k5 k6.
  EXPECT_EQ(unusedDistortionTerms(5, false), (std::vector<int>{5, 6, 7, 8, 9, 10, 11}));
  EXPECT_EQ(unusedDistortionTerms(12, false), (std::vector<int>{5, 6, 7}));
  EXPECT_TRUE(unusedDistortionTerms(12, true).empty());
  EXPECT_EQ(unusedDistortionTerms(8, true), (std::vector<int>{8, 9, 10, 11}));
}

TEST(Intrinsics, WritesOpenCvSampleLayout) {
  const PinholeCamera truth = testing::kinectV2Color();
  BoardSpec board;
  // 16 views: enough for the thin-prism terms (thin_prism_min_views), which the file then has.
  const IntrinsicsResult r = calibrateIntrinsics(views(truth, board, 16, 0.1, 2), truth.size(), {});
  ASSERT_TRUE(r.thin_prism);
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
  EXPECT_EQ(d.total(), 12u);  // thin-prism terms by default: OpenCV's 12-coefficient model
  EXPECT_NE(static_cast<int>(fs["flags"]) & cv::CALIB_THIN_PRISM_MODEL, 0);
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 1920);
  EXPECT_EQ(static_cast<int>(fs["image_height"]), 1080);
  EXPECT_NEAR(static_cast<double>(fs["avg_reprojection_error"]), r.rms, 1e-12);
  cv::Mat per_view;
  fs["per_view_reprojection_errors"] >> per_view;
  EXPECT_EQ(per_view.total(), 16u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace air
