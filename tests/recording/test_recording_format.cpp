// The recording's two exact conversions: timestamp text and depth quantization.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "recording/format.hpp"

namespace air::rec {
namespace {

TEST(RecordingFormat, TimestampTextIsExactBothWays) {
  const Timestamp cases[] = {0,
                             1,
                             999'999'999,
                             1'000'000'000,
                             1'305'031'102'175'304'123,
                             -1,
                             -1'500'000'000,
                             std::numeric_limits<Timestamp>::max(),
                             std::numeric_limits<Timestamp>::min() + 1};
  for (const Timestamp t : cases) {
    const std::string s = formatTimestamp(t);
    EXPECT_EQ(parseTimestamp(s), t) << s;
  }
  EXPECT_EQ(formatTimestamp(1'305'031'102'175'304'123), "1305031102.175304123");
  EXPECT_EQ(formatTimestamp(-1), "-0.000000001");
  // TUM's own six-decimal stamps read exactly.
  EXPECT_EQ(parseTimestamp("1305031102.175304"), 1'305'031'102'175'304'000);
  EXPECT_EQ(parseTimestamp("12"), 12'000'000'000);
  for (const char* bad : {"", "-", "1.2.3", "1e9", "0.1234567891", "abc", "1 ", "99999999999"})
    EXPECT_FALSE(parseTimestamp(bad).has_value()) << bad;
}

TEST(RecordingFormat, DepthQuantizationFollowsTum) {
  cv::Mat d(1, 9, CV_32FC1);
  const float in[] = {0.0f,
                      1.0f,
                      0.00011f,
                      0.00009f,
                      -1.0f,
                      std::numeric_limits<float>::quiet_NaN(),
                      std::numeric_limits<float>::infinity(),
                      13.2f,
                      2.5f};
  for (int i = 0; i < 9; ++i) d.at<float>(0, i) = in[i];
  const cv::Mat q = quantizeDepth(d);
  ASSERT_EQ(q.type(), CV_16UC1);
  // 1 m -> 5000; 0.11 mm rounds to 1 unit, 0.09 mm to 0 (no measurement); invalid and beyond
  // 13.107 m -> 0; 2.5 m -> 12500.
  const std::uint16_t want[] = {0, 5000, 1, 0, 0, 0, 0, 0, 12500};
  for (int i = 0; i < 9; ++i) EXPECT_EQ(q.at<std::uint16_t>(0, i), want[i]) << i;
  // Every 16-bit value survives dequantize -> quantize exactly (lossless re-recording).
  cv::Mat all(1, 65536, CV_16UC1);
  for (int v = 0; v < 65536; ++v) all.at<std::uint16_t>(0, v) = static_cast<std::uint16_t>(v);
  const cv::Mat back = quantizeDepth(dequantizeDepth(all));
  EXPECT_EQ(cv::countNonZero(back != all), 0);
  EXPECT_EQ(dequantizeDepth(all).at<float>(0, 5000), 1.0f);
}

TEST(RecordingFormat, CameraNames) {
  EXPECT_TRUE(isValidCameraName("front"));
  EXPECT_TRUE(isValidCameraName("rear_2-b"));
  EXPECT_FALSE(isValidCameraName(""));
  EXPECT_FALSE(isValidCameraName("../x"));
  EXPECT_FALSE(isValidCameraName("a b"));
  EXPECT_FALSE(isValidCameraName(std::string(65, 'a')));
}

}  // namespace
}  // namespace air::rec
