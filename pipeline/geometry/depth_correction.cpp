#include "geometry/depth_correction.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "geometry/errors.hpp"

namespace air {

namespace {
constexpr double kTwoPi = 6.283185307179586476925;
}

void DepthCorrection::basis(double z, double period_m, int terms, double* out) {
  const double theta = kTwoPi * z / period_m;
  for (int t = 0; t < terms; ++t) {
    const int harmonic = t / 2 + 1;  // terms are sin, cos of the 1st, then the 2nd, ...
    const auto k = static_cast<double>(harmonic);
    out[t] = (t % 2 == 0) ? std::sin(k * theta) : std::cos(k * theta);
  }
}

double DepthCorrection::biasAt(double z) const {
  if (harmonics_mm.empty() || !std::isfinite(z)) return 0.0;
  // The series holds for two periods beyond the covered range, then fades to zero over a
  // quarter period.
  const double hold = 2.0 * period_m;
  const double reach = 0.25 * period_m;
  double fade = 1.0;
  if (z < z_min - hold) fade = std::max(0.0, 1.0 - (z_min - hold - z) / reach);
  if (z > z_max + hold) fade = std::max(0.0, 1.0 - (z - z_max - hold) / reach);
  if (fade <= 0.0) return 0.0;
  const int terms = static_cast<int>(std::min(harmonics_mm.size(), kMaxTerms));
  std::array<double, kMaxTerms> b{};
  basis(z, period_m, terms, b.data());
  double sum = 0.0;
  for (int t = 0; t < terms; ++t)
    sum += b[static_cast<std::size_t>(t)] * harmonics_mm[static_cast<std::size_t>(t)];
  return 1e-3 * sum * fade;
}

double DepthCorrection::peakToPeakMm(double z0, double z1) const {
  if (empty() || !(z1 >= z0)) return 0.0;
  double lo = 1e9;
  double hi = -1e9;
  for (double z = z0; z <= z1; z += 0.002) {
    const double b = 1000.0 * biasAt(z);
    lo = std::min(lo, b);
    hi = std::max(hi, b);
  }
  return hi - lo;
}

float DepthCorrection::corrected(float z) const {
  if (!(z > 0.0f) || !std::isfinite(z)) return z;
  const auto zd = static_cast<double>(z);
  return static_cast<float>(zd - biasAt(zd));
}

void DepthCorrection::apply(const cv::Mat& depth, cv::Mat& out) const {
  if (depth.type() != CV_32FC1)
    throw InvalidInput("depth correction: the depth image must be CV_32FC1 metres (type " +
                       std::to_string(depth.type()) + ")");
  if (&out != &depth) depth.copyTo(out);
  if (empty()) return;
  // A table of the bias at 1 mm steps over the range and its fades, interpolated linearly: the
  // bias changes by a few micrometres within a millimetre of depth.
  const double reach = 2.25 * period_m;  // the hold and the fade
  const double lo = std::max(0.0, z_min - reach);
  const double step = 0.001;
  const int n = static_cast<int>(std::ceil((z_max + reach - lo) / step)) + 2;
  std::vector<float> table(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    table[static_cast<std::size_t>(i)] = static_cast<float>(biasAt(lo + i * step));
  const auto flo = static_cast<float>(lo);
  const auto inv = static_cast<float>(1.0 / step);
  const auto last = static_cast<float>(n - 1);
  for (int r = 0; r < out.rows; ++r) {
    auto* p = out.ptr<float>(r);
    for (int c = 0; c < out.cols; ++c) {
      const float z = p[c];
      if (!(z > 0.0f) || !std::isfinite(z)) continue;
      const float t = (z - flo) * inv;
      if (t <= 0.0f || t >= last) continue;  // beyond the fades: no bias
      const int i = static_cast<int>(t);
      const float f = t - static_cast<float>(i);
      p[c] = z - (table[static_cast<std::size_t>(i)] * (1.0f - f) +
                  table[static_cast<std::size_t>(i) + 1] * f);
    }
  }
}

std::string DepthCorrection::invalidReason() const {
  if (harmonics_mm.empty()) return {};
  if (harmonics_mm.size() > kMaxTerms)
    return "harmonics_mm: at most " + std::to_string(kMaxTerms / 2) + " harmonics (has " +
           std::to_string(harmonics_mm.size()) + " coefficients)";
  if (harmonics_mm.size() % 2 != 0)
    return "harmonics_mm: a sine and a cosine per harmonic (an even count, has " +
           std::to_string(harmonics_mm.size()) + ")";
  if (!std::isfinite(period_m) || !(period_m > 0.01) || period_m > 100.0)
    return "period_m: must be in (0.01, 100] m";
  if (!std::isfinite(z_min) || !std::isfinite(z_max) || !(z_min > 0.0) || !(z_max > z_min))
    return "z_min_m, z_max_m: must be positive with z_min_m < z_max_m";
  for (std::size_t i = 0; i < harmonics_mm.size(); ++i)
    if (!std::isfinite(harmonics_mm[i]) || std::abs(harmonics_mm[i]) > 100.0)
      return "harmonics_mm[" + std::to_string(i) + "]: must be finite and within 100 mm";
  return {};
}

}  // namespace air
