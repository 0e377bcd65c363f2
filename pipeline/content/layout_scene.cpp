#include "content/layout_scene.hpp"

#include "geometry/errors.hpp"

namespace air {

ContentMesh placeMesh(const ContentMesh& in_file, const MeshPlacement& placement) {
  if (!(placement.scale > 0.0)) throw InvalidInput("mesh placement: scale must be positive");
  ContentMesh out;
  out.triangles = in_file.triangles;
  out.positions.reserve(in_file.positions.size());
  const Eigen::Isometry3d& t = placement.world_from_mesh;
  for (const Eigen::Vector3f& p : in_file.positions)
    out.positions.emplace_back((t * (placement.scale * p.cast<double>())).cast<float>());
  const Eigen::Matrix3f rot = t.linear().cast<float>();
  out.normals.reserve(in_file.normals.size());
  for (const Eigen::Vector3f& n : in_file.normals) out.normals.push_back((rot * n).normalized());
  if (placement.color || in_file.colors.size() != in_file.positions.size()) {
    out.colors.assign(out.positions.size(), placement.color.value_or(kDefaultMeshColor));
  } else {
    out.colors = in_file.colors;
  }
  return out;
}

ContentScene makeLayoutScene(const PipeLayout& layout, const std::vector<ContentMesh>& mesh_files,
                             const PipeMeshOptions& options) {
  if (mesh_files.size() != layout.meshes.size())
    throw InvalidInput("layout '" + layout.name + "': " + std::to_string(layout.meshes.size()) +
                       " mesh placements but " + std::to_string(mesh_files.size()) +
                       " meshes read");
  ContentScene scene;
  scene.name = layout.name;
  for (const PipeSpec& pipe : layout.pipes) scene.meshes.push_back(makePipeMesh(pipe, options));
  for (std::size_t i = 0; i < mesh_files.size(); ++i)
    scene.meshes.push_back(placeMesh(mesh_files[i], layout.meshes[i]));
  return scene;
}

}  // namespace air
