#pragma once
// Shared by the tests that read the real Kinect frames of tests/data/kinect-real (tests/depth,
// tests/sim): the intrinsics of an organised point cloud, recovered from the cloud itself.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>

#include "geometry/pinhole_camera.hpp"

namespace air::test {

/// Least squares of u = fx x/z + cx and v = fy y/z + cy over every valid point.
inline PinholeCamera recoverIntrinsics(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  double su = 0, sx = 0, sxx = 0, sxu = 0, sv = 0, sy = 0, syy = 0, syv = 0, n = 0;
  for (int v = 0; v < static_cast<int>(cloud.height); ++v)
    for (int u = 0; u < static_cast<int>(cloud.width); ++u) {
      const pcl::PointXYZ& p = cloud.at(u, v);
      if (!std::isfinite(p.z) || p.z <= 0.0f) continue;
      const double x = static_cast<double>(p.x / p.z), y = static_cast<double>(p.y / p.z);
      n += 1;
      su += u;
      sx += x;
      sxx += x * x;
      sxu += x * u;
      sv += v;
      sy += y;
      syy += y * y;
      syv += y * v;
    }
  PinholeCamera c;
  c.width = static_cast<int>(cloud.width);
  c.height = static_cast<int>(cloud.height);
  c.fx = (n * sxu - sx * su) / (n * sxx - sx * sx);
  c.cx = (su - c.fx * sx) / n;
  c.fy = (n * syv - sy * sv) / (n * syy - sy * sy);
  c.cy = (sv - c.fy * sy) / n;
  return c;
}

}  // namespace air::test
