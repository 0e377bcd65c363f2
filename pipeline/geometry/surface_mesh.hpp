#pragma once
// A triangle mesh of the sensed surface, in world coordinates: what the surface stage
// (pipeline/depth) produces and the distortion correction (pipeline/projection) renders from the
// projector. Plain arrays so the CPU rasteriser and the OpenGL renderer read them directly.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace air {

struct SurfaceMesh {
  std::vector<Eigen::Vector3f> vertices;       ///< world, metres
  std::vector<Eigen::Vector3i> triangles;      ///< indices into vertices, counter-clockwise
  std::vector<std::uint8_t> filled;            ///< per vertex: 1 when it came from hole filling
  std::int64_t timestamp_ns = 0;               ///< capture time of the depth it came from

  bool empty() const { return triangles.empty(); }
  void clear() {
    vertices.clear();
    triangles.clear();
    filled.clear();
  }
};

}  // namespace air
