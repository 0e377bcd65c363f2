// Dropouts against incidence, the structured-light emitter's shadow and ToF flying pixels.
// Checks sensors.md: Kinect v2 "for surfaces at about 10–30° to the viewing ray, up to 100% of
// pixels are invalid" (Sarbolandi et al.), "mixed (flying) pixels at depth edges"; Kinect 360
// "projector–IR camera baseline about 7.5 cm, so objects cast depth shadows on one side".
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sim/depth_renderer.hpp"
#include "sim/world.hpp"
#include "test_sensor_scenes.hpp"

namespace air::sim {
namespace {

struct Fraction {
  double measured = 0.0;
  double expected = 0.0;  // mean of the model's p(θ) over the pixels used
  int pixels = 0;
};

// Invalid fraction in the central (2 half + 1)² patch of a wall at `distance` turned by `yaw`.
Fraction dropoutFraction(DepthModel kind, double yaw, int half, std::uint64_t seed) {
  const double distance = 2.0;
  SceneDescription scene = test::baseScene("dropout wall", kind);
  scene.shapes.push_back(test::wall(distance, yaw));
  const World world(scene);
  const DepthSensorModel model = DepthSensorModel::forModel(kind);
  const PinholeCamera& cam = scene.truth.front.depth;
  const cv::Mat depth = DepthRenderer(model, cam)
                            .render(world, Eigen::Isometry3d::Identity(), NoiseStream(seed, 1, 0));
  const Eigen::Vector3d normal =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ();
  Fraction f;
  int invalid = 0;
  double expected = 0.0;
  const int u0 = cam.width / 2, v0 = cam.height / 2;
  for (int v = v0 - half; v <= v0 + half; ++v) {
    for (int u = u0 - half; u <= u0 + half; ++u) {
      const Eigen::Vector3d ray = cam.rayThrough(Eigen::Vector2d(u, v)).normalized();
      expected += model.dropoutProbability(std::acos(std::abs(ray.dot(normal))));
      invalid += depth.at<float>(v, u) <= 0.0f;
      ++f.pixels;
    }
  }
  f.measured = static_cast<double>(invalid) / f.pixels;
  f.expected = expected / f.pixels;
  return f;
}

class DropoutCurve : public ::testing::TestWithParam<DepthModel> {};

TEST_P(DropoutCurve, InvalidFractionFollowsTheModelAgainstIncidence) {
  const DepthModel kind = GetParam();
  for (double incidence_deg : {0.0, 30.0, 50.0, 60.0, 65.0, 68.0, 70.0, 72.0, 75.0, 78.0, 80.0}) {
    // 41 x 41 pixels: the incidence varies by about +-3 degrees across them (accounted for in
    // `expected`); 1681 pixels give a binomial standard error of at most 1.2%.
    const Fraction f = dropoutFraction(kind, degToRad(incidence_deg), 20, 11);
    std::printf("%s incidence %4.1f deg: invalid %.3f, model %.3f\n", toString(kind), incidence_deg,
                f.measured, f.expected);
    const double binomial = std::sqrt(f.expected * (1.0 - f.expected) / f.pixels);
    // 4 standard errors, plus 0.3% for the few pixels whose range or noise also drops them.
    EXPECT_NEAR(f.measured, f.expected, 4.0 * binomial + 0.003)
        << toString(kind) << " at incidence " << incidence_deg << " deg";
  }
}

INSTANTIATE_TEST_SUITE_P(Kinects, DropoutCurve,
                         ::testing::Values(DepthModel::KinectV2, DepthModel::Kinect360));

TEST(DropoutCurve, KinectV2LosesNearlyAllPixelsWithin10To20DegreesOfGrazing) {
  // Sarbolandi et al.: up to 100% invalid for surfaces at 10-30 degrees to the ray. Our curve:
  // near total (>= 85%) at 15 degrees and closer, little (< 15%) at 30 degrees and beyond.
  EXPECT_GT(dropoutFraction(DepthModel::KinectV2, degToRad(90.0 - 15.0), 20, 5).measured, 0.85);
  EXPECT_GT(dropoutFraction(DepthModel::KinectV2, degToRad(90.0 - 10.0), 20, 5).measured, 0.95);
  EXPECT_LT(dropoutFraction(DepthModel::KinectV2, degToRad(90.0 - 30.0), 20, 5).measured, 0.15);
  // Facing the camera: only the random dropouts (0.2%).
  EXPECT_LT(dropoutFraction(DepthModel::KinectV2, 0.0, 20, 5).measured, 0.01);
}

TEST(EmitterShadow, Kinect360LosesDepthBesideObjectsOnTheSideAwayFromItsEmitter) {
  // A box 1.2 m away in front of a wall at 2.4 m. The emitter sits 7.5 cm to the camera's +x, so
  // the wall just left (-x) of the box's silhouette is hidden from it: a band of width
  // f b (1/z_box − 1/z_wall) = 580 · 0.075 · (1/1.05 − 1/2.4) ≈ 23 px (front face at 1.05 m).
  SceneDescription scene = test::baseScene("shadow", DepthModel::Kinect360);
  scene.shapes.push_back(test::wall(2.4));
  scene.shapes.push_back(test::box(Eigen::Vector3d(0.0, 0.0, 1.2), Eigen::Vector3d(0.3, 0.3, 0.3)));
  const World world(scene);
  DepthSensorModel model = DepthSensorModel::kinect360();
  const PinholeCamera& cam = scene.truth.front.depth;
  const cv::Mat depth = DepthRenderer(model, cam, 0.0)  // noiseless: only the geometry
                            .render(world, Eigen::Isometry3d::Identity(), NoiseStream(1, 1, 0));
  const int v = cam.height / 2;
  // Box silhouette on the centre row: x = +-0.15 at z = 1.05.
  const double u_left = cam.cx - cam.fx * 0.15 / 1.05;
  const double u_right = cam.cx + cam.fx * 0.15 / 1.05;
  const double band = cam.fx * 0.075 * (1.0 / 1.05 - 1.0 / 2.4);
  int left_invalid = 0, left_total = 0, right_invalid = 0, right_total = 0;
  // Inside the band, 2 px clear of its ends (pixel sampling of the edges).
  for (int u = static_cast<int>(std::ceil(u_left - band + 2)); u <= static_cast<int>(u_left - 2);
       ++u) {
    ++left_total;
    left_invalid += depth.at<float>(v, u) <= 0.0f;
  }
  // The same width right of the box: lit by the emitter, valid.
  for (int u = static_cast<int>(u_right + 2); u <= static_cast<int>(u_right + band - 2); ++u) {
    ++right_total;
    right_invalid += depth.at<float>(v, u) <= 0.0f;
  }
  ASSERT_GT(left_total, 15);
  EXPECT_EQ(left_invalid, left_total);  // geometry alone: every band pixel is shadowed
  EXPECT_EQ(right_invalid, 0);
  // And the wall just beyond the band is valid again.
  EXPECT_GT(depth.at<float>(v, static_cast<int>(u_left - band - 3)), 2.3f);
}

// Flying pixels: pixels at a depth edge whose value lies between the two surfaces.
int pixelsBetween(const cv::Mat& depth, double near_z, double far_z) {
  int n = 0;
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const double z = depth.at<float>(v, u);
      n += z > near_z + 0.03 && z < far_z - 0.03;
    }
  return n;
}

TEST(FlyingPixels, KinectV2MixesDepthsAtEdgesAndTheOthersDoNot) {
  // Box front face at 1.05 m, wall at 2.4 m: no surface the camera sees lies between 1.35 and
  // 2.37 m.
  SceneDescription scene = test::baseScene("flying");
  scene.shapes.push_back(test::wall(2.4));
  scene.shapes.push_back(test::box(Eigen::Vector3d(0.0, 0.0, 1.2), Eigen::Vector3d(0.3, 0.3, 0.3)));
  const World world(scene);
  const PinholeCamera& cam = scene.truth.front.depth;
  const cv::Mat v2 = DepthRenderer(DepthSensorModel::kinectV2(), cam)
                         .render(world, Eigen::Isometry3d::Identity(), NoiseStream(1, 1, 0));
  const cv::Mat ideal = DepthRenderer(DepthSensorModel::ideal(), cam)
                            .render(world, Eigen::Isometry3d::Identity(), NoiseStream(1, 1, 0));
  // The silhouette is about 4 x 104 px long, with an edge pixel on either side of it: about 830
  // edge pixels, 40% of which fly, 85% of those by more than the 0.3 m margin: about 280. The
  // ideal sensor has none: the box's side faces are turned away from the camera.
  const int flying = pixelsBetween(v2, 1.35, 2.4);
  EXPECT_GT(flying, 150);
  EXPECT_LT(flying, 450);  // only at the edge, not anywhere else on the 217k pixels
  EXPECT_EQ(pixelsBetween(ideal, 1.35, 2.4), 0);
}

}  // namespace
}  // namespace air::sim
