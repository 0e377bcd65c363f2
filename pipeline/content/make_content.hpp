#pragma once
// The application's content for one frame (design.md §5, pass 1's input): the checkerboard on
// the virtual screen, the panorama around the eye, or the pipe layout fixed in world.
#include <Eigen/Core>
#include <optional>
#include <string>

#include "content/checker_content.hpp"
#include "content/content_scene.hpp"
#include "content/panorama_content.hpp"
#include "geometry/virtual_screen.hpp"

namespace air {

enum class ContentKind { Checker, Panorama, Pipes };

const char* toString(ContentKind kind);  ///< "checker", "panorama", "pipes"
/// The inverse of toString; throws InvalidInput naming the known kinds.
ContentKind contentKindFromString(const std::string& name);
/// The shipped demo file of a kind in a resource folder (e.g. <dir>/content/pipes_demo.yaml);
/// "" for the checker, which needs none.
std::string shippedContentFile(ContentKind kind, const std::string& resource_dir);

struct ContentOptions {
  CheckerOptions checker;
  PanoramaOptions panorama;
  Eigen::Vector3d world_up = Eigen::Vector3d(0, -1, 0);  ///< RigCalibration::world_up
};

/// What a kind needs loaded once (io/content_files's loadContentAssets reads the files).
struct ContentAssets {
  std::optional<PanoramaContent> panorama;  ///< for ContentKind::Panorama
  ContentScene layout;                      ///< for ContentKind::Pipes: already in world
};

/// This frame's scene. The checker follows `screen`, the panorama is centred on `eye`, the
/// layout ignores both. Throws InvalidInput when the kind's asset is missing or an option is
/// invalid.
ContentScene makeContent(ContentKind kind, const ContentAssets& assets,
                         const ContentOptions& options, const Eigen::Vector3d& eye,
                         const VirtualScreen& screen);

}  // namespace air
