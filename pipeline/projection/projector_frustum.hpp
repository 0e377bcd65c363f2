#pragma once
// Pass 2's projection: an ideal pinhole (OpenCV intrinsics, pixel centres at integers, row 0 at
// the top) as an OpenGL clip-space matrix, so both renderers rasterise the same pixels.
#include <Eigen/Core>

#include "geometry/pinhole_camera.hpp"

namespace air {

/// Clip coordinates of a point in the camera's frame (x right, y down, z forward): clip w = z,
/// NDC x = 2 (u + 0.5) / W - 1 and NDC y = 1 - 2 (v + 0.5) / H for the pixel (u, v) the
/// pinhole (distortion ignored) projects it to, depth from -1 at `near` to 1 at `far`.
Eigen::Matrix4d clipFromCamera(const PinholeCamera& camera, double near, double far);

}  // namespace air
