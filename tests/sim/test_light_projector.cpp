// Light transport of the virtual rig: where a projector pixel lands in a camera image, its
// brightness (gamma, brightness, black level, Lambert cosine, inverse-square falloff) and its
// shadows. The projector's imperfections each: test_projector_imperfections.cpp.
// Checks design.md §6 "the image it shows lights the scene (with shadows); color cameras see
// albedo x (ambient + projector light)", and sensors.md "Projectors" (lens shift, gamma, blur):
// the test projector has cy = 0.95 x height and lens distortion, the camera Kinect v2-like
// distortion, so a correct answer needs every model right.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "sim/virtual_rig.hpp"
#include "sim/world.hpp"
#include "test_sensor_scenes.hpp"

namespace air::sim {
namespace {

// Where the ray from the centre of projector pixel `px` meets the plane z = `wall_z` (world).
Eigen::Vector3d projectorRayOnWall(const RigCalibration& truth, const Eigen::Vector2d& px,
                                   double wall_z) {
  const Eigen::Isometry3d world_from_projector =
      truth.motors.worldFromFront(0.0, 0.0) * truth.front_from_projector;
  const Eigen::Vector3d origin = world_from_projector.translation();
  const Eigen::Vector3d dir = world_from_projector.linear() * truth.projector.rayThrough(px);
  return origin + dir * ((wall_z - origin.z()) / dir.z());
}

double linear(std::uint8_t v) {
  return std::pow(v / 255.0, 2.2);
}

TEST(ProjectorLight, SinglePixelsLandWhereTheGeometrySays) {
  const double wall_z = 2.0;
  SceneDescription scene = test::baseScene("pixels");
  scene.shapes.push_back(test::wall(wall_z));
  scene.ambient = 0.02;  // dark room: the dots stand out
  scene.projector.brightness = 3.0;
  scene.projector.blur_px = 1.0;
  scene.front_sensor.noise_scale = 0.0;  // no camera noise: this checks geometry only
  VirtualRig rig(scene, 5);
  const RigCalibration& truth = rig.truth();

  const std::vector<Eigen::Vector2d> dots = {{640, 400},  {200, 150}, {1100, 700}, {300, 650},
                                             {1000, 100}, {40, 30},   {1250, 780}};
  cv::Mat image(truth.projector.height, truth.projector.width, CV_8UC3, cv::Scalar::all(0));
  for (const auto& d : dots)
    image.at<cv::Vec3b>(static_cast<int>(d.y()), static_cast<int>(d.x())) =
        cv::Vec3b(255, 255, 255);
  rig.projector().show(image, rig.now());
  const RgbdFrame frame = *rig.front().grab();
  ASSERT_EQ(frame.color.size(), truth.front.color.size());

  const Eigen::Isometry3d color_from_world =
      truth.front.color_from_depth * truth.motors.worldFromFront(0.0, 0.0).inverse();
  for (const auto& d : dots) {
    const Eigen::Vector3d p = projectorRayOnWall(truth, d, wall_z);
    const Eigen::Vector2d expected = truth.front.color.project(color_from_world * p);
    // Centroid of the dot above the ambient background, in linear light, over a 15 x 15 window
    // (the dot's sigma is about 0.6 camera pixels: a 1-pixel blur and the bilinear tent of one
    // projector pixel, 0.55 camera pixels wide here).
    const int r = 7;
    const int cu = static_cast<int>(std::lround(expected.x()));
    const int cv0 = static_cast<int>(std::lround(expected.y()));
    ASSERT_TRUE(cu - r >= 0 && cv0 - r >= 0 && cu + r < frame.color.cols &&
                cv0 + r < frame.color.rows);
    std::vector<double> border;
    for (int k = -r; k <= r; ++k) {
      border.push_back(linear(frame.color.at<cv::Vec3b>(cv0 - r, cu + k)[1]));
      border.push_back(linear(frame.color.at<cv::Vec3b>(cv0 + r, cu + k)[1]));
    }
    std::nth_element(border.begin(), border.begin() + static_cast<long>(border.size() / 2),
                     border.end());
    const double background = border[border.size() / 2];
    double sum = 0.0, su = 0.0, sv = 0.0, peak = 0.0;
    for (int v = cv0 - r; v <= cv0 + r; ++v)
      for (int u = cu - r; u <= cu + r; ++u) {
        const double w = std::max(0.0, linear(frame.color.at<cv::Vec3b>(v, u)[1]) - background);
        sum += w;
        su += w * u;
        sv += w * v;
        peak = std::max(peak, w);
      }
    ASSERT_GT(peak, 0.05) << "no dot near " << expected.transpose();
    const Eigen::Vector2d centroid(su / sum, sv / sum);
    std::printf(
        "projector pixel (%4.0f, %4.0f): expected (%8.3f, %8.3f), centroid (%8.3f, %8.3f)\n", d.x(),
        d.y(), expected.x(), expected.y(), centroid.x(), centroid.y());
    // The brief's 0.5 px. What remains is the camera's point sampling of a dot of sigma 0.6 px
    // and 8-bit rounding of its tails: well under 0.2 px.
    EXPECT_LT((centroid - expected).norm(), 0.5) << "projector pixel " << d.transpose();
  }
}

TEST(ProjectorLight, ShadowsAndBrightnessSeenByTheObserver) {
  // A box on the projector's central ray halfway to the wall. The observer, 1 m to the side, sees
  // the whole shadow on the wall beside the box.
  const double wall_z = 2.5;
  SceneDescription scene = test::baseScene("shadow");
  scene.shapes.push_back(test::wall(wall_z));
  const Eigen::Vector3d box_centre(0.01, -0.12, 1.25);
  const Eigen::Vector3d box_size(0.3, 0.3, 0.3);
  scene.shapes.push_back(test::box(box_centre, box_size));
  scene.ambient = 0.2;
  scene.projector.brightness = 1.0;
  VirtualRig rig(scene, 5);
  const RigCalibration& truth = rig.truth();
  PinholeCamera observer = PinholeCamera::fromFov(800, 600, 60.0);
  const Eigen::Isometry3d world_from_eye =
      lookAt(Eigen::Vector3d(1.0, -0.12, 0.0), Eigen::Vector3d(0.0, -0.12, wall_z));
  rig.setObserver(world_from_eye, observer);
  const cv::Mat white(truth.projector.height, truth.projector.width, CV_8UC3, cv::Scalar::all(255));
  rig.projector().show(white, rig.now());
  const cv::Mat seen = rig.renderObserver();
  ASSERT_EQ(seen.size(), observer.size());

  const Eigen::Isometry3d world_from_projector = truth.front_from_projector;  // pan = tilt = 0
  const Eigen::Vector3d projector_centre = world_from_projector.translation();
  const Eigen::Vector3d lo = box_centre - box_size / 2, hi = box_centre + box_size / 2;
  auto segmentHitsBox = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    double t0 = 0.0, t1 = 1.0;  // slab test on the segment a -> b
    for (int k = 0; k < 3; ++k) {
      const double d = b[k] - a[k];
      if (std::abs(d) < 1e-12) {
        if (a[k] < lo[k] || a[k] > hi[k]) return false;
        continue;
      }
      double ta = (lo[k] - a[k]) / d, tb = (hi[k] - a[k]) / d;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return false;
    }
    return true;
  };
  // Ground truth per observer pixel: 1 = lit wall, 2 = shadowed wall, 0 = neither (box, outside
  // the projector's image, or near its border where the focus blur softens the edge).
  cv::Mat lit(seen.size(), CV_8U, cv::Scalar(0)), shadow(seen.size(), CV_8U, cv::Scalar(0));
  cv::Mat expected_lit(seen.size(), CV_64F, cv::Scalar(0));
  const Eigen::Vector3d eye = world_from_eye.translation();
  for (int v = 0; v < seen.rows; ++v)
    for (int u = 0; u < seen.cols; ++u) {
      const Eigen::Vector3d dir =
          world_from_eye.linear() * observer.rayThrough(Eigen::Vector2d(u, v));
      if (dir.z() <= 0) continue;
      const Eigen::Vector3d p = eye + dir * ((wall_z - eye.z()) / dir.z());
      if (segmentHitsBox(eye, p)) continue;  // the observer sees the box here
      const Eigen::Vector3d q = world_from_projector.inverse() * p;
      const Eigen::Vector2d px = truth.projector.project(q);
      if (px.x() < 5 || px.y() < 5 || px.x() > truth.projector.width - 6 ||
          px.y() > truth.projector.height - 6)
        continue;
      if (segmentHitsBox(p, projector_centre)) {
        shadow.at<std::uint8_t>(v, u) = 1;
      } else {
        lit.at<std::uint8_t>(v, u) = 1;
        const Eigen::Vector3d to_projector = (projector_centre - p).normalized();
        const double cosine = to_projector.dot(Eigen::Vector3d(0, 0, -1));
        // White: the black level does not change it; the inverse square does (README,
        // "Imperfections": normalised at falloff_reference_m).
        const double falloff =
            std::pow(scene.projector.falloff_reference_m / (projector_centre - p).norm(), 2.0);
        expected_lit.at<double>(v, u) =
            0.8 * (scene.ambient + scene.projector.brightness * cosine * falloff);
      }
    }
  // Two pixels clear of every class boundary (pixel sampling of the edges).
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5));
  cv::erode(lit, lit, kernel);
  cv::erode(shadow, shadow, kernel);
  ASSERT_GT(cv::countNonZero(shadow), 5000);  // the 0.6 m shadow covers ~100 x 100 pixels
  ASSERT_GT(cv::countNonZero(lit), 50000);

  const double shadow_value = 255.0 * std::pow(0.8 * scene.ambient, 1.0 / 2.2);
  int shadow_wrong = 0, lit_wrong = 0, shadow_n = 0, lit_n = 0;
  double worst_lit_error = 0.0;
  for (int v = 0; v < seen.rows; ++v)
    for (int u = 0; u < seen.cols; ++u) {
      const double g = seen.at<cv::Vec3b>(v, u)[1];
      if (shadow.at<std::uint8_t>(v, u)) {
        ++shadow_n;
        shadow_wrong += std::abs(g - shadow_value) > 1.5;  // ambient only: to the grey level
      } else if (lit.at<std::uint8_t>(v, u)) {
        ++lit_n;
        const double want =
            255.0 * std::pow(std::min(1.0, expected_lit.at<double>(v, u)), 1.0 / 2.2);
        worst_lit_error = std::max(worst_lit_error, std::abs(g - want));
        lit_wrong += std::abs(g - want) > 1.5;
      }
    }
  std::printf("shadow pixels %d (%d wrong), lit pixels %d (%d wrong, worst %.2f grey levels)\n",
              shadow_n, shadow_wrong, lit_n, lit_wrong, worst_lit_error);
  // The ideal observer has no noise: every pixel within rounding (0.5) plus the encoding table's
  // step (under 0.5 grey levels at these values) of albedo x (ambient + brightness x cos x
  // falloff).
  EXPECT_EQ(shadow_wrong, 0);
  EXPECT_EQ(lit_wrong, 0);
}

