#pragma once
// Pipes as swept tubes: rings of vertices along the centreline with outward normals, bends as
// arcs tangent to the runs they join, and optional end caps.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "content/content_scene.hpp"
#include "content/pipe_layout.hpp"

namespace air {

struct PipeMeshOptions {
  int sides = 24;                  ///< vertices per ring (>= 3)
  double max_bend_step_deg = 7.5;  ///< the largest angle between rings on a bend (> 0, <= 45)

  /// Empty when valid; otherwise "field: reason".
  std::string invalidReason() const;
};

/// A ring's centre on the pipe's centreline with its frame: `tangent` along the pipe, `side`
/// and tangent x side spanning the ring (transported without twist through bends).
struct CentrelinePoint {
  Eigen::Vector3d position;
  Eigen::Vector3d tangent;
  Eigen::Vector3d side;
  double arc_length = 0.0;  ///< from the pipe's start, metres
  int segment = 0;          ///< index of the segment it ends (0 for the start ring)
};

/// The centreline at the rings' centres: the start, then every bend step and segment end.
/// Throws InvalidInput when the pipe or the options are invalid.
std::vector<CentrelinePoint> pipeCentreline(const PipeSpec& pipe,
                                            const PipeMeshOptions& options = {});

/// The tube: rings of `sides` vertices (shared where segments meet, so the surface is closed
/// along the pipe), per-vertex outward normals and the pipe's colour, outward front faces; caps
/// with their own vertices and normals along -tangent (start) and +tangent (end).
ContentMesh makePipeMesh(const PipeSpec& pipe, const PipeMeshOptions& options = {});

}  // namespace air
