#pragma once
// Mesh files (OBJ, STL, PLY) through VTK's readers, triangulated. Internal to air::sim_world.
#include <string>

#include "sim/tessellation.hpp"

namespace air::sim {

/// Reads `path` (by extension: .obj, .stl, .ply), triangulates it and scales it by `scale`.
/// Every triangle gets its own three vertices with a uv in metres projected onto the plane of
/// its dominant normal axis (box mapping), so patterns keep their metric size.
/// Throws air::FileError naming the file when it cannot be read or holds no triangles.
TriangleMesh loadMeshFile(const std::string& path, double scale);

}  // namespace air::sim
