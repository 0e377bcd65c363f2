#pragma once
// Real RGB-D captures as scene geometry (`air sim mesh`, issue 15): an organised point cloud
// (.pcd, as a Kinect delivers it; invalid pixels NaN) meshed along its pixel grid with PCL's
// organised fast mesh, levelled on its supporting table and written as a PLY mesh that a scene's
// `type: mesh` shape reads. PCL stays private to air::sim_cloud: no header includes it.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/tessellation.hpp"

namespace air::sim {

/// An organised cloud: width x height points, row by row; an invalid point is NaN.
struct OrganisedCloud {
  std::string file;
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> points;
  /// One per point where the file has a `label` field (mOSD: 0 invalid, 1-9 the table, 20 and
  /// up the objects); empty otherwise.
  std::vector<std::uint32_t> labels;

  [[nodiscard]] bool hasLabels() const { return !labels.empty(); }
  [[nodiscard]] int validPoints() const;
};

/// Reads an organised .pcd. Throws air::FileError naming the file when it is missing, cannot be
/// read, is not organised (height 1) or holds no valid point.
OrganisedCloud loadOrganisedCloud(const std::string& path);

struct CloudMeshOptions {
  /// What is meshed: every valid point, or (needs labels) the objects (label >= 20) and the part
  /// of the table under and around them (`table_margin_m`).
  enum class Keep { All, Objects };
  Keep keep = Keep::All;
  double table_margin_m = 0.05;
  /// Triangle size in pixels (PCL's triangle pixel size): 1 meshes every pixel; 2 keeps a
  /// quarter of the vertices, still a few mm apart at a Kinect's 1 m.
  int step_px = 2;
  /// Edge-preserving smoothing of the depth along the pixel grid before meshing (bilateral:
  /// Gaussian over `smooth_sigma_px` pixels and `smooth_sigma_m` of depth difference; each
  /// point moves along its own ray). A Kinect 360's depth comes in steps of about 3 mm at 1 m
  /// (1/8 px of disparity) with ~1.5 mm of noise on them: a scene that scales the capture up
  /// would scale those terraces into the object's surface. 6 mm keeps every edge between
  /// objects (centimetres) sharp. 0 leaves the depth as captured.
  double smooth_sigma_px = 3.0;
  double smooth_sigma_m = 0.006;
  /// An edge within this angle of the camera's ray through it is not a surface but a depth jump
  /// or the veil of mixed pixels a Kinect leaves between an object's silhouette and what lies
  /// behind it: it is not meshed (PCL's shadow-edge test). 12 degrees keeps surfaces up to 78
  /// degrees from facing the camera, beyond where a Kinect still measures them.
  double veil_angle_deg = 12.0;
  /// Connected pieces of fewer triangles than this are dropped: flying pixels and crumbs of the
  /// veil that no object has.
  int min_piece_triangles = 50;
  /// Level the mesh on the table: the table plane (RANSAC, PCL) becomes y = 0 with up = -y (AIR's
  /// scene convention, as meshes/vase.ply), the camera's view direction along the table is +z,
  /// and the objects' centre is at x = z = 0. Without it the mesh stays in the camera's frame.
  bool level = true;
  /// RANSAC inlier distance for the table plane, metres (a few sigma of a Kinect's noise at 1 m).
  double table_inlier_m = 0.01;
};

struct CloudMeshReport {
  int valid_points = 0;
  int kept_points = 0;    ///< points meshed (objects and table, or all)
  int object_points = 0;  ///< label >= 20 (0 without labels)
  int table_points = 0;   ///< kept points on the table plane
  int vertices = 0;       ///< of the written mesh (unused points dropped)
  int triangles = 0;
  int pieces_dropped = 0;       ///< small connected pieces left out (min_piece_triangles)
  double table_tilt_deg = 0.0;  ///< angle between the camera's axis and the table plane
  /// Extent of the objects (or of everything kept) in the levelled frame: x, height above the
  /// table (-y), z; metres.
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();
};

struct CloudMesh {
  TriangleMesh mesh;  ///< uvs left empty: a scene's mesh shape maps its texture itself
  CloudMeshReport report;
};

/// Meshes `cloud`. Throws air::InvalidInput (naming the file) when `Keep::Objects` is asked of a
/// cloud without labels or without objects, when no table plane is found for `level`, or when
/// nothing is left to mesh.
CloudMesh meshOrganisedCloud(const OrganisedCloud& cloud, const CloudMeshOptions& options);

/// Writes `mesh` as a binary little-endian PLY (vertex x y z float, face list uchar int), with
/// `comment` lines in its header. Throws air::FileError naming the file when it cannot be
/// written; never leaves a partial file at `path`.
void savePly(const std::string& path, const TriangleMesh& mesh,
             const std::vector<std::string>& comments = {});

}  // namespace air::sim
