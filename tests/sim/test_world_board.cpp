// A chessboard ray cast at one sample per pixel, with the pixel footprint filtering, is detected
// by OpenCV with its corners where the ideal camera projects them: proof that the analytically
// filtered print is unbiased. And the analytic filter equals a brute-force integral.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "geometry/pinhole_camera.hpp"
#include "geometry/pose.hpp"
#include "sim/scene.hpp"
#include "sim/world.hpp"
#include "test_sensor_scenes.hpp"

using namespace air::sim;

namespace {

SceneDescription boardScene(const Eigen::Vector3d& center, const Eigen::Vector3d& rotation_deg) {
  SceneDescription s;
  s.name = "board";
  Material wall;
  wall.name = "wall";
  wall.albedo = Eigen::Vector3f::Constant(0.45f);
  s.materials.push_back(wall);
  Shape w;
  w.kind = Shape::Kind::Plane;
  w.size = Eigen::Vector3d(6, 6, 0);
  w.world_from_object.translation() = Eigen::Vector3d(0, 0, 2.5);
  w.material = "wall";
  s.shapes.push_back(w);
  Board b;
  b.name = "board";
  b.cols = 9;
  b.rows = 6;
  b.square = 0.04;
  b.margin = 0.03;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = air::rotationFromEulerDegrees(rotation_deg);
  pose.translation() = center - pose.linear() * Eigen::Vector3d(0.5 * (b.cols - 1) * b.square,
                                                                0.5 * (b.rows - 1) * b.square, 0);
  b.poses.push_back(pose);
  s.boards.push_back(b);
  return s;
}

/// Renders the world's albedo through an ideal camera at the origin (8-bit grey, linear).
cv::Mat render(const World& world, const air::PinholeCamera& cam, bool filter) {
  std::vector<Ray> rays(static_cast<std::size_t>(cam.width * cam.height));
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      Ray& r = rays[static_cast<std::size_t>(v * cam.width + u)];
      r.direction = Eigen::Vector3f(static_cast<float>((u - cam.cx) / cam.fx),
                                    static_cast<float>((v - cam.cy) / cam.fy), 1.0f);
      // Angular pixel size along the ray: 1 / fx at the centre, shrinking by cos^2 off-axis.
      r.spread = filter ? static_cast<float>(1.0 / cam.fx) / r.direction.squaredNorm() : 0.0f;
    }
  std::vector<Hit> hits(rays.size());
  world.intersect(rays.data(), hits.data(), rays.size());
  cv::Mat img(cam.height, cam.width, CV_8UC1);
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Hit& h = hits[static_cast<std::size_t>(v * cam.width + u)];
      img.at<unsigned char>(v, u) = cv::saturate_cast<unsigned char>(255.0f * h.albedo.x());
    }
  return img;
}

struct CornerError {
  double worst = -1.0;             ///< largest distance (px), -1 when the board is not found
  Eigen::Vector2d mean{1e9, 1e9};  ///< mean error vector (px): the bias
};

