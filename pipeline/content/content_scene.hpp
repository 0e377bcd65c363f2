#pragma once
// What an application shows, as the renderers of pass 1 draw it (design.md §5): textured or
// coloured triangle meshes in world coordinates. The checkerboard is a textured quad on the
// virtual screen, the panorama a textured sphere around the eye, pipes coloured meshes. Both
// the CPU reference renderer and the OpenGL renderer (pipeline/projection) take this.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace air {

struct ContentMesh {
  std::vector<Eigen::Vector3f> positions;  ///< world, metres
  std::vector<Eigen::Vector3i> triangles;  ///< indices into positions
  /// Per-vertex texture coordinates in [0, 1] (u right, v down, as image columns and rows);
  /// empty when the mesh is coloured.
  std::vector<Eigen::Vector2f> uv;
  /// Per-vertex linear RGB in [0, 1]; used when `texture` < 0.
  std::vector<Eigen::Vector3f> colors;
  /// Per-vertex unit normals (world) for simple shading; empty = unlit.
  std::vector<Eigen::Vector3f> normals;
  int texture = -1;  ///< index into ContentScene::textures, or -1
};

struct ContentScene {
  std::vector<ContentMesh> meshes;
  std::vector<cv::Mat> textures;  ///< 8-bit BGR images
  /// Background where no mesh covers a pixel of pass 1 (BGR, 0..255).
  cv::Scalar background = cv::Scalar(0, 0, 0);
  std::string name;
};

}  // namespace air
