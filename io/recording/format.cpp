#include "recording/format.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace air::rec {

cv::Mat quantizeDepth(const cv::Mat& metres) {
  CV_Assert(metres.type() == CV_32FC1);
  cv::Mat units(metres.size(), CV_16UC1);
  constexpr double kMax = std::numeric_limits<std::uint16_t>::max();
  for (int r = 0; r < metres.rows; ++r) {
    const float* in = metres.ptr<float>(r);
    std::uint16_t* out = units.ptr<std::uint16_t>(r);
    for (int c = 0; c < metres.cols; ++c) {
      const double v = std::round(static_cast<double>(in[c]) * kDepthScale);
      // !(v > 0) also catches NaN.
      out[c] = (!(v > 0.0) || v > kMax) ? 0 : static_cast<std::uint16_t>(v);
    }
  }
  return units;
}

cv::Mat dequantizeDepth(const cv::Mat& units) {
  CV_Assert(units.type() == CV_16UC1);
  cv::Mat metres(units.size(), CV_32FC1);
  for (int r = 0; r < units.rows; ++r) {
    const std::uint16_t* in = units.ptr<std::uint16_t>(r);
    float* out = metres.ptr<float>(r);
    for (int c = 0; c < units.cols; ++c)
      out[c] = static_cast<float>(static_cast<double>(in[c]) / kDepthScale);
  }
  return metres;
}

std::string formatTimestamp(Timestamp t) {
  // Work on the magnitude as unsigned so that INT64_MIN does not overflow.
  const bool negative = t < 0;
  const auto magnitude = negative ? static_cast<unsigned long long>(-(t + 1)) + 1ULL
                                  : static_cast<unsigned long long>(t);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%s%llu.%09llu", negative ? "-" : "", magnitude / 1000000000ULL,
                magnitude % 1000000000ULL);
  return buf;
}

std::optional<Timestamp> parseTimestamp(const std::string& text) {
  std::size_t i = 0;
  const bool negative = !text.empty() && text[0] == '-';
  if (negative) ++i;
  unsigned long long whole = 0;
  std::size_t digits = 0;
  for (; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i, ++digits) {
    if (digits == 10) return std::nullopt;  // beyond int64 nanoseconds (~292 years) anyway
    whole = whole * 10 + static_cast<unsigned>(text[i] - '0');
  }
  if (digits == 0) return std::nullopt;
  unsigned long long frac = 0;
  int decimals = 0;
  if (i < text.size() && text[i] == '.') {
    for (++i; i < text.size() && text[i] >= '0' && text[i] <= '9'; ++i) {
      if (++decimals > 9) return std::nullopt;
      frac = frac * 10 + static_cast<unsigned>(text[i] - '0');
    }
  }
  if (i != text.size()) return std::nullopt;
  for (int d = decimals; d < 9; ++d) frac *= 10;
  const unsigned long long ns = whole * 1'000'000'000ULL + frac;
  if (ns > static_cast<unsigned long long>(std::numeric_limits<Timestamp>::max()))
    return std::nullopt;
  const auto v = static_cast<Timestamp>(ns);
  return negative ? -v : v;
}

bool isValidCameraName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (const char ch : name) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                    (ch >= '0' && ch <= '9') || ch == '_' || ch == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace air::rec
