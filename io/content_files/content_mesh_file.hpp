#pragma once
// Content meshes from files (OBJ, STL, PLY, glTF) through VTK's readers, for the pipe layout's
// placed meshes and anything else an application shows.
#include <string>

#include "content/content_scene.hpp"

namespace air {

struct MeshFileOptions {
  /// Per-vertex normals for shading (VTK's vtkPolyDataNormals). Vertices on edges sharper than
  /// feature_angle_deg are split so flat faces stay flat (a cube gets 24 vertices, not 8).
  bool normals = true;
  double feature_angle_deg = 30.0;
};

/// The file's triangles in its own units and frame (MeshPlacement places them). Colours: the
/// file's per-vertex RGB(A) bytes when it has them (as in coloured PLY; sRGB, linearised),
/// else none. Textures and materials are not read. Throws FileError naming the file when it is
/// missing, of an unknown format, unreadable, holds no triangles or non-finite coordinates.
ContentMesh readContentMesh(const std::string& path, const MeshFileOptions& options = {});

}  // namespace air
