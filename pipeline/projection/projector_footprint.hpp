#pragma once
// The projected footprint (design.md §5): the part of the sensed surface that the projector's
// frustum reaches. The virtual screen of pass 1 must cover it as the eye sees it.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "geometry/pinhole_camera.hpp"
#include "geometry/surface_mesh.hpp"

namespace air {

/// World points that bound the surface inside the projector's frustum: the mesh vertices inside
/// it, and where triangles cross it, the corners of the triangle clipped to it (so a wall of two
/// large triangles yields the four corner rays' hits). The frustum is the ideal pinhole's,
/// widened to cover the whole image when the lens distorts; points nearer than `near` (metres)
/// are left out. Occlusion is ignored, which only makes the footprint larger.
std::vector<Eigen::Vector3d> projectorFootprint(const SurfaceMesh& mesh,
                                                const PinholeCamera& projector,
                                                const Eigen::Isometry3d& world_from_projector,
                                                double near = 0.05);

}  // namespace air
