#pragma once
// Templated pinhole projection with OpenCV's distortion model (k1 k2 p1 p2 [k3 [k4 k5 k6
// [s1 s2 s3 s4]]]), for Ceres cost functors. The estimators hold the distortion as one block of
// all 12 coefficients and keep the terms a model does not use constant (unusedDistortionTerms).
#include <array>
#include <cstddef>
#include <vector>

namespace air {

/// Coefficients of OpenCV's full model: k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4.
constexpr int kDistortionTerms = 12;

/// The distortion of normalised coordinates (x, y) by the first n coefficients of d (n = 0, 4, 5,
/// 8 or 12; missing terms are zero), as cv::projectPoints.
template <typename T, typename D>
void distortNormalized(const D* d, std::size_t n, const T& x, const T& y, T* xd, T* yd) {
  if (n < 4) {
    *xd = x;
    *yd = y;
    return;
  }
  auto c = [&](std::size_t i) -> D { return i < n ? d[i] : D(0.0); };
  const T r2 = x * x + y * y;
  const T r4 = r2 * r2;
  const T r6 = r4 * r2;
  T radial = T(1.0) + c(0) * r2 + c(1) * r4 + c(4) * r6;
  if (n >= 8) radial = radial / (T(1.0) + c(5) * r2 + c(6) * r4 + c(7) * r6);
  *xd = x * radial + T(2.0) * c(2) * x * y + c(3) * (r2 + T(2.0) * x * x);
  *yd = y * radial + c(2) * (r2 + T(2.0) * y * y) + T(2.0) * c(3) * x * y;
  if (n >= 12) {
    *xd += c(8) * r2 + c(9) * r4;
    *yd += c(10) * r2 + c(11) * r4;
  }
}

/// Projects a point in camera coordinates to pixels: k = fx, fy, cx, cy, then `dist` (any of
/// OpenCV's lengths), held fixed.
template <typename T, typename S>
void projectWithDistortion(const S* k, const std::vector<double>& dist, const T* p, T* uv) {
  const T x = p[0] / p[2];
  const T y = p[1] / p[2];
  T xd;
  T yd;
  distortNormalized(dist.data(), dist.size(), x, y, &xd, &yd);
  uv[0] = k[0] * xd + k[2];
  uv[1] = k[1] * yd + k[3];
}

/// The same with the distortion as a parameter block too: k = fx fy cx cy, d = all 12
/// coefficients (kDistortionTerms).
template <typename T>
void projectWithDistortionParams(const T* k, const T* d, const T* p, T* uv) {
  const T x = p[0] / p[2];
  const T y = p[1] / p[2];
  T xd;
  T yd;
  distortNormalized(d, static_cast<std::size_t>(kDistortionTerms), x, y, &xd, &yd);
  uv[0] = k[0] * xd + k[2];
  uv[1] = k[1] * yd + k[3];
}

/// A Gaussian prior on the thin-prism terms s1..s4 of a 12-coefficient block, for a Ceres
/// residual of 4: weight = the corners' noise scale (pixels) / the prior's sigma, so it is in the
/// corners' units. Real lenses have s_i of 1e-4 to 1e-3 (Weng, Cohen & Herniou, PAMI 1992); from
/// board views alone the terms trade against the principal point and the tangential terms, and
/// the prior holds them where the data cannot tell them apart.
struct ThinPrismPrior {
  double weight;
  template <typename T>
  bool operator()(const T* d, T* res) const {
    for (int i = 0; i < 4; ++i) res[i] = weight * d[8 + i];
    return true;
  }
};

/// A camera's distortion as the full 12 coefficients (zeros where it has none).
inline std::array<double, kDistortionTerms> fullDistortion(const std::vector<double>& dist) {
  std::array<double, kDistortionTerms> d{};
  for (std::size_t i = 0; i < dist.size() && i < d.size(); ++i) d[i] = dist[i];
  return d;
}

/// Which of the 12 coefficients a model of `terms` coefficients (4, 5, 8 or 12) leaves out; with
/// `rational` false the rational denominator k4 k5 k6 is left out of a 12-term model too
/// (OpenCV's CALIB_THIN_PRISM_MODEL without CALIB_RATIONAL_MODEL). For a Ceres SubsetManifold.
inline std::vector<int> unusedDistortionTerms(std::size_t terms, bool rational) {
  std::vector<int> out;
  for (int i = 0; i < kDistortionTerms; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const bool used = u < terms && (rational || u < 5 || u >= 8);
    if (!used) out.push_back(i);
  }
  return out;
}

/// The distortion a fit returns: `terms` coefficients (5 at least, as OpenCV returns them).
inline std::vector<double> truncatedDistortion(const double* d, std::size_t terms) {
  return std::vector<double>(d, d + (terms < 5 ? 5 : terms));
}

}  // namespace air
