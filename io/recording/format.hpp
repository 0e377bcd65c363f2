#pragma once
// The on-disk conventions of a recording (design.md §7), shared by Recorder and Player:
// depth quantization (TUM RGB-D: 16-bit PNG, 5000 per metre) and exact timestamp text.
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "ports/clock.hpp"

namespace air::rec {

/// Version of the recording layout written by this AIR; Player reads up to this version.
constexpr int kFormatVersion = 1;
/// Depth PNG value per metre, as in the TUM RGB-D benchmark: 1 unit = 0.2 mm.
constexpr double kDepthScale = 5000.0;

/// Float metres (CV_32FC1) to the 16-bit PNG values: round(d * 5000), half away from zero.
/// Invalid (0, negative, NaN, infinite) and out-of-range (> 65535 / 5000 = 13.107 m) depths
/// become 0, "no measurement".
cv::Mat quantizeDepth(const cv::Mat& metres);
/// 16-bit values (CV_16UC1) back to float metres: float(value / 5000.0), 0 stays 0.
/// dequantizeDepth(quantizeDepth(d)) is what playback returns for a recorded depth d, and
/// quantizeDepth(dequantizeDepth(q)) == q exactly, so re-recording a playback is lossless.
cv::Mat dequantizeDepth(const cv::Mat& units);

/// Nanoseconds as seconds with all nine decimals ("12.345678901"; "-0.000000001"): the TUM
/// timestamp text, exact both ways.
std::string formatTimestamp(Timestamp t);
/// Parses seconds with up to nine decimals exactly (no floating point); nullopt when `text` is
/// not such a number or has more than nine decimals.
std::optional<Timestamp> parseTimestamp(const std::string& text);

/// A camera name usable as a folder name: 1-64 of [A-Za-z0-9_-].
bool isValidCameraName(const std::string& name);

}  // namespace air::rec
