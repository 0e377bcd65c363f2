#include "projection/projector_frustum.hpp"

namespace air {

Eigen::Matrix4d clipFromCamera(const PinholeCamera& c, double near, double far) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = 2.0 * c.fx / c.width;
  m(0, 2) = 2.0 * (c.cx + 0.5) / c.width - 1.0;
  m(1, 1) = -2.0 * c.fy / c.height;
  m(1, 2) = 1.0 - 2.0 * (c.cy + 0.5) / c.height;
  m(2, 2) = (far + near) / (far - near);
  m(2, 3) = -2.0 * far * near / (far - near);
  m(3, 2) = 1.0;
  return m;
}

}  // namespace air
