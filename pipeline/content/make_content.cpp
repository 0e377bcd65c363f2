#include "content/make_content.hpp"

#include <filesystem>

#include "geometry/errors.hpp"

namespace air {

const char* toString(ContentKind kind) {
  switch (kind) {
    case ContentKind::Checker:
      return "checker";
    case ContentKind::Panorama:
      return "panorama";
    case ContentKind::Pipes:
      return "pipes";
  }
  return "?";
}

ContentKind contentKindFromString(const std::string& name) {
  for (const ContentKind k : {ContentKind::Checker, ContentKind::Panorama, ContentKind::Pipes})
    if (name == toString(k)) return k;
  throw InvalidInput("unknown content '" + name + "' (known: checker, panorama, pipes)");
}

std::string shippedContentFile(ContentKind kind, const std::string& resource_dir) {
  const std::filesystem::path dir = std::filesystem::path(resource_dir) / "content";
  switch (kind) {
    case ContentKind::Checker:
      return {};
    case ContentKind::Panorama:
      return (dir / "demo_panorama.jpg").string();
    case ContentKind::Pipes:
      return (dir / "pipes_demo.yaml").string();
  }
  return {};
}

ContentScene makeContent(ContentKind kind, const ContentAssets& assets,
                         const ContentOptions& options, const Eigen::Vector3d& eye,
                         const VirtualScreen& screen) {
  switch (kind) {
    case ContentKind::Checker:
      return makeCheckerContent(screen, options.checker).scene;
    case ContentKind::Panorama:
      if (!assets.panorama) throw InvalidInput("panorama content: no panorama image loaded");
      return assets.panorama->scene(eye, options.world_up, options.panorama);
    case ContentKind::Pipes:
      if (assets.layout.meshes.empty())
        throw InvalidInput("pipes content: no layout loaded (or it holds no meshes)");
      return assets.layout;
  }
  throw InvalidInput("unknown content kind");
}

}  // namespace air
