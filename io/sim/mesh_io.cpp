#include "sim/mesh_io.hpp"

#include <vtkCallbackCommand.h>
#include <vtkCellType.h>
#include <vtkCommand.h>
#include <vtkIdList.h>
#include <vtkOBJReader.h>
#include <vtkPLYReader.h>
#include <vtkPolyData.h>
#include <vtkPolyDataAlgorithm.h>
#include <vtkSTLReader.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "geometry/errors.hpp"

namespace air::sim {

namespace {

// VTK reports reader errors through events; with an observer attached it does not print them
// (nothing prints from io/), and we turn them into a FileError instead.
void recordError(vtkObject*, unsigned long, void* client, void* call) {
  auto* message = static_cast<std::string*>(client);
  if (message->empty() && call != nullptr) *message = static_cast<const char*>(call);
}

vtkSmartPointer<vtkCallbackCommand> errorObserver(std::string* message) {
  auto cb = vtkSmartPointer<vtkCallbackCommand>::New();
  cb->SetCallback(recordError);
  cb->SetClientData(message);
  return cb;
}

}  // namespace

TriangleMesh loadMeshFile(const std::string& path, double scale) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw FileError(path, "", "mesh file not found");
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });

  std::string error;
  const auto observer = errorObserver(&error);
  vtkSmartPointer<vtkPolyDataAlgorithm> reader;
  if (ext == ".obj") {
    auto r = vtkSmartPointer<vtkOBJReader>::New();
    r->SetFileName(path.c_str());
    reader = r;
  } else if (ext == ".stl") {
    auto r = vtkSmartPointer<vtkSTLReader>::New();
    r->SetFileName(path.c_str());
    reader = r;
  } else if (ext == ".ply") {
    if (vtkPLYReader::CanReadFile(path.c_str()) == 0)
      throw FileError(path, "", "not a readable PLY file");
    auto r = vtkSmartPointer<vtkPLYReader>::New();
    r->SetFileName(path.c_str());
    reader = r;
  } else {
    throw FileError(path, "", "unknown mesh format (use .obj, .stl or .ply)");
  }
  reader->AddObserver(vtkCommand::ErrorEvent, observer);
  reader->AddObserver(vtkCommand::WarningEvent, observer);
  auto triangulate = vtkSmartPointer<vtkTriangleFilter>::New();
  triangulate->AddObserver(vtkCommand::ErrorEvent, observer);
  triangulate->AddObserver(vtkCommand::WarningEvent, observer);
  triangulate->PassVertsOff();
  triangulate->PassLinesOff();
  triangulate->SetInputConnection(reader->GetOutputPort());
  triangulate->Update();
  if (!error.empty()) throw FileError(path, "", "cannot be read: " + error);
  vtkPolyData* poly = triangulate->GetOutput();
  if (poly == nullptr || poly->GetNumberOfCells() == 0 || poly->GetPoints() == nullptr)
    throw FileError(path, "", "holds no triangles (empty, truncated or not a mesh)");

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
