#include "content_files/content_mesh_file.hpp"

#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataNormals.h>

#include <Eigen/Geometry>
#include <cmath>

#include "content_files/vtk_mesh_reader.hpp"
#include "geometry/errors.hpp"

namespace air {

namespace {

float srgbToLinear(double byte) {
  const double c = byte / 255.0;
  return static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

}  // namespace

ContentMesh readContentMesh(const std::string& path, const MeshFileOptions& options) {
  vtkSmartPointer<vtkPolyData> poly = readTriangulatedMesh(path);
  if (options.normals) {
    if (!(options.feature_angle_deg >= 0.0 && options.feature_angle_deg <= 180.0))
      throw InvalidInput("mesh file options: feature_angle_deg must be in [0, 180]");
    auto normals = vtkSmartPointer<vtkPolyDataNormals>::New();
    normals->SetInputData(poly);
    normals->ComputePointNormalsOn();
    normals->ComputeCellNormalsOff();
    normals->SetFeatureAngle(options.feature_angle_deg);
    normals->SplittingOn();
    normals->ConsistencyOn();
    normals->AutoOrientNormalsOff();  // needs closed manifolds; files need not be
    normals->Update();
    poly = normals->GetOutput();
  }

  ContentMesh mesh;
  const vtkIdType count = poly->GetNumberOfPoints();
  mesh.positions.reserve(static_cast<std::size_t>(count));
  for (vtkIdType i = 0; i < count; ++i) {
    double x[3];
    poly->GetPoint(i, x);
    const Eigen::Vector3d p(x[0], x[1], x[2]);
    if (!p.allFinite()) throw FileError(path, "", "holds non-finite vertex coordinates");
    mesh.positions.emplace_back(p.cast<float>());
  }
  vtkPointData* data = poly->GetPointData();
  if (vtkDataArray* n = options.normals ? data->GetNormals() : nullptr; n != nullptr) {
    mesh.normals.reserve(mesh.positions.size());
    for (vtkIdType i = 0; i < count; ++i) {
      double v[3];
      n->GetTuple(i, v);
      mesh.normals.emplace_back(Eigen::Vector3d(v[0], v[1], v[2]).normalized().cast<float>());
    }
  }
  // Per-vertex colours as PLY stores them: 8-bit RGB or RGBA scalars.
  if (vtkDataArray* c = data->GetScalars();
      c != nullptr && c->GetDataType() == VTK_UNSIGNED_CHAR &&
      (c->GetNumberOfComponents() == 3 || c->GetNumberOfComponents() == 4)) {
    mesh.colors.reserve(mesh.positions.size());
    for (vtkIdType i = 0; i < count; ++i)
      mesh.colors.emplace_back(srgbToLinear(c->GetComponent(i, 0)),
                               srgbToLinear(c->GetComponent(i, 1)),
                               srgbToLinear(c->GetComponent(i, 2)));
  }

  auto ids = vtkSmartPointer<vtkIdList>::New();
  for (vtkIdType c = 0; c < poly->GetNumberOfCells(); ++c) {
    if (poly->GetCellType(c) != VTK_TRIANGLE) continue;
    // The vtkIdList overload: the inline pointer one trips -Wnull-dereference inside VTK.
    poly->GetCellPoints(c, ids);
    if (ids->GetNumberOfIds() != 3) continue;
    const Eigen::Vector3i t(static_cast<int>(ids->GetId(0)), static_cast<int>(ids->GetId(1)),
                            static_cast<int>(ids->GetId(2)));
    const Eigen::Vector3f& a = mesh.positions[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3f& b = mesh.positions[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3f& d = mesh.positions[static_cast<std::size_t>(t[2])];
    if ((b - a).cross(d - a).squaredNorm() <= 0.0F) continue;  // degenerate: nothing to draw
    mesh.triangles.push_back(t);
  }
  if (mesh.triangles.empty()) throw FileError(path, "", "holds no (non-degenerate) triangles");
  return mesh;
}

}  // namespace air