TEST(ProjectorLight, GreyLevelFollowsProjectorGammaAndBrightness) {
  // Uniform grey images: irradiance = brightness (black + (1 - black) (level/255)^gamma) cos
  // (reference / distance)^2 (black level and falloff: README, "Imperfections"), seen by the
  // observer on the optical axis of the camera (noiseless, ideal).
  const double wall_z = 2.0;
  SceneDescription scene = test::baseScene("grey");
  scene.shapes.push_back(test::wall(wall_z));
  scene.ambient = 0.1;
  scene.projector.brightness = 1.5;
  scene.projector.gamma = 2.4;
  VirtualRig rig(scene, 5);
  const RigCalibration& truth = rig.truth();
  const PinholeCamera observer = PinholeCamera::fromFov(64, 48, 20.0);
  rig.setObserver(Eigen::Isometry3d::Identity(), observer);
  for (int level : {0, 64, 128, 200}) {
    rig.projector().show(
        cv::Mat(truth.projector.height, truth.projector.width, CV_8UC3, cv::Scalar::all(level)),
        rig.now());
    const cv::Mat seen = rig.renderObserver();
    const Eigen::Vector3d p(0, 0, wall_z);
    const Eigen::Vector3d to_projector = truth.front_from_projector.translation() - p;
    const ProjectorConfig& c = scene.projector;
    const double emitted = c.black_level + (1.0 - c.black_level) * std::pow(level / 255.0, c.gamma);
    const double e = c.brightness * emitted *
                     to_projector.normalized().dot(Eigen::Vector3d(0, 0, -1)) *
                     std::pow(c.falloff_reference_m / to_projector.norm(), 2.0);
    const double want = 255.0 * std::pow(0.8 * (scene.ambient + e), 1.0 / 2.2);
    const double got = seen.at<cv::Vec3b>(24, 32)[0];
    EXPECT_NEAR(got, want, 1.0) << "projector level " << level;  // 8-bit rounding + table step
  }
}

}  // namespace
}  // namespace air::sim
