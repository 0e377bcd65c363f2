// The depth cameras' systematic errors (resources/scenes/README.md, "Imperfections"; DepthErrors
// in sim/scene.hpp): each measured from rendered frames against the truth at its documented
// size, and gone when its key under `imperfections:` turns it off. Small cameras and few frames.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "geometry/errors.hpp"
#include "geometry/pose.hpp"
#include "sim/depth_renderer.hpp"
#include "sim/virtual_rig.hpp"
#include "sim/world.hpp"
#include "test_sensor_scenes.hpp"

namespace air::sim {
namespace {

using Flag = bool Imperfections::*;
constexpr Flag kDepthFlags[] = {
    &Imperfections::depth_wiggling,         &Imperfections::depth_pixel_offsets,
    &Imperfections::depth_albedo_bias,      &Imperfections::depth_multipath,
    &Imperfections::depth_correlated_noise, &Imperfections::depth_edge_fattening,
    &Imperfections::depth_warmup_drift};

/// The scene defaults with every depth error off except `only`, or with `only` off too.
Imperfections onlyDepthError(Flag only, bool on = true) {
  Imperfections imp;
  for (Flag f : kDepthFlags) imp.*f = false;
  imp.*only = on;
  return imp;
}

/// The model of `kind` with the errors `imp` leaves on (as the virtual rig builds it).
DepthSensorModel modelWith(DepthModel kind, const Imperfections& imp) {
  DepthSensorModel m = DepthSensorModel::forModel(kind);
  m.errors = imp.activeDepthErrors();
  return m;
}

/// A small camera looking along +z: fast to render, the centre of a Kinect's view.
PinholeCamera smallCamera(int width, int height, double f) {
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = f;
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  return c;
}

const NoiseStream kUnit(5, 1, DepthRenderer::kUnitFrame);

/// Mean of depth − z_true over the valid pixels of a facing wall at `distance`.
double meanError(const cv::Mat& depth, double distance) {
  const cv::Mat valid = depth > 0.0;
  return cv::mean(depth, valid)[0] - distance;
}

SceneDescription wallScene(double distance, DepthModel kind = DepthModel::KinectV2,
                           const std::string& material = "matte") {
  SceneDescription scene = test::baseScene("depth errors", kind);
  Material black;
  black.name = "black";
  black.albedo = Eigen::Vector3f(0.04f, 0.04f, 0.04f);  // a board's printed black
  scene.materials.push_back(black);
  Material white;
  white.name = "white";
  white.albedo = Eigen::Vector3f(0.85f, 0.85f, 0.85f);  // and its white
  scene.materials.push_back(white);
  scene.shapes.push_back(test::wall(distance, 0.0, 20.0, material));
  return scene;
}

// ------------------------------------------------------------------ time of flight

TEST(DepthErrors, KinectV2WigglingIsASineOfDepthOfTheDocumentedAmplitudeAndPeriod) {
  const DepthErrors documented;
  const PinholeCamera cam = smallCamera(64, 64, 365.0);
  const double period = documented.wiggling_period_m;
  // Eight facing walls over one period from 1.5 m; least squares of the mean errors on
  // a sin + b cos + c at the documented period.
  auto fit = [&](const Imperfections& imp) {
    const DepthSensorModel model = modelWith(DepthModel::KinectV2, imp);
    Eigen::Matrix<double, 8, 3> a;
    Eigen::Matrix<double, 8, 1> e;
    for (int k = 0; k < 8; ++k) {
      const double z = 1.5 + period * k / 8.0;
      const SceneDescription scene = wallScene(z);
      const World world(scene);
      const cv::Mat depth = DepthRenderer(model, cam, 1.0, kUnit)
                                .render(world, Eigen::Isometry3d::Identity(), NoiseStream(1, 1, k));
      a.row(k) << std::sin(2 * kPi * z / period), std::cos(2 * kPi * z / period), 1.0;
      e(k) = meanError(depth, z);
    }
    return Eigen::Vector3d(a.colPivHouseholderQr().solve(e));
  };
  const Eigen::Vector3d on = fit(onlyDepthError(&Imperfections::depth_wiggling));
  const double amplitude = std::hypot(on.x(), on.y());
  std::printf("wiggling: amplitude %.2f mm (documented %.2f), offset %.2f mm\n", amplitude * 1e3,
              documented.wiggling_mm, on.z() * 1e3);
  // 4096 pixels per wall: the mean of σ ≈ 1.6 mm noise is good to 0.03 mm, and the 1 mm steps
  // are dithered by that noise; 0.15 mm allows for both over eight walls.
  EXPECT_NEAR(amplitude, 1e-3 * documented.wiggling_mm, 1.5e-4);
  EXPECT_NEAR(on.z(), 0.0, 1.5e-4);  // a sine about the truth, nothing else
  const Eigen::Vector3d off = fit(onlyDepthError(&Imperfections::depth_wiggling, false));
  EXPECT_LT(std::hypot(off.x(), off.y()), 1.5e-4);

  // The unit's truth (what a perfect calibration finds) is the same sine: the renderer's own.
  const DepthCorrection truth =
      DepthRenderer(modelWith(DepthModel::KinectV2, onlyDepthError(&Imperfections::depth_wiggling)),
                    cam, 1.0, kUnit)
          .trueRangeBias();
  ASSERT_FALSE(truth.empty());
  EXPECT_DOUBLE_EQ(truth.period_m, period);
  for (int k = 0; k < 8; ++k) {
    const double z = 1.5 + period * k / 8.0;
    EXPECT_NEAR(truth.biasAt(z),
                on.x() * std::sin(2 * kPi * z / period) + on.y() * std::cos(2 * kPi * z / period),
                1.5e-4)
        << z;
  }
  EXPECT_TRUE(DepthRenderer(modelWith(DepthModel::KinectV2,
                                      onlyDepthError(&Imperfections::depth_wiggling, false)),
                            cam, 1.0, kUnit)
                  .trueRangeBias()
                  .empty());
}

TEST(DepthErrors, KinectV2PixelOffsetsAreAFixedPatternOfTheDocumentedSigma) {
  const DepthErrors documented;
  const PinholeCamera cam = smallCamera(96, 96, 365.0);
  const double z = 2.0;
  const SceneDescription scene = wallScene(z);
  const World world(scene);
  constexpr int kFrames = 24;
  // The temporal mean of each pixel over kFrames frames (two halves kept apart).
  auto means = [&](const Imperfections& imp, cv::Mat& first, cv::Mat& second) {
    const DepthRenderer renderer(modelWith(DepthModel::KinectV2, imp), cam, 1.0, kUnit);
    cv::Mat sum[2], count[2];
    for (int h = 0; h < 2; ++h) {
      sum[h] = cv::Mat::zeros(cam.height, cam.width, CV_64F);
      count[h] = cv::Mat::zeros(cam.height, cam.width, CV_64F);
    }
    for (int k = 0; k < kFrames; ++k) {
      const cv::Mat d = renderer.render(world, Eigen::Isometry3d::Identity(), NoiseStream(3, 1, k));
      cv::Mat d64, valid;
      d.convertTo(d64, CV_64F);
      cv::Mat(d > 0.0).convertTo(valid, CV_64F, 1.0 / 255.0);  // the rare dropouts left out
      sum[k % 2] += d64;
      count[k % 2] += valid;
    }
    cv::divide(sum[0], cv::max(count[0], 1.0), first);
    cv::divide(sum[1], cv::max(count[1], 1.0), second);
  };
  const DepthSensorModel model = DepthSensorModel::kinectV2();
  // What is left of the noise in a mean of n frames (the pixels near the centre: incidence < 8°).
  const double noise = model.axialSigma(z, 0.0);
  auto spread = [&](const cv::Mat& m) {
    cv::Scalar mean, stddev;
    cv::meanStdDev(m, mean, stddev);
    return stddev[0];
  };
  cv::Mat a, b;
  means(onlyDepthError(&Imperfections::depth_pixel_offsets), a, b);
  const cv::Mat all = 0.5 * (a + b);
  const double measured = std::sqrt(
      std::max(0.0, spread(all) * spread(all) - noise * noise / kFrames));  // the noise taken out
  // The pattern stays from frame to frame: the two halves' means correlate (expected
  // σ² / (σ² + noise² / 12) = 0.77 for 1 mm and 1.9 mm).
  cv::Mat da = a - cv::mean(a)[0], db = b - cv::mean(b)[0];
  const double correlation = da.dot(db) / std::sqrt(da.dot(da) * db.dot(db));
  std::printf("pixel offsets: sigma %.3f mm (documented %.2f), halves correlate %.2f\n",
              measured * 1e3, documented.pixel_offset_mm, correlation);
  // 9216 pixels give the σ to 1 %; the noise's share and the 1 mm steps (dithered) to a few %:
  // 15 %.
  EXPECT_NEAR(measured, 1e-3 * documented.pixel_offset_mm, 0.15e-3 * documented.pixel_offset_mm);
  EXPECT_GT(correlation, 0.6);
  // Off: the means spread only by the noise left in them.
  means(onlyDepthError(&Imperfections::depth_pixel_offsets, false), a, b);
  const cv::Mat none = 0.5 * (a + b);
  EXPECT_LT(spread(none) * spread(none) - noise * noise / kFrames, std::pow(0.3e-3, 2));
  // Another unit (seed) has another pattern.
  const DepthRenderer other(
      modelWith(DepthModel::KinectV2, onlyDepthError(&Imperfections::depth_pixel_offsets)), cam,
      0.0, NoiseStream(6, 1, DepthRenderer::kUnitFrame));
  const DepthRenderer same(
      modelWith(DepthModel::KinectV2, onlyDepthError(&Imperfections::depth_pixel_offsets)), cam,
      0.0, kUnit);
  cv::Mat o, s;
  other.render(world, Eigen::Isometry3d::Identity(), NoiseStream(1, 1, 0)).convertTo(o, CV_64F);
  same.render(world, Eigen::Isometry3d::Identity(), NoiseStream(1, 1, 0)).convertTo(s, CV_64F);
  o -= cv::mean(o)[0];
  s -= cv::mean(s)[0];
  EXPECT_LT(std::abs(o.dot(s)) / std::sqrt(o.dot(o) * s.dot(s)), 0.2);
}

TEST(DepthErrors, KinectV2ReadsDarkSurfacesFartherByTheDocumentedBias) {
  const DepthErrors documented;
  const PinholeCamera cam = smallCamera(64, 64, 365.0);
  const double z = 1.5;
  auto difference = [&](const Imperfections& imp) {
    const DepthSensorModel model = modelWith(DepthModel::KinectV2, imp);
    double err[2];
    int k = 0;
    for (const char* material : {"black", "white"}) {
      const SceneDescription scene = wallScene(z, DepthModel::KinectV2, material);
      const World world(scene);
      err[k] = meanError(DepthRenderer(model, cam, 1.0, kUnit)
                             .render(world, Eigen::Isometry3d::Identity(), NoiseStream(2, 1, k)),
                         z);
      ++k;
    }
    return err[0] - err[1];
  };
  const double on = difference(onlyDepthError(&Imperfections::depth_albedo_bias));
  const double expected = 1e-3 * documented.albedo_bias_mm * (0.85 - 0.04);  // 4.05 mm
  std::printf("albedo bias: black - white %.2f mm (documented %.2f mm)\n", on * 1e3,
              expected * 1e3);
  // Means of 4096 pixels with σ ≈ 1.5 mm: 0.03 mm each; the 1 mm steps dithered: 0.15 mm.
  EXPECT_NEAR(on, expected, 1.5e-4);
  EXPECT_NEAR(difference(onlyDepthError(&Imperfections::depth_albedo_bias, false)), 0.0, 1.5e-4);
}

TEST(DepthErrors, KinectV2MultipathPushesAConcaveCornerBack) {
  // A 90° corner 2 m ahead, its two walls at 45° to the optical axis (a room's corner).
  const DepthErrors documented;
  const PinholeCamera cam = smallCamera(160, 64, 365.0);
  SceneDescription scene = wallScene(2.0);
  scene.shapes.clear();
  for (double side : {-1.0, 1.0}) {
    Shape w = test::wall(0.0, side * kPi / 4.0, 2.02);
    w.size.y() = 4.0;
    w.world_from_object.translation() =
        Eigen::Vector3d(0.0, 0.0, 2.0) + Eigen::Vector3d(side * 0.707, 0.0, -0.707);
    scene.shapes.push_back(w);
  }
  const World world(scene);
  const cv::Mat clean = DepthRenderer(DepthSensorModel::ideal(), cam)
                            .render(world, Eigen::Isometry3d::Identity(), NoiseStream(1, 1, 0));
  // The documented bias at the corner's column: gain · (z − z̄), capped, z̄ the window's mean in
  // inverse depth (1 / mean(1 / z)).
  const int w = documented.multipath_window_px;
  const int uc = cam.width / 2, vc = cam.height / 2;
  const cv::Rect window(uc - w / 2, vc - w / 2, w, w);
  cv::Mat inverse;
  cv::divide(1.0, clean(window), inverse, CV_64F);
  const double concavity =
      static_cast<double>(clean.at<float>(vc, uc)) - 1.0 / cv::mean(inverse)[0];
  const double expected =
      std::min(1e-3 * documented.multipath_max_mm, documented.multipath_gain * concavity);
  auto corner = [&](const Imperfections& imp, double* flank) {
    const DepthRenderer renderer(modelWith(DepthModel::KinectV2, imp), cam, 1.0, kUnit);
    double sum = 0.0, flank_sum = 0.0;
    int n = 0, flank_n = 0;
    for (int k = 0; k < 4; ++k) {
      const cv::Mat d = renderer.render(world, Eigen::Isometry3d::Identity(), NoiseStream(4, 1, k));
      for (int v = vc - 16; v < vc + 16; ++v) {
        for (int u = uc - 1; u <= uc + 1; ++u) {  // the corner's columns
          if (d.at<float>(v, u) <= 0.0f) continue;
          sum += static_cast<double>(d.at<float>(v, u) - clean.at<float>(v, u));
          ++n;
        }
        for (int u : {4, 5, 6, cam.width - 7, cam.width - 6, cam.width - 5}) {  // flat walls
          if (d.at<float>(v, u) <= 0.0f) continue;
          flank_sum += static_cast<double>(d.at<float>(v, u) - clean.at<float>(v, u));
          ++flank_n;
        }
      }
    }
    *flank = flank_sum / flank_n;
    return sum / n;
  };
  double flank = 0.0;
  const double on = corner(onlyDepthError(&Imperfections::depth_multipath), &flank);
  std::printf("multipath: corner %.2f mm (documented %.2f mm), flat walls %.2f mm\n", on * 1e3,
              expected * 1e3, flank * 1e3);
  // The brief's size: a corner reads farther by millimetres to 1-2 cm (Fuchs 2010 and others).
  EXPECT_GT(expected, 0.003);
  // The renderer takes the window's mean on a 4-pixel grid and interpolates it: 20 %; the 384
  // samples' noise is 0.1 mm.
  EXPECT_NEAR(on, expected, 0.2 * expected);
  EXPECT_NEAR(flank, 0.0, 3e-4);  // a plane is not concave: no bias 30 px from the corner
  EXPECT_NEAR(corner(onlyDepthError(&Imperfections::depth_multipath, false), &flank), 0.0, 3e-4);
}

// ------------------------------------------------------------------ structured light

// Correlation of the depth errors of pixels `lag` columns apart, and their σ, on a facing wall.
struct NoiseFigures {
  double sigma = 0.0;
  double correlation = 0.0;
};

NoiseFigures slNoise(const Imperfections& imp, double z, int lag) {
  const PinholeCamera cam = smallCamera(160, 160, 580.0);
  const SceneDescription scene = wallScene(z, DepthModel::Kinect360);
  const World world(scene);
  const cv::Mat depth = DepthRenderer(modelWith(DepthModel::Kinect360, imp), cam, 1.0, kUnit)
                            .render(world, Eigen::Isometry3d::Identity(), NoiseStream(8, 3, 0));
  double s1 = 0.0, s2 = 0.0, sc = 0.0;
  int n = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u + lag < cam.width; ++u) {
      const double a = static_cast<double>(depth.at<float>(v, u)) - z;
      const double b = static_cast<double>(depth.at<float>(v, u + lag)) - z;
      if (depth.at<float>(v, u) <= 0.0f || depth.at<float>(v, u + lag) <= 0.0f) continue;
      s1 += a;
      s2 += a * a;
      sc += a * b;
      ++n;
    }
  const double mean = s1 / n;
  NoiseFigures f;
  f.sigma = std::sqrt(s2 / n - mean * mean);
  f.correlation = (sc / n - mean * mean) / (f.sigma * f.sigma);
  return f;
}

TEST(DepthErrors, Kinect360NoiseIsCorrelatedOverTheMatchingWindowWithItsSigmaKept) {
  const DepthErrors documented;
  const DepthSensorModel model = DepthSensorModel::kinect360();
  const double z = 0.8;  // where the disparity steps (1.8 mm) are small beside σ (1.5 mm)
  const Imperfections on = onlyDepthError(&Imperfections::depth_correlated_noise);
  const NoiseFigures near = slNoise(on, z, 1);
  const NoiseFigures far = slNoise(on, z, documented.correlation_window_px + 3);
  // A box of w x w white noise correlates (w − lag) / w at a lag of one pixel along a row: the
  // correlated share of the variance before quantization, times 8/9.
  const double sigma = model.axialSigma(z, 0.0);
  const double q = model.quantizationStep(z, 580.0);
  const double pre = sigma * sigma - q * q / 12.0;
  const double w = documented.correlation_window_px;
  const double expected = documented.correlated_fraction * (w - 1.0) / w * pre / (sigma * sigma);
  std::printf(
      "SL noise: sigma %.2f mm (model %.2f), lag-1 correlation %.2f (expected %.2f), "
      "beyond the window %.3f\n",
      near.sigma * 1e3, sigma * 1e3, near.correlation, expected, far.correlation);
  // The per-pixel σ is kept (as test_sensor_depth_noise's 15 %: 25k pixels, but blobs of 81).
  EXPECT_NEAR(near.sigma, sigma, 0.15 * sigma);
  // The quantization's rounding, correlated in part too, and ~300 blobs' sampling: 0.1.
  EXPECT_NEAR(near.correlation, expected, 0.1);
  EXPECT_NEAR(far.correlation, 0.0, 0.06);  // nothing beyond the window
  const NoiseFigures off =
      slNoise(onlyDepthError(&Imperfections::depth_correlated_noise, false), z, 1);
  EXPECT_NEAR(off.correlation, 0.0, 0.06);
  EXPECT_NEAR(off.sigma, sigma, 0.15 * sigma);
}

TEST(DepthErrors, Kinect360ForegroundGrowsIntoTheBackgroundAtEdges) {
  // A box's front face at 1.0 m before a wall at 2.0 m; noiseless, so the edge is exact. The
  // emitter sits to the camera's +x: the shadow is left of the box, so the right edge and the
  // top edge show the growth.
  const DepthErrors documented;
  const PinholeCamera cam = smallCamera(160, 160, 580.0);
  SceneDescription scene = wallScene(2.0, DepthModel::Kinect360);
  scene.shapes.push_back(
      test::box(Eigen::Vector3d(0.0, 0.0, 1.05), Eigen::Vector3d(0.1, 0.1, 0.1)));
  const World world(scene);
  auto grown = [&](const Imperfections& imp, bool rows) {
    const cv::Mat d = DepthRenderer(modelWith(DepthModel::Kinect360, imp), cam, 0.0, kUnit)
                          .render(world, Eigen::Isometry3d::Identity(), NoiseStream(1, 3, 0));
    std::vector<int> counts;
    for (int k = -10; k <= 10; k += 5) {
      int n = 0;
      for (int i = 0; i < cam.width; ++i) {
        // Along the centre row (the right half: away from the shadow) or the centre column.
        const int u = rows ? i : cam.width / 2 + k, v = rows ? cam.height / 2 + k : i;
        if (rows && u < cam.width / 2) continue;
        if (!rows && v > cam.height / 2) continue;  // the top half
        const float z = d.at<float>(v, u);
        n += z > 0.0f && z < 1.5f;
      }
      counts.push_back(n);
    }
    return counts;
  };
  const Imperfections on = onlyDepthError(&Imperfections::depth_edge_fattening);
  const Imperfections off = onlyDepthError(&Imperfections::depth_edge_fattening, false);
  for (bool rows : {true, false}) {
    const std::vector<int> a = grown(on, rows), b = grown(off, rows);
    for (std::size_t k = 0; k < a.size(); ++k) {
      SCOPED_TRACE(rows ? "rows" : "columns");
      ASSERT_GT(b[k], 10);  // the box is there
      // Exactly the documented pixels: the nearest depth over a window of that radius.
      EXPECT_EQ(a[k] - b[k], documented.edge_fattening_px);
    }
  }
}

// ------------------------------------------------------------------ both

TEST(DepthErrors, WarmUpDriftDecaysWithTheRigsTime) {
  const DepthErrors documented;
  for (DepthModel kind : {DepthModel::KinectV2, DepthModel::Kinect360}) {
    SCOPED_TRACE(toString(kind));
    const double z = 1.0;
    const double amplitude =
        1e-3 * (kind == DepthModel::KinectV2 ? documented.warmup_tof_mm : documented.warmup_sl_mm);
    SceneDescription scene = wallScene(z, kind);
    scene.truth.front.depth = smallCamera(96, 96, kind == DepthModel::KinectV2 ? 365.0 : 580.0);
    scene.imperfections = onlyDepthError(&Imperfections::depth_warmup_drift);
    scene.imperfections.factory_models = false;
    // Through the virtual rig: it passes its simulated time to the renderer.
    VirtualRig rig(scene, 3);
    rig.setColorEnabled(false, false);
    const double at_start = meanError(rig.front().grab()->depth, z);
    rig.advance(1200.0);
    const double later = meanError(rig.front().grab()->depth, z);
    const double expected_start =
        amplitude * std::exp(-documented.warmup_elapsed_s / documented.warmup_tau_s);
    const double expected_later =
        amplitude * std::exp(-(documented.warmup_elapsed_s + 1200.0) / documented.warmup_tau_s);
    std::printf("%s warm-up drift: %.2f mm at t = 0 (documented %.2f), %.2f mm at 20 min (%.2f)\n",
                toString(kind), at_start * 1e3, expected_start * 1e3, later * 1e3,
                expected_later * 1e3);
    // Means of 9216 pixels, σ ≈ 1.2-2 mm, steps of 1-3 mm dithered by it: 0.15 mm.
    EXPECT_NEAR(at_start, expected_start, 1.5e-4);
    EXPECT_NEAR(later, expected_later, 1.5e-4);
    scene.imperfections.depth_warmup_drift = false;
    VirtualRig cold(scene, 3);
    cold.setColorEnabled(false, false);
    EXPECT_NEAR(meanError(cold.front().grab()->depth, z), 0.0, 1.5e-4);
  }
}

// ------------------------------------------------------------------ keys

// On by default, every one of them: the wiggling (AIR's depth correction takes it out), the pixel
// offsets, the albedo bias, multipath, the structured light's correlated noise and its edge
// fattening (the head tracker's learned shape and silhouette margin withstand them) and the
// warm-up drift (resources/scenes/README.md, Imperfections).
TEST(DepthErrors, AreAsDocumentedInEveryShippedSceneAtTheDocumentedSizes) {
  setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
  const std::vector<std::string> scenes = shippedScenes();
  ASSERT_FALSE(scenes.empty());
  const DepthErrors documented;
  for (const std::string& name : scenes) {
    const SceneDescription s = loadScene(name);
    for (Flag f : kDepthFlags) EXPECT_TRUE(s.imperfections.*f) << name;
    EXPECT_EQ(s.imperfections.depth.wiggling_mm, documented.wiggling_mm) << name;
    EXPECT_EQ(s.imperfections.depth.warmup_elapsed_s, documented.warmup_elapsed_s) << name;
  }
  // The ideal model has none; the Kinect models carry the defaults.
  EXPECT_EQ(DepthSensorModel::ideal().errors.wiggling_mm, 0.0);
  EXPECT_EQ(DepthSensorModel::kinectV2().errors.pixel_offset_mm, documented.pixel_offset_mm);
  EXPECT_EQ(DepthSensorModel::kinect360().errors.edge_fattening_px, documented.edge_fattening_px);
}

TEST(DepthErrors, TheirKeysTurnThemOffAndSizeThem) {
  const std::string path = ::testing::TempDir() + "depth_errors.yaml";
  const auto write = [&](const char* text) { test::writeTextFile(path, text); };
  write(
      "name: t\nimperfections: {depth_wiggling: false, depth_pixel_offsets: false, "
      "depth_albedo_bias: false, depth_multipath: false, depth_correlated_noise: false, "
      "depth_edge_fattening: false, depth_warmup_drift: false, depth_errors: {wiggling_mm: 4, "
      "edge_fattening_px: 4, warmup_elapsed_s: 0}}\n");
  const SceneDescription s = loadScene(path);
  for (Flag f : kDepthFlags) EXPECT_FALSE(s.imperfections.*f);
  EXPECT_EQ(s.imperfections.depth.wiggling_mm, 4.0);
  EXPECT_EQ(s.imperfections.depth.edge_fattening_px, 4);
  EXPECT_EQ(s.imperfections.depth.warmup_elapsed_s, 0.0);
  const DepthErrors active = s.imperfections.activeDepthErrors();
  EXPECT_EQ(active.wiggling_mm, 0.0);
  EXPECT_EQ(active.pixel_offset_mm, 0.0);
  EXPECT_EQ(active.albedo_bias_mm, 0.0);
  EXPECT_EQ(active.multipath_gain, 0.0);
  EXPECT_EQ(active.correlated_fraction, 0.0);
  EXPECT_EQ(active.edge_fattening_px, 0);
  EXPECT_EQ(active.warmup_tof_mm, 0.0);
  EXPECT_EQ(active.warmup_sl_mm, 0.0);

  // Through the virtual rig: every depth key off gives the model without systematic errors,
  // pixel for pixel.
  SceneDescription scene = wallScene(1.8);
  scene.shapes.push_back(test::box(Eigen::Vector3d(0.1, 0.0, 1.2), Eigen::Vector3d(0.3, 0.3, 0.3)));
  scene.truth.front.depth = smallCamera(96, 80, 365.0);
  for (Flag f : kDepthFlags) scene.imperfections.*f = false;
  VirtualRig rig(scene, 9);
  rig.setColorEnabled(false, false);
  const cv::Mat got = rig.front().grab()->depth;
  const World world(scene);
  const cv::Mat want =
      DepthRenderer(DepthSensorModel::kinectV2().withoutSystematicErrors(), scene.truth.front.depth)
          .render(world, rig.trueWorldFromFront(), NoiseStream(9, 1, 0));
  EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0.0);

  for (const char* bad : {"name: t\nimperfections: {depth_wigling: false}\n",
                          "name: t\nimperfections: {depth_errors: {correlated_fraction: 1.5}}\n",
                          "name: t\nimperfections: {depth_errors: {wiggling: 2}}\n"}) {
    write(bad);
    try {
      loadScene(path);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find("imperfections."), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("line"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace air::sim
