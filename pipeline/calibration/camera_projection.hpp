#pragma once
// Templated pinhole projection with OpenCV's 5-coefficient distortion, for Ceres cost functors.
#include <vector>

namespace air {

/// Projects a point in camera coordinates to pixels: fx, fy, cx, cy, then k1 k2 p1 p2 k3.
template <typename T, typename S>
void projectWithDistortion(const S* k, const std::vector<double>& dist, const T* p, T* uv) {
  const T x = p[0] / p[2];
  const T y = p[1] / p[2];
  T xd = x;
  T yd = y;
  if (!dist.empty()) {
    const double k1 = dist[0];
    const double k2 = dist[1];
    const double p1 = dist[2];
    const double p2 = dist[3];
    const double k3 = dist.size() > 4 ? dist[4] : 0.0;
    const T r2 = x * x + y * y;
    const T radial = T(1.0) + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
    xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  }
  uv[0] = k[0] * xd + k[2];
  uv[1] = k[1] * yd + k[3];
}

/// The same with the distortion as a parameter block too: k = fx fy cx cy, d = k1 k2 p1 p2 k3.
template <typename T>
void projectWithDistortionParams(const T* k, const T* d, const T* p, T* uv) {
  const T x = p[0] / p[2];
  const T y = p[1] / p[2];
  const T r2 = x * x + y * y;
  const T radial = T(1.0) + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  const T xd = x * radial + T(2.0) * d[2] * x * y + d[3] * (r2 + T(2.0) * x * x);
  const T yd = y * radial + d[2] * (r2 + T(2.0) * y * y) + T(2.0) * d[3] * x * y;
  uv[0] = k[0] * xd + k[2];
  uv[1] = k[1] * yd + k[3];
}

}  // namespace air
