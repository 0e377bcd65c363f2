#include "projection/virtual_screen_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/errors.hpp"

namespace air {

std::string ScreenFitOptions::invalidReason() const {
  if (!(margin >= 0.0) || !std::isfinite(margin)) return "margin must be finite and >= 0";
  if (!(aspect >= 0.0) || !std::isfinite(aspect)) return "aspect must be finite and >= 0";
  return {};
}

VirtualScreen fitVirtualScreen(const Eigen::Vector3d& eye,
                               const std::vector<Eigen::Vector3d>& footprint,
                               const Eigen::Vector3d& up_hint, const ScreenFitOptions& options) {
  if (const std::string why = options.invalidReason(); !why.empty())
    throw InvalidInput("fitVirtualScreen: options." + why);
  if (footprint.empty()) throw InvalidInput("fitVirtualScreen: the footprint has no points");
  if (up_hint.norm() < 1e-12) throw InvalidInput("fitVirtualScreen: up hint is zero");

  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : footprint) {
    const Eigen::Vector3d d = p - eye;
    const double n = d.norm();
    if (n < 1e-9) throw InvalidInput("fitVirtualScreen: a footprint point coincides with the eye");
    axis += d / n;
  }
  if (axis.norm() < 1e-9)
    throw InvalidInput("fitVirtualScreen: the footprint surrounds the eye (no mean direction)");
  axis.normalize();

  // Up: the hint made perpendicular to the axis; the screen normal vn points at the eye.
  const Eigen::Vector3d vn = -axis;
  Eigen::Vector3d vu = up_hint - up_hint.dot(axis) * axis;
  if (vu.norm() < 1e-6 * up_hint.norm()) {
    // Looking along the hint: any perpendicular up will do; take the most stable one.
    const Eigen::Vector3d other =
        std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    vu = other - other.dot(axis) * axis;
  }
  vu.normalize();
  const Eigen::Vector3d vr = vu.cross(vn);  // right-handed (vr, vu, vn)

  double depth = 0.0;
  for (const Eigen::Vector3d& p : footprint) {
    const double along = (p - eye).dot(axis);
    if (!(along > 1e-6 * (p - eye).norm()))
      throw InvalidInput(
          "fitVirtualScreen: a footprint point is not in front of the eye (90 degrees or more "
          "off the mean viewing direction)");
    depth += along;
  }
  depth /= static_cast<double>(footprint.size());

  // Central projection of each point onto the plane at `depth` along the axis.
  double xmin = std::numeric_limits<double>::max(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (const Eigen::Vector3d& p : footprint) {
    const Eigen::Vector3d d = p - eye;
    const Eigen::Vector3d q = d * (depth / d.dot(axis));
    const double x = q.dot(vr), y = q.dot(vu);
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
    ymin = std::min(ymin, y);
    ymax = std::max(ymax, y);
  }
  double w = xmax - xmin, h = ymax - ymin;
  // A single point or a line still needs an area; 1 mm at least.
  const double min_size = std::max(1e-3, 1e-3 * depth);
  if (w < min_size) {
    xmin -= 0.5 * (min_size - w);
    w = min_size;
  }
  if (h < min_size) {
    ymin -= 0.5 * (min_size - h);
    h = min_size;
  }
  xmin -= options.margin * w;
  ymin -= options.margin * h;
  w *= 1.0 + 2.0 * options.margin;
  h *= 1.0 + 2.0 * options.margin;
  if (options.aspect > 0.0) {
    if (w / h < options.aspect) {
      const double grow = options.aspect * h - w;
      xmin -= 0.5 * grow;
      w += grow;
    } else {
      const double grow = w / options.aspect - h;
      ymin -= 0.5 * grow;
      h += grow;
    }
  }
  const Eigen::Vector3d c = eye + depth * axis;
  VirtualScreen s;
  s.lower_left = c + xmin * vr + ymin * vu;
  s.lower_right = s.lower_left + w * vr;
  s.upper_left = s.lower_left + h * vu;
  return s;
}

}  // namespace air
