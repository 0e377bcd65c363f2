#pragma once
// The pipe application's ContentScene from a PipeLayout: swept pipes plus placed mesh files.
// The files themselves are read in io/content_files (VTK); this only places what was read.
#include <vector>

#include "content/content_scene.hpp"
#include "content/pipe_layout.hpp"
#include "content/pipe_mesh.hpp"

namespace air {

/// Colour of a placed mesh when neither its file nor its placement gives one (linear RGB).
inline const Eigen::Vector3f kDefaultMeshColor(0.7F, 0.7F, 0.7F);

/// A mesh as read from its file (file units, file frame) moved into world: scaled, rotated and
/// translated; normals rotated. Colours: the placement's when it gives one, else the file's,
/// else kDefaultMeshColor. Texture and uv are dropped (placed meshes are coloured).
ContentMesh placeMesh(const ContentMesh& in_file, const MeshPlacement& placement);

/// One mesh per pipe (in layout order), then one per mesh file; `mesh_files[i]` is what was read
/// from layout.meshes[i].file. Throws InvalidInput when a pipe is invalid or the counts differ.
ContentScene makeLayoutScene(const PipeLayout& layout, const std::vector<ContentMesh>& mesh_files,
                             const PipeMeshOptions& options = {});

}  // namespace air
