// DepthFilter on synthetic frames whose truth is exact: a tilted plane with Gaussian noise of
// the Kinect v2's sigma(z) (sensors.md), steps, mixed pixels and holes.
#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>

#include "depth/depth_filter.hpp"
#include "depth_test_util.hpp"
#include "geometry/errors.hpp"

namespace air {
namespace {

const PinholeCamera kCamera = test::kinectV2Camera();

// A plane 1.5-2.5 m away across the image, turned 30 degrees about the vertical.
cv::Mat planeTruth() {
  const Eigen::Vector3d n =
      Eigen::AngleAxisd(0.52, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ();
  return test::planeDepth(kCamera, n, 1.8);
}

double sigmaV2(double z) {
  return DepthNoise::kinectV2().sigma(z);
}

cv::Mat allPixels(const cv::Mat& z) {
  return cv::Mat(z.size(), CV_8UC1, cv::Scalar(1));
}

DepthFilterOptions only(bool temporal, bool flying, bool spatial) {
  DepthFilterOptions o;
  o.temporal = temporal;
  o.remove_flying_pixels = flying;
  o.spatial = spatial;
  return o;
}

TEST(DepthFilter, TemporalAverageReducesNoiseOnAStillSurface) {
  const cv::Mat truth = planeTruth();
  cv::RNG rng(11);
  DepthFilter filter(only(true, false, false));
  cv::Mat out;
  double raw_rms = 0.0;
  for (int k = 0; k < 24; ++k) {
    const cv::Mat frame = test::noisy(truth, sigmaV2, rng);
    if (k == 0) raw_rms = test::rmsOver(frame, truth, allPixels(truth));
    out = filter.apply(frame);
  }
  const double rms = test::rmsOver(out, truth, allPixels(truth));
  // An exponential average of weight 1/8 leaves sqrt(1/8 / (2 - 1/8)) = 0.26 of the noise (the
  // 4-sigma restarts drop a few in 10^4 samples); 0.35 leaves room for the estimate's spread.
  EXPECT_LT(rms, 0.35 * raw_rms) << "raw " << raw_rms << " filtered " << rms;
  EXPECT_GT(rms, 0.15 * raw_rms) << "averages more than 8 frames' worth: it would lag";
}

TEST(DepthFilter, TemporalAverageRestartsWhereTheDepthJumps) {
  const cv::Mat truth = planeTruth();
  cv::RNG rng(12);
  DepthFilter filter(only(true, false, false));
  for (int k = 0; k < 10; ++k) filter.apply(test::noisy(truth, sigmaV2, rng));
  // Something 5 cm nearer appears over the left half (a hand, a person): the new depth is shown
  // as measured, not smeared with the old average.
  cv::Mat moved = truth.clone();
  moved(cv::Rect(0, 0, truth.cols / 2, truth.rows)) -= 0.05f;
  const cv::Mat frame = test::noisy(moved, sigmaV2, rng);
  const cv::Mat out = filter.apply(frame);
  cv::Mat left = cv::Mat(truth.size(), CV_8UC1, cv::Scalar(0));
  left(cv::Rect(0, 0, truth.cols / 2, truth.rows)).setTo(1);
  const cv::Mat diff = (out != frame) & left;
  EXPECT_EQ(cv::countNonZero(diff), 0);
  // The still half keeps averaging.
  EXPECT_LT(test::rmsOver(out, moved, ~left & allPixels(truth)),
            0.5 * test::rmsOver(frame, moved, ~left & allPixels(truth)));
}

TEST(DepthFilter, TemporalHoldsADroppedPixelForHoldFramesThenForgetsIt) {
  const cv::Mat truth = planeTruth();
  DepthFilterOptions o = only(true, false, false);
  o.hold_frames = 2;
  DepthFilter filter(o);
  filter.apply(truth);
  cv::Mat dropped = truth.clone();
  dropped.at<float>(100, 100) = 0.0f;
  EXPECT_FLOAT_EQ(filter.apply(dropped).at<float>(100, 100), truth.at<float>(100, 100));
  EXPECT_FLOAT_EQ(filter.apply(dropped).at<float>(100, 100), truth.at<float>(100, 100));
  EXPECT_EQ(filter.apply(dropped).at<float>(100, 100), 0.0f);
  // After reset() nothing is remembered.
  filter.reset();
  EXPECT_EQ(filter.apply(dropped).at<float>(100, 100), 0.0f);
}

TEST(DepthFilter, SpatialFilterSmoothsNoiseButNeverMixesAcrossAStep) {
  // Left half at 1.0 m, right half at 1.5 m, plus noise and a scatter of holes (zeros).
  cv::Mat truth(kCamera.height, kCamera.width, CV_32FC1, cv::Scalar(1.0f));
  truth(cv::Rect(truth.cols / 2, 0, truth.cols / 2, truth.rows)).setTo(1.5f);
  cv::RNG rng(13);
  cv::Mat frame = test::noisy(truth, sigmaV2, rng);
  for (int k = 0; k < 4000; ++k)
    frame.at<float>(rng.uniform(0, frame.rows), rng.uniform(0, frame.cols)) = 0.0f;
  DepthFilter filter(only(false, false, true));
  const cv::Mat out = filter.apply(frame);
  double worst = 0.0;
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u) {
      const float z = out.at<float>(v, u);
      if (frame.at<float>(v, u) == 0.0f) {
        EXPECT_EQ(z, 0.0f);  // holes stay holes (filling is the hole filler's job)
        continue;
      }
      const float t = truth.at<float>(v, u);
      worst = std::max(worst, static_cast<double>(std::abs(z - t)) / sigmaV2(t));
    }
  // Every output within 5 sigma of its own side's truth (the raw noise reaches ~4.5 sigma in
  // 200k samples; a pixel pulled across the 0.5 m step or towards a hole's 0 would be hundreds
  // of sigma off).
  EXPECT_LT(worst, 5.0);
  EXPECT_LT(test::rmsOver(out, truth, allPixels(truth)),
            0.5 * test::rmsOver(frame, truth, allPixels(truth)));
}

TEST(DepthFilter, RemovesMixedPixelsAtAnEdgeAndKeepsTheEdgesThemselves) {
  // A near box (1.2 m) in front of a wall (2.0 m), with a one-pixel line of "flying" samples
  // halfway between them along the box's right edge, as a time-of-flight camera mixes them.
  cv::Mat z(kCamera.height, kCamera.width, CV_32FC1, cv::Scalar(2.0f));
  const cv::Rect box(150, 100, 150, 150);
  z(box).setTo(1.2f);
  for (int v = box.y; v < box.y + box.height; ++v)
    z.at<float>(v, box.x + box.width) = 1.6f + 0.02f * static_cast<float>(v % 5);
  DepthFilter filter(only(false, true, false));
  const cv::Mat out = filter.apply(z);
  int mixed_left = 0;
  for (int v = box.y; v < box.y + box.height; ++v)
    mixed_left += out.at<float>(v, box.x + box.width) > 0.0f;
  EXPECT_EQ(mixed_left, 0);
  // The box's own edge and corner pixels and the wall beside the mixed line stay.
  EXPECT_FLOAT_EQ(out.at<float>(box.y, box.x), 1.2f);  // corner
  EXPECT_FLOAT_EQ(out.at<float>(box.y + 50, box.x + box.width - 1), 1.2f);
  EXPECT_FLOAT_EQ(out.at<float>(box.y + 50, box.x + box.width + 1), 2.0f);
  EXPECT_EQ(cv::countNonZero(out == 0.0f), box.height);
}

TEST(DepthFilter, AllStepsAreDeterministicWhateverTheThreads) {
  const cv::Mat truth = planeTruth();
  cv::RNG rng(14);
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 3; ++k) frames.push_back(test::noisy(truth, sigmaV2, rng));
  auto run = [&] {
    DepthFilter filter;
    cv::Mat out;
    for (const cv::Mat& f : frames) out = filter.apply(f);
    return out;
  };
  const cv::Mat a = run();
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const cv::Mat b = run();
  cv::setNumThreads(threads);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
}

TEST(DepthFilter, NonMeasurementsAreZeroAndBadInputIsRefusedByName) {
  cv::Mat z(4, 4, CV_32FC1, cv::Scalar(1.0f));
  z.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
  z.at<float>(1, 1) = -1.0f;
  z.at<float>(2, 2) = std::numeric_limits<float>::infinity();
  DepthFilter filter;
  const cv::Mat out = filter.apply(z);
  EXPECT_EQ(out.at<float>(0, 0), 0.0f);
  EXPECT_EQ(out.at<float>(1, 1), 0.0f);
  EXPECT_EQ(out.at<float>(2, 2), 0.0f);
  EXPECT_FLOAT_EQ(out.at<float>(3, 3), 1.0f);
  try {
    filter.apply(cv::Mat(4, 4, CV_16UC1, cv::Scalar(1000)));
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("depth filter input"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("CV_32FC1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(filter.apply(cv::Mat()), InvalidInput);
  EXPECT_THROW(filter.apply(cv::Mat(5, 4, CV_32FC1, cv::Scalar(1.0f))), InvalidInput);  // size
  DepthFilterOptions bad;
  bad.spatial_radius = 0;
  EXPECT_THROW(DepthFilter{bad}, InvalidInput);
}

}  // namespace
}  // namespace air
