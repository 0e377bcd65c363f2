#include "projection/correction_renderer.hpp"

#include <cmath>

namespace air {

std::string CorrectionOptions::invalidReason() const {
  for (int c = 0; c < 3; ++c)
    if (!(background[c] >= 0.0 && background[c] <= 255.0))
      return "options.background: channels must lie in 0..255";
  if (!(projector_near > 0.0) || !(projector_far > projector_near) || !std::isfinite(projector_far))
    return "options.projector_near/projector_far: need 0 < near < far";
  if (!(ambient >= 0.0 && ambient <= 1.0)) return "options.ambient: must lie in [0, 1]";
  return {};
}

std::string CorrectionInputs::invalidReason() const {
  if (content == nullptr) return "content: no ContentScene given";
  if (surface == nullptr) return "surface: no SurfaceMesh given";
  if (const std::string why = view.invalidReason(); !why.empty()) return "view: " + why;
  if (const std::string why = projector.invalidReason(); !why.empty()) return "projector: " + why;
  if (std::string why = options.invalidReason(); !why.empty()) return why;
  if (!world_from_projector.matrix().allFinite()) return "world_from_projector: not finite";
  const int nv = static_cast<int>(surface->vertices.size());
  for (const Eigen::Vector3i& t : surface->triangles)
    if (t.minCoeff() < 0 || t.maxCoeff() >= nv)
      return "surface.triangles: an index is outside the " + std::to_string(nv) + " vertices";
  for (std::size_t m = 0; m < content->meshes.size(); ++m) {
    const ContentMesh& mesh = content->meshes[m];
    const std::string where = "content.meshes[" + std::to_string(m) + "]";
    const std::size_t n = mesh.positions.size();
    const int ni = static_cast<int>(n);
    for (const Eigen::Vector3i& t : mesh.triangles)
      if (t.minCoeff() < 0 || t.maxCoeff() >= ni)
        return where + ".triangles: an index is outside the " + std::to_string(n) + " positions";
    if (mesh.texture >= 0) {
      if (mesh.texture >= static_cast<int>(content->textures.size()))
        return where + ".texture: index " + std::to_string(mesh.texture) + " but the scene has " +
               std::to_string(content->textures.size()) + " textures";
      const cv::Mat& tex = content->textures[mesh.texture];
      if (tex.empty() || tex.type() != CV_8UC3)
        return where + ".texture: texture " + std::to_string(mesh.texture) +
               " must be a non-empty 8-bit BGR image";
      if (mesh.uv.size() != n) return where + ".uv: textured meshes need one uv per position";
    } else if (!mesh.colors.empty() && mesh.colors.size() != n) {
      return where + ".colors: one colour per position, or none";
    }
    if (!mesh.normals.empty() && mesh.normals.size() != n)
      return where + ".normals: one normal per position, or none";
  }
  for (int c = 0; c < 3; ++c)
    if (!(content->background[c] >= 0.0 && content->background[c] <= 255.0))
      return "content.background: channels must lie in 0..255";
  return {};
}

}  // namespace air
