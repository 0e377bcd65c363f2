#include "content_files/content_loader.hpp"

#include "content/layout_scene.hpp"
#include "content/pipe_layout.hpp"
#include "content_files/content_mesh_file.hpp"
#include "geometry/errors.hpp"

namespace air {

ContentScene loadLayoutScene(const std::string& layout_path, const PipeMeshOptions& options) {
  const PipeLayout layout = loadPipeLayout(layout_path);
  std::vector<ContentMesh> files;
  files.reserve(layout.meshes.size());
  for (std::size_t i = 0; i < layout.meshes.size(); ++i) {
    try {
      files.push_back(readContentMesh(layout.meshes[i].file));
    } catch (const FileError& e) {
      // Name both: the layout's field that asked for the file, and what is wrong with it.
      throw FileError(layout_path, "meshes[" + std::to_string(i) + "].file", e.what());
    }
  }
  return makeLayoutScene(layout, files, options);
}

ContentAssets loadContentAssets(ContentKind kind, const std::string& file,
                                const std::string& resource_dir) {
  const std::string path = file.empty() ? shippedContentFile(kind, resource_dir) : file;
  ContentAssets assets;
  switch (kind) {
    case ContentKind::Checker:
      break;
    case ContentKind::Panorama:
      assets.panorama = PanoramaContent::load(path);
      break;
    case ContentKind::Pipes:
      assets.layout = loadLayoutScene(path);
      break;
  }
  return assets;
}

}  // namespace air
