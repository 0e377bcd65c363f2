// Lens pre-distortion: the map against PinholeCamera's own undistortion, the round trip through
// the lens model, the canvas that holds every panel pixel's ideal position, and the remap.
#include <gtest/gtest.h>

#include <random>

#include "geometry/errors.hpp"
#include "projection/predistortion_map.hpp"
#include "projection_scenes.hpp"

namespace air {
namespace {

PinholeCamera eightCoefficientProjector() {
  PinholeCamera p = test::testProjector(640, 400, true);
  p.dist = {0.08, -0.04, 0.001, -0.0007, 0.01, 0.002, -0.003, 0.001};
  return p;
}

// Every panel pixel's map entry is the ideal pixel of its ray: mapping it back through the lens
// model (PinholeCamera::project of that ray) returns the panel pixel.
TEST(PredistortionMap, RoundTripThroughTheLens) {
  for (const PinholeCamera& p :
       {test::testProjector(640, 400, true), eightCoefficientProjector()}) {
    const PredistortionMap map(p);
    ASSERT_FALSE(map.identity());
    const PinholeCamera& ideal = map.idealCamera();
    EXPECT_FALSE(ideal.hasDistortion());
    EXPECT_EQ(ideal.fx, p.fx);
    int checked = 0;
    for (int v = 0; v < p.height; v += 7)
      for (int u = 0; u < p.width; u += 7) {
        const cv::Vec2d m = map.map().at<cv::Vec2f>(v, u);
        ASSERT_NE(m[0], static_cast<double>(PredistortionMap::kInvalid)) << u << "," << v;
        // The ideal canvas pixel, as a ray of the ideal camera, seen by the real lens.
        const Eigen::Vector3d ray((m[0] - ideal.cx) / ideal.fx, (m[1] - ideal.cy) / ideal.fy, 1.0);
        const Eigen::Vector2d back = p.project(ray);
        // The map is float32: 1e-4 px at coordinates up to ~700.
        EXPECT_NEAR(back.x(), u, 1e-3) << u << "," << v;
        EXPECT_NEAR(back.y(), v, 1e-3) << u << "," << v;
        // And it agrees with PinholeCamera's own (numeric) undistortion.
        const Eigen::Vector2d ref = p.undistortPixel({u, v});
        EXPECT_NEAR(m[0] - (ideal.cx - p.cx), ref.x(), 1e-3);
        EXPECT_NEAR(m[1] - (ideal.cy - p.cy), ref.y(), 1e-3);
        ++checked;
      }
    EXPECT_GT(checked, 4000);
  }
}

// A barrel lens (k1 < 0) shows the panel's corners at ideal positions beyond the panel: the
// canvas grows to hold them, and every map entry keeps its bilinear neighbours inside it.
TEST(PredistortionMap, CanvasHoldsEveryIdealPosition) {
  PinholeCamera p = test::testProjector(640, 400, true);
  p.dist = {-0.09, 0.02, 0.0012, -0.0008, 0.0};
  const PredistortionMap map(p);
  const PinholeCamera& ideal = map.idealCamera();
  EXPECT_GT(ideal.width, p.width + 4);
  EXPECT_GT(ideal.height, p.height + 4);
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (int v = 0; v < p.height; ++v)
    for (int u = 0; u < p.width; ++u) {
      const cv::Vec2d m = map.map().at<cv::Vec2f>(v, u);
      min_x = std::min<double>(min_x, m[0]);
      max_x = std::max<double>(max_x, m[0]);
      min_y = std::min<double>(min_y, m[1]);
      max_y = std::max<double>(max_y, m[1]);
    }
  EXPECT_GE(min_x, 0.0);
  EXPECT_GE(min_y, 0.0);
  EXPECT_LE(max_x, ideal.width - 1.0);
  EXPECT_LE(max_y, ideal.height - 1.0);
  // Tight: at most two pixels of slack beyond the extremes on each side.
  EXPECT_LT(min_x, 2.0);
  EXPECT_GT(max_x, ideal.width - 3.0);
}

TEST(PredistortionMap, NoDistortionIsTheIdentity) {
  const PinholeCamera p = test::testProjector(320, 200, false);
  const PredistortionMap map(p);
  EXPECT_TRUE(map.identity());
  EXPECT_EQ(map.idealCamera().width, 320);
  EXPECT_EQ(map.map().at<cv::Vec2f>(17, 33), cv::Vec2f(33.0f, 17.0f));
  EXPECT_TRUE(map.builtFor(p));
  PinholeCamera other = p;
  other.cx += 1.0;
  EXPECT_FALSE(map.builtFor(other));
  cv::Mat img(200, 320, CV_8UC3);
  cv::randu(img, 0, 256);
  EXPECT_EQ(cv::norm(map.apply(img, cv::Scalar()), img, cv::NORM_INF), 0.0);
  PinholeCamera bad = p;
  bad.fx = -1.0;
  EXPECT_THROW(PredistortionMap{bad}, InvalidInput);
}

// A single bright ideal pixel shows up on the panel where the lens sends that ideal ray: the
// remap moves content the right way (not the inverse), and it is bilinear.
TEST(PredistortionMap, ApplyMovesContentToWhereTheLensSendsIt) {
  const PinholeCamera p = test::testProjector(640, 400, true);
  const PredistortionMap map(p);
  const PinholeCamera& ideal = map.idealCamera();
  // An ideal pixel near the corner, where the distortion is largest.
  const int ix = 40, iy = 30;
  cv::Mat img(ideal.height, ideal.width, CV_8UC3, cv::Scalar::all(0));
  img.at<cv::Vec3b>(iy, ix) = cv::Vec3b(255, 255, 255);
  const cv::Mat out = map.apply(img, cv::Scalar(0, 0, 0));
  // Where the real lens puts the ideal ray of (ix, iy).
  const Eigen::Vector2d target =
      p.project(Eigen::Vector3d((ix - ideal.cx) / ideal.fx, (iy - ideal.cy) / ideal.fy, 1.0));
  // The ideal pixel moves by several pixels: the test means something.
  EXPECT_GT((target - Eigen::Vector2d(ix - (ideal.cx - p.cx), iy - (ideal.cy - p.cy))).norm(), 3.0);
  cv::Mat grey;
  cv::extractChannel(out, grey, 0);
  double sum = 0, sx = 0, sy = 0;
  for (int v = 0; v < grey.rows; ++v)
    for (int u = 0; u < grey.cols; ++u) {
      const double g = grey.at<std::uint8_t>(v, u);
      sum += g;
      sx += g * u;
      sy += g * v;
    }
  ASSERT_GT(sum, 0.0);
  // The centroid of the bilinear splat lies on the target within its rounding (0.1 px).
  EXPECT_NEAR(sx / sum, target.x(), 0.1);
  EXPECT_NEAR(sy / sum, target.y(), 0.1);
  EXPECT_THROW(map.apply(cv::Mat(10, 10, CV_8UC3), cv::Scalar()), InvalidInput);
}

}  // namespace
}  // namespace air
