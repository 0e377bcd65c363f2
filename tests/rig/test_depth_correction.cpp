// The depth camera's range bias (geometry/depth_correction.hpp): the series, its hold and fade
// beyond the calibrated depths, and its application to a depth image.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/depth_correction.hpp"
#include "geometry/errors.hpp"

namespace air {
namespace {

DepthCorrection wiggle() {
  DepthCorrection c;
  c.period_m = 0.5;
  c.harmonics_mm = {2.0, 1.0, 0.5, 0.0};  // 2 sin t + cos t + 0.5 sin 2t
  c.z_min = 1.0;
  c.z_max = 2.0;
  return c;
}

double series(double z) {
  const double t = 2.0 * 3.14159265358979323846 * z / 0.5;
  return 1e-3 * (2.0 * std::sin(t) + std::cos(t) + 0.5 * std::sin(2.0 * t));
}

TEST(DepthCorrection, IsTheSeriesOverTheCoveredRangeAndTwoPeriodsBeyond) {
  const DepthCorrection c = wiggle();
  for (double z : {1.0, 1.13, 1.5, 1.99, 2.0, 0.6, 2.45, 2.95, 0.05})
    EXPECT_NEAR(c.biasAt(z), series(z), 1e-12) << z;
  // Past the two periods' hold it fades linearly to zero over a quarter period (0.125 m).
  const double edge = 3.0;
  EXPECT_NEAR(c.biasAt(edge + 0.0625), 0.5 * series(edge + 0.0625), 1e-12);
  EXPECT_EQ(c.biasAt(edge + 0.13), 0.0);
  EXPECT_NEAR(c.biasAt(-0.0625), 0.5 * series(-0.0625), 1e-12);
  EXPECT_EQ(c.biasAt(3.2), 0.0);
  EXPECT_EQ(DepthCorrection().biasAt(1.5), 0.0);
  // Peak to peak over the covered range: the series' (about 4.5 mm).
  double lo = 1e9, hi = -1e9;
  for (double z = 1.0; z <= 2.0; z += 1e-4) {
    lo = std::min(lo, series(z));
    hi = std::max(hi, series(z));
  }
  EXPECT_NEAR(c.peakToPeakMm(), 1000.0 * (hi - lo), 0.01);
}

TEST(DepthCorrection, TakesTheBiasOutOfEveryMeasuredPixel) {
  const DepthCorrection c = wiggle();
  cv::Mat depth(4, 5, CV_32FC1);
  for (int i = 0; i < 20; ++i) depth.at<float>(i) = 0.5f + 0.11f * static_cast<float>(i);
  depth.at<float>(3) = 0.0f;  // no measurement
  depth.at<float>(7) = std::nanf("");
  cv::Mat out;
  c.apply(depth, out);
  for (int i = 0; i < 20; ++i) {
    const float zf = depth.at<float>(i);
    const double z = static_cast<double>(zf);
    if (i == 3) {
      EXPECT_EQ(out.at<float>(i), 0.0f);
    } else if (i == 7) {
      EXPECT_TRUE(std::isnan(out.at<float>(i)));
    } else {
      // The table is at 1 mm steps: within a micrometre of the exact correction.
      EXPECT_NEAR(static_cast<double>(out.at<float>(i)), z - c.biasAt(z), 1e-6) << z;
      EXPECT_NEAR(static_cast<double>(c.corrected(zf)), z - c.biasAt(z), 1e-6) << z;
    }
  }
  // In place, and as a copy when there is no correction.
  cv::Mat same = depth.clone();
  c.apply(same, same);
  EXPECT_EQ(cv::norm(same, out, cv::NORM_INF, depth == depth), 0.0);
  cv::Mat copy;
  DepthCorrection().apply(depth, copy);
  EXPECT_EQ(cv::norm(copy, depth, cv::NORM_INF, depth == depth), 0.0);
  cv::Mat wrong(4, 5, CV_16UC1, cv::Scalar(1000));
  EXPECT_THROW(c.apply(wrong, out), InvalidInput);
}

TEST(DepthCorrection, InvalidFieldsAreNamed) {
  EXPECT_TRUE(DepthCorrection().invalidReason().empty());
  EXPECT_TRUE(wiggle().invalidReason().empty());
  DepthCorrection odd = wiggle();
  odd.harmonics_mm.pop_back();
  EXPECT_NE(odd.invalidReason().find("harmonics_mm"), std::string::npos);
  DepthCorrection period = wiggle();
  period.period_m = 0.0;
  EXPECT_NE(period.invalidReason().find("period_m"), std::string::npos);
  DepthCorrection range = wiggle();
  range.z_max = 0.5;
  EXPECT_NE(range.invalidReason().find("z_min_m"), std::string::npos);
  DepthCorrection many = wiggle();
  many.harmonics_mm.assign(18, 0.1);
  EXPECT_NE(many.invalidReason().find("at most 8 harmonics"), std::string::npos);
  DepthCorrection huge = wiggle();
  huge.harmonics_mm[2] = 1e6;
  EXPECT_NE(huge.invalidReason().find("harmonics_mm[2]"), std::string::npos);
}

}  // namespace
}  // namespace air
