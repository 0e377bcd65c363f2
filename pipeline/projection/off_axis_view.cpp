#include "projection/off_axis_view.hpp"

#include <cmath>
#include <sstream>

namespace air {

namespace {

// Kooima's frustum extents at the near plane.
Eigen::Matrix4d frustum(const Eigen::Vector3d& eye, const VirtualScreen& screen, double n,
                        double f) {
  const Eigen::Vector3d vr = screen.right();
  const Eigen::Vector3d vu = screen.up();
  const Eigen::Vector3d vn = screen.normal();
  const Eigen::Vector3d va = screen.lower_left - eye;
  const Eigen::Vector3d vb = screen.lower_right - eye;
  const Eigen::Vector3d vc = screen.upper_left - eye;
  const double d = -vn.dot(va);
  const double l = vr.dot(va) * n / d;
  const double r = vr.dot(vb) * n / d;
  const double b = vu.dot(va) * n / d;
  const double t = vu.dot(vc) * n / d;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2.0 * n / (r - l);
  p(0, 2) = (r + l) / (r - l);
  p(1, 1) = 2.0 * n / (t - b);
  p(1, 2) = (t + b) / (t - b);
  p(2, 2) = -(f + n) / (f - n);
  p(2, 3) = -2.0 * f * n / (f - n);
  p(3, 2) = -1.0;
  return p;
}

Eigen::Matrix4d viewMatrix(const Eigen::Vector3d& eye, const VirtualScreen& screen) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = screen.right().transpose();
  m.block<1, 3>(1, 0) = screen.up().transpose();
  m.block<1, 3>(2, 0) = screen.normal().transpose();
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.block<3, 1>(0, 3) = -eye;
  return m * t;
}

}  // namespace

Eigen::Matrix4d offAxisProjection(const Eigen::Vector3d& eye, const VirtualScreen& screen,
                                  double near, double far) {
  return frustum(eye, screen, near, far) * viewMatrix(eye, screen);
}

Eigen::Isometry3d worldFromScreen(const VirtualScreen& screen) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = screen.right();
  t.linear().col(1) = screen.up();
  t.linear().col(2) = screen.normal();
  t.translation() = screen.lower_left;
  return t;
}

Eigen::Matrix<double, 3, 4> userPerspectiveMatrix(const Eigen::Vector3d& e) {
  Eigen::Matrix<double, 3, 4> a;
  a << -e.z(), 0.0, e.x(), 0.0,  //
      0.0, -e.z(), e.y(), 0.0,   //
      0.0, 0.0, 1.0, -e.z();
  return a;
}

OffAxisView OffAxisView::make(const Eigen::Vector3d& eye, const VirtualScreen& screen, int width,
                              int height, double near, double far) {
  OffAxisView v;
  v.eye = eye;
  v.screen = screen;
  v.width = width;
  v.height = height;
  v.near = near;
  v.far = far;
  v.view = viewMatrix(eye, screen);
  v.projection = frustum(eye, screen, near, far);
  return v;
}

std::string OffAxisView::invalidReason() const {
  std::ostringstream s;
  if (width <= 0 || height <= 0) {
    s << "pass-1 size " << width << "x" << height << " must be positive";
    return s.str();
  }
  if (!(near > 0.0) || !(far > near) || !std::isfinite(far))
    return "clip planes must satisfy 0 < near < far (near " + std::to_string(near) + ", far " +
           std::to_string(far) + ")";
  const Eigen::Vector3d across = screen.lower_right - screen.lower_left;
  const Eigen::Vector3d up = screen.upper_left - screen.lower_left;
  if (!across.allFinite() || !up.allFinite() || !eye.allFinite())
    return "virtual screen corners and eye must be finite";
  if (across.norm() < 1e-9 || up.norm() < 1e-9) return "virtual screen has a zero-length edge";
  // Kooima's frustum assumes a rectangle; a parallelogram would shear the image silently.
  if (std::abs(across.normalized().dot(up.normalized())) > 1e-6)
    return "virtual screen is not a rectangle (edges pa-pb and pa-pc are not perpendicular)";
  const double d = screen.normal().dot(eye - screen.lower_left);
  if (!(d > near)) {
    s << "eye is " << d << " m in front of the virtual screen's plane; it must be further than"
      << " the near plane (" << near << " m) on the side its normal points to";
    return s.str();
  }
  return {};
}

Eigen::Matrix<double, 3, 4> OffAxisView::pixelFromWorld() const {
  const Eigen::Matrix4d c = viewProjection();
  Eigen::Matrix<double, 3, 4> h;
  // Viewport: u = (x/w + 1) W/2 - 0.5, v = (1 - y/w) H/2 - 0.5, kept homogeneous.
  h.row(0) = 0.5 * width * c.row(0) + (0.5 * width - 0.5) * c.row(3);
  h.row(1) = -0.5 * height * c.row(1) + (0.5 * height - 0.5) * c.row(3);
  h.row(2) = c.row(3);
  return h;
}

Eigen::Vector2d OffAxisView::project(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3d h = pixelFromWorld() * p_world.homogeneous();
  return h.head<2>() / h.z();
}

bool OffAxisView::inFront(const Eigen::Vector3d& p_world) const {
  return (viewProjection() * p_world.homogeneous()).w() > 0.0;
}

}  // namespace air
