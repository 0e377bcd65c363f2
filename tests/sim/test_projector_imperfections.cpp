// The virtual projector's imperfections (resources/scenes/README.md, "Imperfections"): lens
// distortion in every shipped scene (off by default for now), black level, inverse-square falloff
// and thin-lens defocus (on by default), each of its documented size (measured in rendered
// observer images against the truth) and gone when its `imperfections:` key turns it off.
//
// The observer camera sits at the projector's centre, looking along its axis: a camera there sees
// the projected image at one scale whatever the depth of the wall, so a wall square to the axis
// shows the projector's own pixels (4 observer pixels to one projector pixel below) at one depth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "geometry/errors.hpp"
#include "sim/color_renderer.hpp"
#include "sim/projector_light.hpp"
#include "sim/virtual_rig.hpp"
#include "sim/world.hpp"
#include "test_sensor_scenes.hpp"

namespace fs = std::filesystem;

namespace air::sim {
namespace {

// The projector pixel the observer looks at (mid-image, off the lens-shifted principal point).
const Eigen::Vector2d kTarget(640.0, 400.0);

Eigen::Isometry3d worldFromProjector(const RigCalibration& truth) {
  return truth.motors.worldFromFront(0.0, 0.0) * truth.front_from_projector;
}

/// A plane square to the projector's axis at depth z (projector frame), its front to the projector.
Shape wallAtDepth(const RigCalibration& truth, double z) {
  Shape w = test::wall(0.0);
  w.world_from_object = worldFromProjector(truth) * Eigen::Translation3d(0.0, 0.0, z);
  return w;
}

/// An ideal camera at the projector's centre, `scale` observer pixels per ideal projector pixel,
/// whose centre pixel (w/2, h/2) looks along the projector ray through kTarget.
PinholeCamera observerAtProjector(const RigCalibration& truth, int width, int height,
                                  double scale) {
  const Eigen::Vector3d r = truth.projector.rayThrough(kTarget);
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = scale * truth.projector.fx;
  c.cx = 0.5 * width - c.fx * r.x() / r.z();
  c.cy = 0.5 * height - c.fy * r.y() / r.z();
  return c;
}

double linearOf(std::uint8_t g) {
  return std::pow(g / 255.0, 2.2);  // the observer's encoding, ColorRenderOptions::camera_gamma
}

cv::Mat uniform(const RigCalibration& truth, int level) {
  return cv::Mat(truth.projector.height, truth.projector.width, CV_8UC3, cv::Scalar::all(level));
}

struct DarkRoom {
  SceneDescription scene;
  double z = 2.0;  // depth of the wall along the projector's axis
};

DarkRoom darkRoom(double z) {
  DarkRoom s{test::baseScene("projector imperfections"), z};
  s.scene.ambient = 0.0;  // only the projector lights the wall
  s.scene.projector.blur_px = 0.6;
  s.scene.front_sensor.noise_scale = 0.0;
  s.scene.shapes.push_back(wallAtDepth(s.scene.truth, z));
  return s;
}

/// What an ideal observer at the projector's centre sees of `scene` while it shows `shown`: the
/// virtual rig's own renderer and light (VirtualRig::renderObserver), without building the rig's
/// cameras (their ray tables cost more than these small renders).
cv::Mat renderAtProjector(const SceneDescription& scene, const cv::Mat& shown,
                          const PinholeCamera& observer) {
  const World world(scene);
  ProjectorLight light(scene.truth.projector, projectorLightConfig(scene));
  light.setPose(worldFromProjector(scene.truth));
  light.setImage(shown);
  ColorRenderOptions options;
  options.ambient = scene.ambient;
  options.near_clip = 0.2f;
  return ColorRenderer(observer).render(world, worldFromProjector(scene.truth), &light, options,
                                        nullptr);
}

/// Linear radiance at the centre pixel of a small observer at the projector.
double centreRadiance(const SceneDescription& scene, const cv::Mat& shown) {
  const PinholeCamera obs = observerAtProjector(scene.truth, 16, 16, 1.0);
  return linearOf(renderAtProjector(scene, shown, obs).at<cv::Vec3b>(8, 8)[1]);
}

/// The same through the virtual rig's observer.
double centreRadiance(VirtualRig& rig, const cv::Mat& shown) {
  const RigCalibration& truth = rig.truth();
  rig.setObserver(worldFromProjector(truth), observerAtProjector(truth, 16, 16, 1.0));
  rig.projector().show(shown, rig.now());
  return linearOf(rig.renderObserver().at<cv::Vec3b>(8, 8)[1]);
}

/// Distance from the projector's centre to the wall point seen at the centre pixel, and the
/// cosine there (the wall is square to the axis).
void centreGeometry(const RigCalibration& truth, double z, double* distance, double* cosine) {
  const Eigen::Vector3d r = truth.projector.rayThrough(kTarget);
  *distance = z * r.norm() / r.z();
  *cosine = r.z() / r.norm();
}

// Every shipped scene's rig has its projector's lens distortion, of the documented size, on by
// default since session 21 (resources/scenes/README.md); the key off clears it.
TEST(ProjectorImperfections, EveryShippedSceneHasProjectorLensDistortion) {
  setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
  int scenes = 0;
  for (const auto& entry :
       fs::directory_iterator(fs::path(AIR_RESOURCE_DIR_FOR_TESTS) / "scenes")) {
    if (entry.path().extension() != ".yaml") continue;
    ++scenes;
    SCOPED_TRACE(entry.path().filename().string());
    const SceneDescription plain = loadScene(entry.path().string());
    // The documented defaults: every projector imperfection on (since session 21 the lens too);
    // the key off clears the lens at load, lens_mismatch's thin prism with it.
    EXPECT_TRUE(plain.imperfections.projector_distortion);
    EXPECT_TRUE(plain.imperfections.projector_black_level);
    EXPECT_TRUE(plain.imperfections.projector_falloff);
    EXPECT_TRUE(plain.imperfections.projector_defocus);
    const SceneDescription off =
        test::loadWithImperfections(entry.path().string(), "projector_distortion: false");
    EXPECT_TRUE(off.truth.projector.dist.empty());
    const PinholeCamera& p = plain.truth.projector;
    ASSERT_GE(p.dist.size(), 2u);
    // The README's size: pico/DLP projection lenses, |k1| 0.01-0.05, a smaller k2.
    EXPECT_GE(std::abs(p.dist[0]), 0.01);
    EXPECT_LE(std::abs(p.dist[0]), 0.05);
    EXPECT_GT(std::abs(p.dist[1]), 0.0);
    EXPECT_LT(std::abs(p.dist[1]), std::abs(p.dist[0]));
    // The corner of the image is displaced by pixels (it matters for calibration), not tens.
    const Eigen::Vector2d corner(0.0, 0.0);
    const Eigen::Vector3d ray = p.rayThrough(corner);
    PinholeCamera ideal = p;
    ideal.dist.clear();
    const double shift = (ideal.project(ray) - corner).norm();
    EXPECT_GT(shift, 2.0);
    EXPECT_LT(shift, 20.0);
  }
  EXPECT_GE(scenes, 10);
}

TEST(ProjectorImperfections, ABlackImageEmitsTheBlackLevel) {
  DarkRoom s = darkRoom(2.0);
  s.scene.projector.brightness = 800.0;  // so black_level x white is mid-grey in 8 bits
  const ProjectorConfig& c = s.scene.projector;
  ASSERT_DOUBLE_EQ(c.black_level, 0.001);  // the README's default: 1000:1 full on/off
  double distance = 0, cosine = 0;
  centreGeometry(s.scene.truth, s.z, &distance, &cosine);
  const double falloff = std::pow(c.falloff_reference_m / distance, 2.0);
  {
    VirtualRig rig(s.scene, 1);
    const double got = centreRadiance(rig, uniform(rig.truth(), 0));
    const double want = 0.8 * c.brightness * c.black_level * cosine * falloff;
    std::printf("black image: radiance %.4f, expected %.4f\n", got, want);
    // 8-bit rounding and the encoding table's step: within a grey level at ~grey 200, where one
    // level is 2.2 / 200 = 1.1 % of the linear value.
    EXPECT_NEAR(got, want, 0.02 * want);
  }
  s.scene.imperfections.projector_black_level = false;
  VirtualRig rig(s.scene, 1);
  EXPECT_EQ(centreRadiance(rig, uniform(rig.truth(), 0)), 0.0);
}

TEST(ProjectorImperfections, ProjectorLightIsDarkOnlyWhenItShowsNothing) {
  const SceneDescription scene = test::baseScene("dark");
  const cv::Mat black = uniform(scene.truth, 0);
  ProjectorLight light(scene.truth.projector, projectorLightConfig(scene));
  EXPECT_TRUE(light.dark());  // before the first image: nothing shown
  light.setImage(black);
  EXPECT_FALSE(light.dark());  // on, showing black: the black level lights the scene
  ProjectorConfig clean = scene.projector;
  clean.black_level = 0.0;
  ProjectorLight off(scene.truth.projector, clean);
  off.setImage(black);
  EXPECT_TRUE(off.dark());  // renderers skip it
}

TEST(ProjectorImperfections, IrradianceFallsOffWithTheInverseSquareOfTheDistance) {
  const double near_z = 1.0, far_z = 3.0;
  std::vector<double> got, geometric;
  for (bool on : {true, false}) {
    for (double z : {near_z, far_z}) {
      DarkRoom s = darkRoom(z);
      s.scene.projector.brightness = 0.2;  // white at 1 m (4x the 2 m reference) stays below 1
      s.scene.imperfections.projector_falloff = on;
      const double e = centreRadiance(s.scene, uniform(s.scene.truth, 255));
      double distance = 0, cosine = 0;
      centreGeometry(s.scene.truth, z, &distance, &cosine);
      const double ref = s.scene.projector.falloff_reference_m;
      const double want =
          0.8 * s.scene.projector.brightness * cosine * (on ? std::pow(ref / distance, 2.0) : 1.0);
      std::printf(
          "falloff %s, wall at %.1f m (%.3f m from the projector): radiance %.4f, "
          "expected %.4f\n",
          on ? "on" : "off", z, distance, e, want);
      // Within a grey level (3 % of the linear value at grey ~80, 1 % at ~200).
      EXPECT_NEAR(e, want, 0.03 * want);
      got.push_back(e);
      geometric.push_back(distance);
    }
  }
  // On: the ratio between the two walls is the inverse square of their distances; off: 1 (the
  // wall is square to the axis, so the cosine is the same at both).
  const double ratio = got[0] / got[1];
  const double inverse_square = std::pow(geometric[1] / geometric[0], 2.0);
  std::printf("near/far: %.3f with falloff (inverse square %.3f), %.3f without\n", ratio,
              inverse_square, got[2] / got[3]);
  EXPECT_NEAR(ratio, inverse_square, 0.04 * inverse_square);  // the two 2 % bounds above
  EXPECT_NEAR(got[2] / got[3], 1.0, 0.04);
}

/// Gaussian sigma (in projector pixels) of a projected vertical edge (white left of column 640,
/// black from it) seen at 4 observer pixels per projector pixel: the standard deviation of the
/// line spread function, the derivative of the edge's profile in linear light.
double edgeSigma(const SceneDescription& scene) {
  const RigCalibration& truth = scene.truth;
  const double scale = 4.0;
  const int width = 160, height = 9;
  const PinholeCamera obs = observerAtProjector(truth, width, height, scale);
  cv::Mat edge = uniform(truth, 0);
  edge.colRange(0, 640).setTo(cv::Scalar::all(255));
  const cv::Mat seen = renderAtProjector(scene, edge, obs);
  // Profile: the mean of the rows, linear light, normalised from the black to the white plateau.
  std::vector<double> profile(static_cast<std::size_t>(width), 0.0);
  for (std::size_t u = 0; u < profile.size(); ++u) {
    for (int v = 0; v < height; ++v)
      profile[u] += linearOf(seen.at<cv::Vec3b>(v, static_cast<int>(u))[1]);
    profile[u] /= height;
  }
  const double white = profile.front(), black = profile.back();
  double sum = 0, su = 0, suu = 0;
  for (std::size_t u = 0; u + 1 < profile.size(); ++u) {
    const double w = (profile[u] - profile[u + 1]) / (white - black);
    const double x = static_cast<double>(u) + 0.5;
    sum += w;
    su += w * x;
    suu += w * x * x;
  }
  const double mean = su / sum;
  const double variance = suu / sum - mean * mean;  // observer pixels^2
  // The local scale of observer pixels per projector pixel along u: the projector's lens
  // distortion stretches its pixels a little (measured through the truth).
  const Eigen::Vector2d a = truth.projector.project(obs.rayThrough(Eigen::Vector2d(mean - 20, 4)));
  const Eigen::Vector2d b = truth.projector.project(obs.rayThrough(Eigen::Vector2d(mean + 20, 4)));
  const double local = 40.0 / (b - a).norm();
  // The bilinear sample of the light image: across an edge its slope is the light image's
  // discrete line spread held over each pixel, a box of one pixel (variance 1/12 px^2).
  return std::sqrt(std::max(0.0, variance / (local * local) - 1.0 / 12.0));
}

TEST(ProjectorImperfections, BlurGrowsOffTheFocusDistanceAsAThinLensSays) {
  // Falloff off: the edge needs white below 1 at 1 m as at 4 m (clean data for the profile).
  for (double z : {1.0, 2.0, 4.0}) {
    DarkRoom s = darkRoom(z);
    s.scene.projector.brightness = 0.8;
    s.scene.imperfections.projector_falloff = false;
    s.scene.imperfections.projector_black_level = false;
    const ProjectorConfig& c = s.scene.projector;
    // The README's formula: sigma^2 = blur_px^2 + (aperture fx |1/z - 1/focus| / 4)^2.
    const double defocus = 1e-3 * c.aperture_mm * s.scene.truth.projector.fx *
                           std::abs(1.0 / z - 1.0 / c.focus_distance_m) / 4.0;
    const double want = std::hypot(c.blur_px, defocus);
    ProjectorLight light(s.scene.truth.projector, projectorLightConfig(s.scene));
    EXPECT_NEAR(light.blurSigmaAt(z), want, 1e-6);  // float members
    const double got = edgeSigma(s.scene);
    s.scene.imperfections.projector_defocus = false;
    const double off = edgeSigma(s.scene);
    std::printf(
        "wall at %.0f m: edge sigma %.3f px (formula %.3f), defocus off %.3f (blur_px %.2f)\n", z,
        got, want, off, c.blur_px);
    // 8-bit rounding of the profile's tails and the mixture of two pre-blurred levels (exact in
    // variance, a Gaussian only approximately): within 8 %.
    EXPECT_NEAR(got, want, 0.08 * want) << "z " << z;
    EXPECT_NEAR(off, c.blur_px, 0.08 * c.blur_px) << "z " << z;
  }
}

TEST(ProjectorImperfections, SceneKeysTurnThemOffAndSizeThem) {
  const std::string path = ::testing::TempDir() + "projector_imperfect.yaml";
  const auto write = [&](const char* text) { test::writeTextFile(path, text); };
  write(
      "name: t\n"
      "rig: {projector: {dist: [-0.03, 0.015, 0, 0]}}\n"
      "projector_light: {black_level: 0.002, falloff_reference_m: 1.5, focus_distance_m: 1.2, "
      "aperture_mm: 4}\n"
      "imperfections: {projector_distortion: false, projector_black_level: false, "
      "projector_falloff: false, projector_defocus: false}\n");
  const SceneDescription s = loadScene(path);
  EXPECT_TRUE(s.truth.projector.dist.empty());
  EXPECT_FALSE(s.imperfections.projector_distortion);
  EXPECT_DOUBLE_EQ(s.projector.black_level, 0.002);
  EXPECT_DOUBLE_EQ(s.projector.falloff_reference_m, 1.5);
  EXPECT_DOUBLE_EQ(s.projector.focus_distance_m, 1.2);
  EXPECT_DOUBLE_EQ(s.projector.aperture_mm, 4.0);
  EXPECT_FALSE(s.imperfections.projector_black_level);
  EXPECT_FALSE(s.imperfections.projector_falloff);
  EXPECT_FALSE(s.imperfections.projector_defocus);
  const ProjectorConfig c = projectorLightConfig(s);
  EXPECT_EQ(c.black_level, 0.0);
  EXPECT_EQ(c.falloff_reference_m, 0.0);
  EXPECT_EQ(c.aperture_mm, 0.0);
  ProjectorLight light(s.truth.projector, c);
  EXPECT_EQ(light.blurLevels(), 1u);  // no defocus stack: one pre-blurred image, as before

  write("name: t\nprojector_light: {black_level: 1.0}\n");
  try {
    loadScene(path);
    FAIL() << "a black level of white was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("projector_light.black_level"), std::string::npos)
        << e.what();
  }
  write("name: t\nimperfections: {projector_defocused: false}\n");
  try {
    loadScene(path);
    FAIL() << "a misspelt imperfection key was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("imperfections.projector_defocused"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace air::sim
