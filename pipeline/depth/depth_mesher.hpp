#pragma once
// Meshes a depth image on its pixel grid (design.md §5 "Surface"): two triangles per 2x2 quad
// of measured pixels (one when a corner is missing), none across a depth discontinuity
// (DepthDiscontinuity between any two corners of the triangle) or when the triangle is seen
// almost edge-on. The quad is split along its diagonal of smaller depth difference, so a crease
// or an edge along the diagonal is kept. Vertices are unprojected with the camera's model
// (distortion included, through DepthRays) and mapped to world by the transform given.
//
// Triangles wind counter-clockwise seen from the camera that measured them: the right-hand
// normal (v1 - v0) x (v2 - v0) points towards that camera.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "depth/depth_discontinuity.hpp"
#include "depth/depth_rays.hpp"
#include "geometry/surface_mesh.hpp"

namespace air {

struct MeshOptions {
  /// Grid step in pixels: 1 meshes every pixel, 2 every second pixel of every second row (a
  /// quarter of the triangles, for speed).
  int step = 1;
  DepthDiscontinuity edges;
  /// Triangles closer than this to edge-on (angle between the triangle and the ray to its
  /// centre) are dropped; 0 = no such test. Off by default: the depth test already drops them
  /// below ~4 degrees (see DepthDiscontinuity), this is for a looser `edges`.
  double min_grazing_deg = 0.0;

  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;
};

class DepthMesher {
 public:
  /// Throws InvalidInput naming the field when the options are invalid.
  DepthMesher(std::shared_ptr<const DepthRays> rays, MeshOptions options = {});
  explicit DepthMesher(const PinholeCamera& camera, MeshOptions options = {});

  /// Meshes `depth` (CV_32FC1 of the camera's size, 0 = no measurement) into `mesh` (its
  /// buffers are reused). `filled` (CV_8UC1, nonzero = came from hole filling) sets the vertices'
  /// flags; empty = none filled. Keeps mesh.timestamp_ns. Throws InvalidInput naming the input
  /// when an image has the wrong type or size. Deterministic whatever the number of threads.
  /// Not for concurrent calls on one mesher (it reuses its scratch buffers).
  void mesh(const cv::Mat& depth, const cv::Mat& filled, const Eigen::Isometry3d& world_from_camera,
            SurfaceMesh& mesh);
  SurfaceMesh mesh(const cv::Mat& depth, const cv::Mat& filled = cv::Mat(),
                   const Eigen::Isometry3d& world_from_camera = Eigen::Isometry3d::Identity());

  const MeshOptions& options() const { return options_; }

 private:
  bool facesCamera(const SurfaceMesh& mesh, const int corner[4], int t,
                   const Eigen::Vector3f& camera_centre) const;

  std::shared_ptr<const DepthRays> rays_;
  MeshOptions options_;
  bool grazing_test_ = false;
  float sin2_grazing_ = 0.0f;
  // Scratch reused from frame to frame: vertex index per grid point, triangle bits per quad.
  std::vector<int> index_;
  std::vector<std::uint8_t> codes_;
};

/// One-off meshing (builds the camera's ray table each call: use DepthMesher for a stream).
SurfaceMesh meshDepth(const cv::Mat& depth, const PinholeCamera& camera,
                      const MeshOptions& options = {},
                      const Eigen::Isometry3d& world_from_camera = Eigen::Isometry3d::Identity());

}  // namespace air
