// The colour cameras' image formation (sim/color_imaging.hpp; resources/scenes/README.md,
// "Imperfections", `color_imaging`): each stage present and of its documented size, measured on
// the frames it makes, and the scene key that turns it off.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "geometry/pose.hpp"
#include "sim/color_imaging.hpp"
#include "sim/virtual_rig.hpp"

namespace air::sim {
namespace {

constexpr double kLinearGamma = 1.0;  // encoded value = 255 x light: sizes read off directly

PinholeCamera smallCamera() {
  return PinholeCamera::fromFov(320, 240, 60.0);
}

/// Only the stage under test on: everything else off.
ColorImagingConfig bare() {
  ColorImagingConfig c;
  c.read_noise = 0.0;
  c.vignetting = 0.0;
  c.aperture_mm = 0.0;
  c.exposure_s = 0.0;
  c.jpeg_quality = 0;
  c.bayer = false;
  return c;
}

cv::Mat uniform(const PinholeCamera& cam, float light) {
  return cv::Mat(cam.height, cam.width, CV_32FC3, cv::Scalar::all(light));
}

cv::Mat distanceMap(const PinholeCamera& cam, float metres) {
  return cv::Mat(cam.height, cam.width, CV_32FC1, cv::Scalar(metres));
}

cv::Mat form(const cv::Mat& radiance, const cv::Mat& distance, const PinholeCamera& cam,
             const ColorImagingConfig& c, double noise_scale,
             const Eigen::Vector2d& streak = Eigen::Vector2d::Zero(), std::uint64_t frame = 0) {
  return formColorImage(radiance, distance, cam, c, kLinearGamma, noise_scale, streak,
                        NoiseStream(7, 2, frame));
}

/// Mean and standard deviation of one channel (grey levels) over a region.
cv::Scalar meanStd(const cv::Mat& bgr, const cv::Rect& r, int channel, double* stddev) {
  std::vector<cv::Mat> planes;
  cv::split(bgr(r), planes);
  cv::Scalar mean;
  cv::Scalar sd;
  cv::meanStdDev(planes[static_cast<std::size_t>(channel)], mean, sd);
  if (stddev != nullptr) *stddev = sd[0];
  return mean;
}

TEST(ColorImaging, ShotAndReadNoiseFollowTheSqrtOfTheSignal) {
  const PinholeCamera cam = smallCamera();
  ColorImagingConfig c = bare();
  c.read_noise = 6.0;
  const cv::Rect all(0, 0, cam.width, cam.height);
  for (const float light : {0.1f, 0.5f}) {
    SCOPED_TRACE(light);
    double sd = 0.0;
    const cv::Mat img = form(uniform(cam, light), distanceMap(cam, 1.5f), cam, c, 1.0);
    const double mean = meanStd(img, all, 1, &sd)[0];
    // Expected: 255 sqrt(e + r^2) / full_well with e = light x full_well, plus the rounding's
    // 1/12 level^2. 76800 pixels estimate a standard deviation to 0.3 %; the Gaussian table's
    // 12-bit draws and the clip at 0 are far below 5 %.
    const double electrons = static_cast<double>(light) * c.full_well;
    const double expected = std::sqrt(
        std::pow(255.0 * std::sqrt(electrons + c.read_noise * c.read_noise) / c.full_well, 2) +
        1.0 / 12.0);
    EXPECT_NEAR(sd, expected, 0.05 * expected);
    EXPECT_NEAR(mean, 255.0 * static_cast<double>(light), 0.1);
  }
  // noise_scale 0: no noise at all.
  double sd = 1.0;
  meanStd(form(uniform(cam, 0.5f), distanceMap(cam, 1.5f), cam, c, 0.0), all, 1, &sd);
  EXPECT_LT(sd, 0.5);
}

TEST(ColorImaging, VignettingDarkensTheCornersByItsFraction) {
  const PinholeCamera cam = smallCamera();
  ColorImagingConfig c = bare();
  c.vignetting = 0.3;
  const cv::Mat img = form(uniform(cam, 0.8f), distanceMap(cam, 1.5f), cam, c, 0.0);
  const double centre = img.at<cv::Vec3b>(cam.height / 2, cam.width / 2)[1];
  const double corner = img.at<cv::Vec3b>(0, 0)[1];
  EXPECT_NEAR(centre, 255.0 * 0.8, 1.0);
  // The corner pixel's centre is half a pixel inside the outline's corner: 1 - 0.3 within 0.5 %
  // (and the 8-bit rounding).
  EXPECT_NEAR(corner / centre, 0.7, 0.01);
  EXPECT_NEAR(vignettingFactor(c, cam, -0.5, -0.5), 0.7, 1e-12);
  c.vignetting = 0.0;
  EXPECT_EQ(form(uniform(cam, 0.8f), distanceMap(cam, 1.5f), cam, c, 0.0).at<cv::Vec3b>(0, 0)[1],
            static_cast<int>(centre));
}

/// Standard deviation (pixels) of the derivative of row `row`'s profile across a vertical edge:
/// the blur's sigma for a Gaussian (plus the pixel's own box, sigma^2 + 1/12).
double edgeSpread(const cv::Mat& bgr, int row) {
  double sum = 0.0;
  double sum_x = 0.0;
  double sum_xx = 0.0;
  for (int x = 1; x < bgr.cols; ++x) {
    const double d = std::abs(static_cast<double>(bgr.at<cv::Vec3b>(row, x)[1]) -
                              bgr.at<cv::Vec3b>(row, x - 1)[1]);
    sum += d;
    sum_x += d * (x - 0.5);
    sum_xx += d * (x - 0.5) * (x - 0.5);
  }
  const double mean = sum_x / sum;
  return std::sqrt(sum_xx / sum - mean * mean);
}

cv::Mat edge(const PinholeCamera& cam) {
  cv::Mat r = uniform(cam, 0.1f);
  r(cv::Rect(cam.width / 2, 0, cam.width - cam.width / 2, cam.height)).setTo(cv::Scalar::all(0.9));
  return r;
}

TEST(ColorImaging, DefocusBlursByTheThinLensCircleOfConfusion) {
  const PinholeCamera cam = smallCamera();
  ColorImagingConfig c = bare();
  c.aperture_mm = 4.0;  // wider than the default, so the blur is well above a pixel's own box
  c.focus_m = 1.5;
  // In focus: sharp (only the pixel's box).
  const double sharp = edgeSpread(form(edge(cam), distanceMap(cam, 1.5f), cam, c, 0.0), 120);
  EXPECT_LT(sharp, 0.5);
  for (const float d : {0.5f, 6.0f}) {
    SCOPED_TRACE(d);
    const double sigma = defocusSigmaPx(c, cam.fx, d);
    EXPECT_NEAR(sigma, 4e-3 * cam.fx * std::abs(1.0 / 1.5 - 1.0 / static_cast<double>(d)) / 2.4,
                1e-9);
    const double spread = edgeSpread(form(edge(cam), distanceMap(cam, d), cam, c, 0.0), 120);
    // The measured spread includes the pixel box (1/12 px^2) and the 8-bit rounding of the tails;
    // interpolation between blur levels adds up to ~10 % between levels.
    EXPECT_NEAR(spread, std::sqrt(sigma * sigma + 1.0 / 12.0), 0.12 * sigma + 0.1);
  }
  // Nothing seen (distance 0) is at infinity.
  EXPECT_NEAR(defocusSigmaPx(c, cam.fx, 0.0), 4e-3 * cam.fx / 1.5 / 2.4, 1e-9);
}

TEST(ColorImaging, MotionBlurSmearsAnEdgeOverTheStreak) {
  const PinholeCamera cam = smallCamera();
  const ColorImagingConfig c = bare();
  const cv::Mat img = form(edge(cam), distanceMap(cam, 1.5f), cam, c, 0.0, {20.0, 0.0});
  // A uniform streak of 20 px turns the step into a ramp 20 px wide: the pixels strictly between
  // the two plateaus number 19-21 (the ramp's ends fall between pixels).
  int between = 0;
  for (int x = 0; x < cam.width; ++x) {
    const int v = img.at<cv::Vec3b>(120, x)[1];
    if (v > 255 * 0.1 + 2 && v < 255 * 0.9 - 2) ++between;
  }
  EXPECT_GE(between, 19);
  EXPECT_LE(between, 21);
  // Vertically the image stays sharp.
  const cv::Mat still = form(edge(cam), distanceMap(cam, 1.5f), cam, c, 0.0);
  EXPECT_LT(edgeSpread(still, 120), 0.5);
}

TEST(ColorImaging, BayerMosaicIsDemosaicedBilinearly) {
  const PinholeCamera cam = smallCamera();
  ColorImagingConfig c = bare();
  c.bayer = true;
  cv::Mat radiance(cam.height, cam.width, CV_32FC3);
  cv::randu(radiance, cv::Scalar::all(0.05), cv::Scalar::all(0.95));
  const cv::Mat mosaicked = form(radiance, distanceMap(cam, 1.5f), cam, c, 0.0);
  c.bayer = false;
  const cv::Mat full = form(radiance, distanceMap(cam, 1.5f), cam, c, 0.0);
  // RGGB: at a red site (even row, even column) the red is the site's own and the green the
  // mean of its four green neighbours (bilinear demosaicing), within OpenCV's rounding.
  int checked = 0;
  for (int r = 10; r < 40; r += 2)
    for (int x = 10; x < 40; x += 2) {
      EXPECT_EQ(mosaicked.at<cv::Vec3b>(r, x)[2], full.at<cv::Vec3b>(r, x)[2]);
      const double g = (full.at<cv::Vec3b>(r - 1, x)[1] + full.at<cv::Vec3b>(r + 1, x)[1] +
                        full.at<cv::Vec3b>(r, x - 1)[1] + full.at<cv::Vec3b>(r, x + 1)[1]) /
                       4.0;
      EXPECT_NEAR(mosaicked.at<cv::Vec3b>(r, x)[1], g, 1.0);
      ++checked;
    }
  EXPECT_EQ(checked, 225);
}

TEST(ColorImaging, JpegCompressionIsTheStreamsRoundTrip) {
  const PinholeCamera cam = smallCamera();
  ColorImagingConfig c = bare();
  c.read_noise = 6.0;
  const cv::Mat raw = form(edge(cam), distanceMap(cam, 1.5f), cam, c, 1.0);
  c.jpeg_quality = 90;
  const cv::Mat compressed = form(edge(cam), distanceMap(cam, 1.5f), cam, c, 1.0);
  std::vector<std::uint8_t> bytes;
  cv::imencode(".jpg", raw, bytes, {cv::IMWRITE_JPEG_QUALITY, 90});
  const cv::Mat expected = cv::imdecode(bytes, cv::IMREAD_COLOR);
  EXPECT_EQ(cv::norm(compressed, expected, cv::NORM_INF), 0.0);
  // It changes the image (noise is what JPEG keeps least).
  EXPECT_GT(cv::norm(compressed, raw, cv::NORM_L1) / static_cast<double>(raw.total()), 0.5);
}

TEST(ColorImaging, ExposureScalesTheLight) {
  const PinholeCamera cam = smallCamera();
  ColorImagingConfig c = bare();
  c.exposure = 2.0;
  const cv::Mat img = form(uniform(cam, 0.3f), distanceMap(cam, 1.5f), cam, c, 0.0);
  EXPECT_NEAR(img.at<cv::Vec3b>(100, 100)[0], 255.0 * 0.6, 1.0);
  const cv::Mat clipped = form(uniform(cam, 0.7f), distanceMap(cam, 1.5f), cam, c, 0.0);
  EXPECT_EQ(clipped.at<cv::Vec3b>(100, 100)[0], 255);  // saturates at full well
}

// --- on the virtual rig ------------------------------------------------------------------------

SceneDescription room() {
  setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
  return loadScene("room");
}

/// Linear light of a grey level (the virtual cameras encode with gamma 2.2).
double linear(double level) {
  return std::pow(level / 255.0, 2.2);
}

double meanLinear(const cv::Mat& bgr, const cv::Rect& r) {
  return linear(meanStd(bgr, r, 1, nullptr)[0]);
}

TEST(ColorImaging, OnByDefaultOnTheVirtualRigAndOffByItsKey) {
  const SceneDescription scene = room();
  ASSERT_TRUE(scene.imperfections.color_imaging);
  ASSERT_FALSE(scene.front_sensor.color.bayer);
  ASSERT_EQ(scene.front_sensor.color.jpeg_quality, 90);
  ASSERT_TRUE(scene.rear_sensor.color.bayer);  // Kinect 360: raw Bayer
  ASSERT_EQ(scene.rear_sensor.color.jpeg_quality, 0);
  // The room's front wall is uniform and lit by ambient alone: the light's ratio between the
  // left edge (mid-height) and the centre is the vignetting there; without imaging it is flat.
  // Patches of 20 x 20 px average the noise to well below 1 %.
  const PinholeCamera& cam = scene.truth.front.color;
  const cv::Rect centre(static_cast<int>(cam.cx) - 10, static_cast<int>(cam.cy) - 10, 20, 20);
  const cv::Rect left(0, static_cast<int>(cam.cy) - 10, 20, 20);
  const double rho2 = (std::pow(cam.cx - 9.5, 2)) /
                      (std::pow(std::max(cam.cx + 0.5, cam.width - 0.5 - cam.cx), 2) +
                       std::pow(std::max(cam.cy + 0.5, cam.height - 0.5 - cam.cy), 2));
  {
    VirtualRig rig(scene, 3);
    const auto frame = rig.front().grab();
    ASSERT_TRUE(frame.has_value());
    EXPECT_NEAR(meanLinear(frame->color, left) / meanLinear(frame->color, centre),
                1.0 - scene.front_sensor.color.vignetting * rho2, 0.02);
  }
  SceneDescription off = scene;
  off.imperfections.color_imaging = false;
  VirtualRig rig(off, 3);
  const auto frame = rig.front().grab();
  ASSERT_TRUE(frame.has_value());
  EXPECT_NEAR(meanLinear(frame->color, left) / meanLinear(frame->color, centre), 1.0, 0.02);
}

TEST(ColorImaging, TheFrontImageSmearsWhileThePlatformPans) {
  // The same turn seen by a camera with the default exposure and by one with none: only the
  // streak differs (same seed, same noise). The calibration scene's first board is ahead at pan
  // 0; the platform turns from -15 to +15 deg and the frame is taken mid-turn. Sharp edges: pixels
  // whose horizontal Sobel response exceeds 100 (the noise's is ~10; a sharp black-white edge
  // gives several hundred, one smeared over 100 px a few).
  const auto sharpEdges = [](const cv::Mat& bgr) {
    cv::Mat grey;
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    cv::Mat dx;
    cv::Sobel(grey, dx, CV_32F, 1, 0);
    return cv::countNonZero(cv::abs(dx) > 100.0);
  };
  const auto frameWhilePanning = [](const SceneDescription& scene) {
    VirtualRig rig(scene, 3);
    rig.motors().command(degToRad(15.0), 0.0);
    rig.advance(0.1);  // the command's lag (60 ms) and half the ramp at full speed
    return rig.front().grab()->color;
  };
  setenv("AIR_RESOURCE_DIR", AIR_RESOURCE_DIR_FOR_TESTS, 0);
  SceneDescription scene = loadScene("calibration");
  scene.initial_pan = degToRad(-15.0);
  EXPECT_EQ(scene.front_sensor.color.exposure_s, 0.02);  // on by default: indoor auto-exposure
  EXPECT_EQ(scene.rear_sensor.color.exposure_s, 0.02);   // at 30 Hz (scene.hpp)
  const cv::Mat smeared = frameWhilePanning(scene);
  scene.front_sensor.color.exposure_s = 0.0;
  const cv::Mat sharp = frameWhilePanning(scene);
  // 5.2 rad/s over 20 ms is 6 deg, ~110 px at the Kinect v2's 1060 px focal length.
  const int sharp_edges = sharpEdges(sharp);
  EXPECT_GT(sharp_edges, 500);  // the board's vertical edges, seen sharp without the exposure
  EXPECT_LT(sharpEdges(smeared), sharp_edges / 5);
}

}  // namespace
}  // namespace air::sim
