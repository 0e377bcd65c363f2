#pragma once
// Per-pixel viewing rays of a camera (distortion included), computed once per camera: undoing
// the lens distortion is an iterative solve, too slow to repeat for every pixel of every frame.
// Also the small helpers the sensor renderers share.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "geometry/pinhole_camera.hpp"

namespace air::sim {

class SensorRays {
 public:
  explicit SensorRays(const PinholeCamera& camera);
  const PinholeCamera& camera() const { return camera_; }
  /// Camera-frame direction through the centre of pixel (u, v), scaled so that its z is 1: a
  /// hit's distance along it is the depth z.
  const Eigen::Vector3f& direction(int u, int v) const {
    return directions_[static_cast<std::size_t>(v) * static_cast<std::size_t>(camera_.width) +
                       static_cast<std::size_t>(u)];
  }
  /// The same by pixel index v * width + u.
  const Eigen::Vector3f& direction(std::size_t index) const { return directions_[index]; }
  /// Angular size of one pixel at the image centre, radians (for texture filtering).
  float pixelSpread() const { return spread_; }

 private:
  PinholeCamera camera_;
  std::vector<Eigen::Vector3f> directions_;
  float spread_ = 0.0f;
};

/// Pixel indices (v * width + u) of the image rows [row_begin, row_end) in 4 x 4 blocks, block
/// after block along the rows: ray packets of 16 consecutive rays then cover a compact patch of
/// the image, which Embree's packet traversal prefers to a 16 x 1 strip.
void blockOrder(int width, int row_begin, int row_end, std::vector<std::uint32_t>& pixels);

/// Runs fn(begin, end) over [0, n) in chunks of `chunk` on all cores (OpenCV's thread pool).
/// Results must not depend on the split: every random number is a function of its pixel.
void parallelChunks(std::size_t n, std::size_t chunk,
                    const std::function<void(std::size_t, std::size_t)>& fn);

}  // namespace air::sim