/// Detected corners against the true projections.
CornerError cornerError(const SceneDescription& scene, const air::PinholeCamera& cam, bool filter) {
  const World world(scene);
  const cv::Mat img = render(world, cam, filter);
  const Board& b = scene.boards[0];
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(img, cv::Size(b.cols, b.rows), corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return {};
  cv::cornerSubPix(img, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
  std::vector<Eigen::Vector2d> truth;
  for (const auto& c : b.cornerPoints()) truth.push_back(cam.project(b.poses[0] * c));
  if (corners.size() != truth.size()) return {};
  CornerError e;
  e.worst = 0.0;
  e.mean.setZero();
  for (const auto& d : corners) {
    const Eigen::Vector2d found(static_cast<double>(d.x), static_cast<double>(d.y));
    Eigen::Vector2d nearest = truth[0];
    for (const auto& t : truth)
      if ((t - found).norm() < (nearest - found).norm()) nearest = t;
    e.worst = std::max(e.worst, (found - nearest).norm());
    e.mean += (found - nearest) / static_cast<double>(corners.size());
  }
  return e;
}

/// OpenCV's classic detector with cornerSubPix on a render; empty when the board is not found.
std::vector<cv::Point2f> detectedCorners(const cv::Mat& img, const Board& b) {
  std::vector<cv::Point2f> corners;
  if (!cv::findChessboardCorners(img, cv::Size(b.cols, b.rows), corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return {};
  cv::cornerSubPix(img, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
  return corners;
}

air::PinholeCamera idealCamera() {
  air::PinholeCamera cam;
  cam.width = 800;
  cam.height = 600;
  cam.fx = cam.fy = 600.0;
  cam.cx = 399.5;
  cam.cy = 299.5;
  return cam;
}

}  // namespace

TEST(WorldBoard, RenderedCornersAreWhereTheCameraProjectsThem) {
  // Tolerance 0.1 px per corner (the brief): filtering over the pixel footprint makes the rendered
  // X-junctions point-symmetric about the true corners. What is left is cornerSubPix's own
  // phase-dependent error on sharp images: a brute-force 16x16 supersampled (exact box) render
  // gives 0.14 / 0.10 / 0.09 px worst here, the tent filter 0.093 / 0.065 / 0.072 px. The mean
  // error (the bias) must be far smaller: 0.02 px (measured <= 0.01).
  const air::PinholeCamera cam = idealCamera();
  for (const auto& [center, rot] : std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>{
           {{0.0, 0.0, 0.9}, {0, 0, 0}},
           {{0.05, -0.02, 0.9}, {15, -20, 5}},
           {{-0.1, 0.08, 1.2}, {-25, 30, -10}}}) {
    SCOPED_TRACE("board at " + std::to_string(center.z()) + " m, rotated " +
                 std::to_string(rot.x()) + " " + std::to_string(rot.y()));
    const CornerError err = cornerError(boardScene(center, rot), cam, true);
    ASSERT_GE(err.worst, 0.0) << "board not found";
    EXPECT_LT(err.worst, 0.1);
    EXPECT_LT(err.mean.norm(), 0.02);
    // Without filtering (point samples) the same corners are off by up to ~0.5 px.
    const CornerError raw = cornerError(boardScene(center, rot), cam, false);
    EXPECT_GT(raw.worst, err.worst);
  }
}

TEST(WorldBoard, BoardFaceCarriesTheChessboardInTheOpenCvFrame) {
  // Board frame: origin at the first inner corner, x along columns, z into the board. The square
  // diagonally outside the first corner (x, y < 0) is black; the margin is white.
  const SceneDescription s = boardScene({0, 0, 1.0}, {0, 0, 0});
  const World w(s);
  const Board& b = s.boards[0];
  const auto albedoAt = [&](double x, double y) {
    Ray r;
    r.direction = (b.poses[0] * Eigen::Vector3d(x, y, 0)).normalized().cast<float>();
    Hit h;
    w.intersect(&r, &h, 1);
    EXPECT_TRUE(h.valid);
    EXPECT_EQ(w.objectNames()[h.object], "board");
    return h.albedo.x();
  };
  EXPECT_FLOAT_EQ(albedoAt(-0.02, -0.02), b.black.x());
  EXPECT_FLOAT_EQ(albedoAt(0.02, -0.02), b.white.x());
  EXPECT_FLOAT_EQ(albedoAt(0.02, 0.02), b.black.x());
  EXPECT_FLOAT_EQ(albedoAt(-0.05, -0.05), b.white.x());  // margin (beyond the squares)
  EXPECT_FLOAT_EQ(albedoAt(b.cols * b.square + 0.01, 0.02), b.white.x());
  // The printed face is at board z = 0: a ray to the first corner hits at that distance.
  Ray r;
  r.direction = b.poses[0].translation().cast<float>();
  Hit h;
  w.intersect(&r, &h, 1);
  EXPECT_NEAR(h.t, 1.0f, 1e-6f);
  EXPECT_NEAR(h.normal.z(), -1.0f, 1e-6f);
}

TEST(WorldBoard, FilteredAlbedoEqualsANumericTentIntegral) {
  // A ray perpendicular to the board at distance d with spread a has a footprint w = d a; the
  // analytic filter is a tent of half-width w. Compare with 801 x 801 point samples, tent-weighted.
  const SceneDescription s = boardScene({0, 0, 1.0}, {0, 0, 0});
  const World w(s);
  const Board& b = s.boards[0];
  const Eigen::Isometry3d& pose = b.poses[0];
  const auto sample = [&](double x, double y, float spread) {
    Ray r;
    r.origin = (pose * Eigen::Vector3d(x, y, -0.5)).cast<float>();
    r.direction = pose.linear().col(2).cast<float>();
    r.spread = spread;
    Hit h;
    w.intersect(&r, &h, 1);
    return static_cast<double>(h.albedo.x());
  };
  const float spread = 0.012f;  // footprint 6 mm at 0.5 m
  const double fw = 0.5 * static_cast<double>(spread);
  // At a corner, on an edge, inside a square, across the margin border, in the margin.
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{
           {0.04, 0.04}, {0.041, 0.0615}, {0.062, 0.058}, {-0.04 + 0.002, 0.05}, {-0.055, 0.1}}) {
    const int n = 400;
    std::vector<Ray> rays;
    std::vector<double> weight;
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j) {
        const double a = fw * i / n, c = fw * j / n;
        Ray r;
        r.origin = (pose * Eigen::Vector3d(x + a, y + c, -0.5)).cast<float>();
        r.direction = pose.linear().col(2).cast<float>();
        rays.push_back(r);
        weight.push_back((1.0 - std::abs(a) / fw) * (1.0 - std::abs(c) / fw));
      }
    std::vector<Hit> hits(rays.size());
    w.intersect(rays.data(), hits.data(), rays.size());
    double sum = 0.0, weights = 0.0;
    for (std::size_t k = 0; k < hits.size(); ++k) {
      sum += weight[k] * static_cast<double>(hits[k].albedo.x());
      weights += weight[k];
    }
    // Tolerance: a Riemann sum over a step edge errs by up to about contrast (0.81) / (2 n),
    // 1e-3 here.
    EXPECT_NEAR(sample(x, y, spread), sum / weights, 1.5e-3) << x << " " << y;
  }
}

// Imperfections::board_warp (resources/scenes/README.md): a bowed board's face lies on its bow,
// its print follows it (the corners are detected where the camera projects the bowed corners, not
// the plane's), and the shipped calibration boards carry their bows unless the key is off.
TEST(WorldBoard, ABowedBoardsPrintLiesOnItsBow) {
  SceneDescription s = boardScene({-0.1, 0.08, 0.9}, {-25, 30, -10});
  s.boards[0].bow = 0.001;  // 1 mm towards the viewer at the centre
  const Board& b = s.boards[0];
  const World w(s);
  // Rays to bowed points hit at their distance: each grid line's chords sag at most 1 % of the bow
  // (10 um), a cell's two triangles across a doubly curved patch up to about twice that, and an
  // oblique ray (this pose: ~40 deg) sees it 1.3x longer: 40 um, 4 % of the bow.
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{
           {0.16, 0.10}, {0.0, 0.0}, {0.3, 0.05}, {0.08, 0.18}}) {
    const Eigen::Vector3d p = b.poses[0] * b.surfacePoint(x, y);
    Ray r;
    r.direction = p.normalized().cast<float>();
    Hit h;
    w.intersect(&r, &h, 1);
    ASSERT_TRUE(h.valid);
    EXPECT_NEAR(static_cast<double>(h.t), p.norm(), 4e-5) << x << " " << y;
  }
  // The bow at the middle of the extent is the full bow; the extent's edges are flat.
  const double xc = 0.5 * (b.cols - 1) * b.square, yc = 0.5 * (b.rows - 1) * b.square;
  EXPECT_NEAR(b.surfacePoint(xc, yc).z(), -0.001, 1e-12);
  EXPECT_NEAR(b.surfacePoint(-b.square - b.margin, yc).z(), 0.0, 1e-12);
  // Detected corners against the bowed projections (the flat board's 0.1 px, RenderedCorners...)
  // and against the plane's: this pose shows the bow as up to ~0.3 px.
  const air::PinholeCamera cam = idealCamera();
  const cv::Mat img = render(w, cam, true);
  const std::vector<cv::Point2f> corners = detectedCorners(img, b);
  ASSERT_FALSE(corners.empty()) << "board not found";
  double worst_bowed = 0.0, worst_flat_shift = 0.0;
  for (const Eigen::Vector3d& c : b.cornerPoints()) {
    const Eigen::Vector2d bowed = cam.project(b.poses[0] * b.surfacePoint(c.x(), c.y()));
    const Eigen::Vector2d flat = cam.project(b.poses[0] * c);
    double nearest = 1e9;
    for (const cv::Point2f& d : corners)
      nearest = std::min(nearest, (Eigen::Vector2d(d.x, d.y) - bowed).norm());
    worst_bowed = std::max(worst_bowed, nearest);
    worst_flat_shift = std::max(worst_flat_shift, (bowed - flat).norm());
  }
  EXPECT_LT(worst_bowed, 0.1);
  EXPECT_GT(worst_flat_shift, 0.15);
  // The shipped calibration scene's boards are bowed by their bow_mm; the key off flattens them.
  const SceneDescription shipped = loadScene("calibration");
  int bowed = 0;
  for (const Board& board : shipped.boards) {
    EXPECT_LE(std::abs(board.bow), 0.001) << board.name;  // a printed board: within a millimetre
    if (board.bow != 0.0) ++bowed;
  }
  EXPECT_EQ(bowed, static_cast<int>(shipped.boards.size()));
  const SceneDescription flat = air::sim::test::loadWithImperfections(
      resourceDir() + "/scenes/calibration.yaml", "board_warp: false");
  for (const Board& board : flat.boards) EXPECT_EQ(board.bow, 0.0) << board.name;
}

// Imperfections::board_print (resources/scenes/README.md): each vertex of a board's squares is
// printed off its nominal place; the rendered print carries the offsets (the corners are detected
// where the camera projects the printed corners, not the nominal ones), and the shipped boards
// carry offsets of the documented size, one set per print (on by default).
TEST(WorldBoard, APrintsCornersAreWherePrinted) {
  SceneDescription s = boardScene({0.0, 0.0, 0.5}, {10, -15, 5});
  Board& board = s.boards[0];
  // Offsets of 0.5 mm (5x the default), so that at 0.5 m (0.6 px per mm) they stand out of the
  // detector's own 0.1 px: a fixed pattern of vertex offsets.
  board.print_offsets.resize(static_cast<std::size_t>((board.cols + 2) * (board.rows + 2)));
  for (std::size_t i = 0; i < board.print_offsets.size(); ++i)
    board.print_offsets[i] = 0.0005 * Eigen::Vector2d(std::cos(2.3 * static_cast<double>(i)),
                                                      std::sin(1.7 * static_cast<double>(i)));
  const Board& b = s.boards[0];
  // The offset is the vertex's at a vertex, and bilinear between (an edge's midpoint: the mean).
  EXPECT_TRUE(b.printOffset(2 * b.square, 3 * b.square)
                  .isApprox(b.print_offsets[static_cast<std::size_t>(4 * (b.cols + 2) + 3)]));
  const Eigen::Vector2d mid = b.printOffset(2.5 * b.square, 3 * b.square);
  EXPECT_TRUE(
      mid.isApprox(0.5 * (b.print_offsets[static_cast<std::size_t>(4 * (b.cols + 2) + 3)] +
                          b.print_offsets[static_cast<std::size_t>(4 * (b.cols + 2) + 4)])));
  EXPECT_EQ(b.printOffset(-3 * b.square, 0.0), Eigen::Vector2d::Zero());  // off the squares
  const World w(s);
  const air::PinholeCamera cam = idealCamera();
  const cv::Mat img = render(w, cam, true);
  const std::vector<cv::Point2f> corners = detectedCorners(img, b);
  ASSERT_FALSE(corners.empty()) << "board not found";
  const std::vector<Eigen::Vector3d> printed = b.printedCornerPoints();
  const std::vector<Eigen::Vector3d> nominal = b.cornerPoints();
  double worst_printed = 0.0, worst_shift = 0.0;
  for (std::size_t i = 0; i < printed.size(); ++i) {
    const Eigen::Vector2d p = cam.project(b.poses[0] * printed[i]);
    double nearest = 1e9;
    for (const cv::Point2f& d : corners)
      nearest = std::min(nearest, (Eigen::Vector2d(d.x, d.y) - p).norm());
    worst_printed = std::max(worst_printed, nearest);
    worst_shift = std::max(worst_shift, (p - cam.project(b.poses[0] * nominal[i])).norm());
  }
  EXPECT_LT(worst_printed, 0.1);  // the flat board's detector error (RenderedCorners...)
  EXPECT_GT(worst_shift, 0.4);    // the offsets as seen: ~0.6 px per mm here
  // The shipped boards (the key on by default): offsets of the documented 0.1 mm per axis (the
  // sample's spread over the distinct prints' ~400 vertices x 2 axes, within 10 %: its standard
  // error is ~2.5 %), each print its own, and a board that names another's print (the calibration
  // scene's depth_board is the intrinsics board held farther) the same offsets.
  const SceneDescription shipped = loadScene("calibration");
  EXPECT_TRUE(shipped.imperfections.board_print);
  double sum2 = 0.0;
  std::size_t n = 0;
  const Board* intrinsics = nullptr;
  const Board* depth = nullptr;
  for (const Board& board_i : shipped.boards) {
    ASSERT_EQ(board_i.print_offsets.size(),
              static_cast<std::size_t>((board_i.cols + 2) * (board_i.rows + 2)))
        << board_i.name;
    if (board_i.name == "intrinsics_board") intrinsics = &board_i;
    if (board_i.name == "depth_board") depth = &board_i;
    if (board_i.print != board_i.name) continue;  // counted with its print
    for (const Eigen::Vector2d& o : board_i.print_offsets) {
      sum2 += o.squaredNorm();
      n += 2;
    }
  }
  EXPECT_NEAR(std::sqrt(sum2 / static_cast<double>(n)), 1e-4, 1e-5);
  EXPECT_NE(shipped.boards[0].print_offsets[0], shipped.boards[1].print_offsets[0]);
  ASSERT_TRUE(intrinsics && depth);
  EXPECT_EQ(depth->print, "intrinsics_board");
  EXPECT_EQ(depth->print_offsets, intrinsics->print_offsets);
  // Off: perfect prints.
  const SceneDescription exact = air::sim::test::loadWithImperfections(
      resourceDir() + "/scenes/calibration.yaml", "board_print: false");
  for (const Board& board_i : exact.boards) EXPECT_TRUE(board_i.print_offsets.empty());
}
