#pragma once
// User-perspective projection (paper §3.2.2, design.md §5): Kooima's generalized off-axis
// frustum from the eye through a virtual screen, and the paper's A_user (eq. 5) as its special
// case. Matrices follow OpenGL clip space (x right, y up, z in [-w, w]); pass-1 pixels follow
// OpenCV (row 0 at the top, pixel centres at integer coordinates), so the screen's upper-left
// corner is the image's top-left corner.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "geometry/virtual_screen.hpp"

namespace air {

/// Kooima's generalized perspective projection P(l, r, b, t, n, f) · M^T · T(-eye): world to
/// clip space for an eye looking through `screen`. The screen's corners map to the NDC corners
/// (lower left -> (-1, -1)); the near and far planes are parallel to the screen.
Eigen::Matrix4d offAxisProjection(const Eigen::Vector3d& eye, const VirtualScreen& screen,
                                  double near, double far);

/// The screen's own frame: origin at the lower-left corner pa, x along vr, y along vu, z along
/// vn (towards the eye). In it the screen is the rectangle [0, width] x [0, height] of z = 0.
Eigen::Isometry3d worldFromScreen(const VirtualScreen& screen);

/// The paper's A_user (eq. 5) for an eye at `eye_in_screen` (screen frame above): maps a point of
/// that frame, homogeneous, to its central projection from the eye onto the plane z = 0, in that
/// plane's x, y (metres). Kooima's frustum is this followed by the affine map from the screen
/// rectangle to NDC (tests hold them equal).
Eigen::Matrix<double, 3, 4> userPerspectiveMatrix(const Eigen::Vector3d& eye_in_screen);

/// Pass 1's camera: the eye, the virtual screen, the image size and the clip planes, with the
/// matrices that a renderer needs. Build it with make(); the fields are kept consistent by it.
struct OffAxisView {
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();  ///< world, metres
  VirtualScreen screen;
  int width = 1920;    ///< pass-1 image, pixels
  int height = 1080;   ///< pass-1 image, pixels
  double near = 0.05;  ///< metres from the eye, along the screen normal
  double far = 100.0;  ///< metres
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();        ///< M^T · T(-eye)
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();  ///< P(l, r, b, t, n, f)

  static OffAxisView make(const Eigen::Vector3d& eye, const VirtualScreen& screen, int width,
                          int height, double near = 0.05, double far = 100.0);

  /// Empty when usable; otherwise what is wrong (screen not a rectangle, eye behind the screen
  /// plane, sizes or clip planes out of range).
  std::string invalidReason() const;

  Eigen::Matrix4d viewProjection() const { return projection * view; }
  /// World to homogeneous pass-1 pixel (u w, v w, w), w > 0 in front of the eye.
  Eigen::Matrix<double, 3, 4> pixelFromWorld() const;
  /// The pass-1 pixel where a world point appears (outside [−0.5, size − 0.5] when off-screen).
  Eigen::Vector2d project(const Eigen::Vector3d& p_world) const;
  /// True when the point lies in front of the eye (positive clip w).
  bool inFront(const Eigen::Vector3d& p_world) const;
};

}  // namespace air
