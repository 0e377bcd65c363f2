#pragma once
// Scenes for the projection tests and benchmark, with their analytic truth: flat walls, boxes, a
// Kinect v2 depth-grid mesh of a wall with a box, a projector with lens shift and distortion,
// content quads on the virtual screen.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>

#include "content/content_scene.hpp"
#include "geometry/pinhole_camera.hpp"
#include "geometry/surface_mesh.hpp"
#include "geometry/virtual_screen.hpp"

namespace air::test {

/// A projector with the lens shift of real ones (principal point near the bottom edge), throw
/// ratio 1.5 and, when `distorted`, a few pixels of radial and tangential distortion.
PinholeCamera testProjector(int width, int height, bool distorted);
/// Near the front camera, tilted up a little: world_from_projector.
Eigen::Isometry3d testWorldFromProjector();
/// The user behind the rig, a little to the side and above it (world).
Eigen::Vector3d testEye();

/// The plane z = `z` (normal -z, facing the rig), `w` x `h` metres centred on the axis, split
/// into n x n quads.
SurfaceMesh wallMesh(double z, double w, double h, int n = 1);
/// Appends the six faces of an axis-aligned box.
void addBox(SurfaceMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

/// The analytic scene the grid mesh samples: a wall at z = 2.5 m and a box in front of it.
struct WallWithBox {
  double wall_z = 2.5;
  Eigen::Vector3d box_lo = Eigen::Vector3d(-0.3, -0.8, 1.9);
  Eigen::Vector3d box_hi = Eigen::Vector3d(0.25, -0.35, 2.5);
  /// Nearest hit along origin + t dir (t > 0), or nothing.
  std::optional<double> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;
};
/// What the surface stage makes of a Kinect v2 frame (512 x 424) of `scene` seen from
/// `world_from_front`: a grid mesh, two triangles per pixel quad, not bridging depth jumps over
/// 5 cm; about 430k triangles.
SurfaceMesh kinectGridMesh(const WallWithBox& scene, const Eigen::Isometry3d& world_from_front);

/// A chessboard of `inner_cols` x `inner_rows` inner corners, `square` px squares, white margin.
cv::Mat chessboardTexture(int inner_cols, int inner_rows, int square, int margin);
/// The texture position (pixels, centres at integers) of inner corner (i, j).
Eigen::Vector2d chessboardCorner(int i, int j, int square, int margin);

/// A quad on `screen` covering screen coordinates [s0, s1] x [t0, t1] (VirtualScreen::at),
/// showing texture 0 = `texture` with uv (0, 0) at (s0, t0).
ContentScene screenQuad(const VirtualScreen& screen, const cv::Mat& texture, double s0 = 0.0,
                        double t0 = 0.0, double s1 = 1.0, double t1 = 1.0);

/// Intersection of a ray with the plane n·x = d; nothing when parallel or behind.
std::optional<Eigen::Vector3d> hitPlane(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                        const Eigen::Vector3d& n, double d);

}  // namespace air::test
