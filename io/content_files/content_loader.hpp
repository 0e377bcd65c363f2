#pragma once
// Loads what a content kind needs from files: the panorama image, or the pipe layout with its
// mesh files read through VTK (pipeline/content parses, io/content_files reads the meshes).
#include <string>

#include "content/make_content.hpp"
#include "content/pipe_mesh.hpp"

namespace air {

/// The layout file's ContentScene: its pipes swept, its mesh files read (readContentMesh) and
/// placed. Throws FileError naming the layout file and field, or the mesh file.
ContentScene loadLayoutScene(const std::string& layout_path, const PipeMeshOptions& options = {});

/// The assets of `kind` from `file` (the panorama image, the layout YAML; ignored for the
/// checker). An empty `file` takes the shipped demo under `resource_dir`.
ContentAssets loadContentAssets(ContentKind kind, const std::string& file,
                                const std::string& resource_dir = {});

}  // namespace air
