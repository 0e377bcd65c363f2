#pragma once
// The viewing ray of every pixel of a depth camera, lens distortion undone once: the point seen
// at pixel (u, v) with depth z is z * (x(u, v), y(u, v), 1). The hole filler, the mesher and the
// fusion all need it per pixel per frame, and undoing distortion is an iterative solve.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "geometry/pinhole_camera.hpp"

namespace air {

class DepthRays {
 public:
  /// Throws InvalidInput naming the field when the camera is invalid.
  explicit DepthRays(const PinholeCamera& camera);

  const PinholeCamera& camera() const { return camera_; }
  int width() const { return camera_.width; }
  int height() const { return camera_.height; }
  /// Undistorted normalised coordinates (x/z, y/z) of the ray through pixel (u, v).
  float x(int u, int v) const { return xy_[index(u, v) * 2]; }
  float y(int u, int v) const { return xy_[index(u, v) * 2 + 1]; }
  /// The same by pixel index v * width + u.
  float x(std::size_t i) const { return xy_[i * 2]; }
  float y(std::size_t i) const { return xy_[i * 2 + 1]; }
  Eigen::Vector3f point(int u, int v, float z) const {
    const std::size_t i = index(u, v);
    return {xy_[i * 2] * z, xy_[i * 2 + 1] * z, z};
  }
  /// Interleaved x, y per pixel, rows of 2 * width floats.
  const float* data() const { return xy_.data(); }

 private:
  std::size_t index(int u, int v) const {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(camera_.width) +
           static_cast<std::size_t>(u);
  }
  PinholeCamera camera_;
  std::vector<float> xy_;
};

}  // namespace air
