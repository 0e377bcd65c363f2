#include "sim/mesh_io.hpp"

#include <vtkCellType.h>
#include <vtkIdList.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include "content_files/vtk_mesh_reader.hpp"
#include "geometry/errors.hpp"

namespace air::sim {

TriangleMesh loadMeshFile(const std::string& path, double scale) {
  // The reading (format by extension, VTK errors as FileError, triangulation) is shared with
  // io/content_files's content meshes.
  const vtkSmartPointer<vtkPolyData> poly = readTriangulatedMesh(path);

  TriangleMesh m;
  auto ids = vtkSmartPointer<vtkIdList>::New();
  for (vtkIdType c = 0; c < poly->GetNumberOfCells(); ++c) {
    if (poly->GetCellType(c) != VTK_TRIANGLE) continue;
    // The vtkIdList overload: the inline pointer one trips -Wnull-dereference inside VTK.
    poly->GetCellPoints(c, ids);
    if (ids->GetNumberOfIds() != 3) continue;
    Eigen::Vector3d p[3];
    for (int k = 0; k < 3; ++k) {
      double x[3];
      poly->GetPoint(ids->GetId(k), x);
      p[k] = scale * Eigen::Vector3d(x[0], x[1], x[2]);
    }
    if (!p[0].allFinite() || !p[1].allFinite() || !p[2].allFinite())
      throw FileError(path, "", "holds non-finite vertex coordinates");
    const Eigen::Vector3d normal = (p[1] - p[0]).cross(p[2] - p[0]);
    if (normal.norm() < 1e-14) continue;  // degenerate: no surface to hit
    // Box mapping: project onto the plane of the dominant normal axis (metric uv).
    int axis = 0;
    normal.cwiseAbs().maxCoeff(&axis);
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    for (int k = 0; k < 3; ++k) {
      m.vertices.push_back(p[k].cast<float>());
      m.uvs.emplace_back(static_cast<float>(p[k][u]), static_cast<float>(p[k][v]));
    }
    m.triangles.push_back({base, base + 1, base + 2});
  }
  if (m.triangles.empty()) throw FileError(path, "", "holds no (non-degenerate) triangles");
  return m;
}

}  // namespace air::sim
