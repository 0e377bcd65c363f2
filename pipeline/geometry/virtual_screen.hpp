#pragma once
// The virtual screen of user-perspective rendering (design.md §5): a rectangle in world that
// covers the projected footprint, seen from the eye through Kooima's generalized off-axis
// frustum. Corners named as in Kooima's "Generalized Perspective Projection": pa lower left,
// pb lower right, pc upper left (as the eye sees it; "up" is the screen's up, not the image's).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace air {

struct VirtualScreen {
  Eigen::Vector3d lower_left = Eigen::Vector3d(-0.5, 0.5, 2.0);   ///< pa, world metres
  Eigen::Vector3d lower_right = Eigen::Vector3d(0.5, 0.5, 2.0);   ///< pb
  Eigen::Vector3d upper_left = Eigen::Vector3d(-0.5, -0.5, 2.0);  ///< pc

  Eigen::Vector3d right() const { return (lower_right - lower_left).normalized(); }  ///< vr
  Eigen::Vector3d up() const { return (upper_left - lower_left).normalized(); }      ///< vu
  /// vn: towards the eye that looks at the screen's front.
  Eigen::Vector3d normal() const { return right().cross(up()).normalized(); }
  double width() const { return (lower_right - lower_left).norm(); }
  double height() const { return (upper_left - lower_left).norm(); }
  Eigen::Vector3d centre() const {
    return lower_left + 0.5 * (lower_right - lower_left) + 0.5 * (upper_left - lower_left);
  }
  /// The world point at screen coordinates (s, t) in [0, 1]^2, s rightwards, t downwards from
  /// the upper-left corner (image convention: row 0 at the top).
  Eigen::Vector3d at(double s, double t) const {
    return upper_left + s * (lower_right - lower_left) - t * (upper_left - lower_left);
  }
};

}  // namespace air
