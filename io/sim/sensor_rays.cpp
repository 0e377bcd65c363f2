#include "sim/sensor_rays.hpp"

#include "sim/sensor_distortion.hpp"

#include <algorithm>
#include <opencv2/core/utility.hpp>

namespace air::sim {

SensorRays::SensorRays(const PinholeCamera& camera) : camera_(camera) {
  directions_.resize(static_cast<std::size_t>(camera.width) *
                     static_cast<std::size_t>(camera.height));
  const bool distorted = camera.hasDistortion();
  const LensDistortion lens(camera);
  cv::parallel_for_(cv::Range(0, camera.height), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      Eigen::Vector2d x(0.0, 0.0), x1(0.0, 0.0), x2(0.0, 0.0);
      for (int u = 0; u < camera.width; ++u) {
        const Eigen::Vector2d n((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy);
        if (distorted) {
          // Row start: the exact solver; then each pixel from its left neighbours' answers,
          // extrapolated (one Newton step then usually suffices).
          if (u < 2)
            x = camera.undistortNormalized(n);
          else
            x = lens.invert(n, 2.0 * x1 - x2);
          x2 = x1;
          x1 = x;
        } else {
          x = n;
        }
        directions_[static_cast<std::size_t>(v) * static_cast<std::size_t>(camera.width) +
                    static_cast<std::size_t>(u)] =
            Eigen::Vector3f(static_cast<float>(x.x()), static_cast<float>(x.y()), 1.0f);
      }
    }
  });
  spread_ = static_cast<float>(1.0 / camera.fx);
}

void blockOrder(int width, int row_begin, int row_end, std::vector<std::uint32_t>& pixels) {
  pixels.clear();
  for (int v0 = row_begin; v0 < row_end; v0 += 4)
    for (int u0 = 0; u0 < width; u0 += 4)
      for (int v = v0; v < std::min(v0 + 4, row_end); ++v)
        for (int u = u0; u < std::min(u0 + 4, width); ++u)
          pixels.push_back(static_cast<std::uint32_t>(v) * static_cast<std::uint32_t>(width) +
                           static_cast<std::uint32_t>(u));
}

void parallelChunks(std::size_t n, std::size_t chunk,
                    const std::function<void(std::size_t, std::size_t)>& fn) {
  if (n == 0) return;
  const std::size_t chunks = (n + chunk - 1) / chunk;
  cv::parallel_for_(cv::Range(0, static_cast<int>(chunks)), [&](const cv::Range& r) {
    for (int c = r.start; c < r.end; ++c) {
      const std::size_t begin = static_cast<std::size_t>(c) * chunk;
      fn(begin, std::min(n, begin + chunk));
    }
  });
}

}  // namespace air::sim
