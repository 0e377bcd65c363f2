#pragma once
// Mesh files through VTK's readers, shared by io/sim (the virtual rig's mesh obstacles) and
// io/content_files (placed content meshes). Include only from sources: it exposes VTK types.
#include <vtkSmartPointer.h>

#include <string>

class vtkPolyData;

namespace air {

/// Reads `path` by extension (.obj, .stl, .ply, .gltf, .glb; any case) and triangulates it
/// (vertices and lines dropped). A glTF file's scene is flattened with its node transforms
/// applied. Reader errors do not print (nothing prints from io/); they come back as FileError
/// naming the file: missing, unknown format, unreadable, or holding no polygons.
vtkSmartPointer<vtkPolyData> readTriangulatedMesh(const std::string& path);

}  // namespace air
