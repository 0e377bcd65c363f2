#include "depth/depth_rays.hpp"

#include <opencv2/core/utility.hpp>

#include "geometry/errors.hpp"

namespace air {

DepthRays::DepthRays(const PinholeCamera& camera) : camera_(camera) {
  const std::string reason = camera.invalidReason();
  if (!reason.empty()) throw InvalidInput("depth camera: " + reason);
  const std::size_t n =
      static_cast<std::size_t>(camera.width) * static_cast<std::size_t>(camera.height);
  xy_.resize(n * 2);
  cv::parallel_for_(cv::Range(0, camera.height), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v)
      for (int u = 0; u < camera.width; ++u) {
        const Eigen::Vector3d ray = camera_.rayThrough(Eigen::Vector2d(u, v));
        const std::size_t i = index(u, v);
        xy_[i * 2] = static_cast<float>(ray.x());
        xy_[i * 2 + 1] = static_cast<float>(ray.y());
      }
  });
}

}  // namespace air
