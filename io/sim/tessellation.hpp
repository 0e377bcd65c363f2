#pragma once
// Triangle meshes of the scene's shapes, in their object frames, with a per-vertex surface uv in
// METRES (so a checker's squares have their metric size on every shape). Internal to
// air::sim_world; the World puts them into Embree.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "sim/scene.hpp"

namespace air::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector2f> uvs;  ///< one per vertex, metres
  std::vector<std::array<std::uint32_t, 3>> triangles;

  void append(const TriangleMesh& other);
  void transform(const Eigen::Isometry3d& a_from_b);
};

/// Largest distance between a tessellated curved surface and the true one that the tessellation
/// aims for (metres): chord sagitta for cylinders, triangle-centre depth for spheres.
constexpr double kFacetTolerance = 0.0002;

/// Segments around a circle of radius `r` whose chord sagitta stays below `tolerance`.
int circleSegments(double r, double tolerance = kFacetTolerance);

/// Plane/Sheet frame: z = 0, centred; uv = (x + w/2, y + h/2), origin at the top-left corner.
TriangleMesh tessellatePlane(double width, double height);
/// Box centred at the origin, full extents `size`; uv per face, in metres from a face corner.
TriangleMesh tessellateBox(const Eigen::Vector3d& size);
/// Capped cylinder, axis along y, centred; side uv = (arc length, y + h/2), caps uv = (x, z) + r.
TriangleMesh tessellateCylinder(double radius, double height, double tolerance = kFacetTolerance);
/// Sphere centred at the origin, poles on y; uv = (r * longitude, r * colatitude).
TriangleMesh tessellateSphere(double radius, double tolerance = kFacetTolerance);
/// Sheet grid (resolution x resolution vertices) displaced by sheetDisplacement() at time t.
TriangleMesh tessellateSheet(const Shape& sheet, double t);
/// Vertex positions of a sheet's grid at time t (same order as tessellateSheet's).
void sheetVertices(const Shape& sheet, double t, std::vector<Eigen::Vector3f>& out);
/// A person standing at the origin of the floor, "up" being `world_up` (world orientation), facing
/// personRestForward(world_up). Shaped (Person::shaped): legs and torso (an elliptic cylinder),
/// rounded shoulders, arms with hands, a neck, an ellipsoid head and a nose, in adult proportions
/// (tessellation.cpp); plain: a cylinder from the floor to height - 2 head_radius, a sphere on top.
TriangleMesh tessellatePerson(const Person& person, const Eigen::Vector3d& world_up);
/// The printed face of a board (board frame, z = 0, uv = board x, y: origin at the first inner
/// corner) and, separately, the rest of the plate (edges and back, z from 0 to thickness).
TriangleMesh tessellateBoardFace(const Board& board);
TriangleMesh tessellateBoardPlate(const Board& board);

}  // namespace air::sim
