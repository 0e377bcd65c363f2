#include "content_files/vtk_mesh_reader.hpp"

#include <vtkAlgorithm.h>
#include <vtkAppendPolyData.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkDataObjectTreeIterator.h>
#include <vtkExecutive.h>
#include <vtkGLTFReader.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkOBJReader.h>
#include <vtkPLYReader.h>
#include <vtkPolyData.h>
#include <vtkSTLReader.h>
#include <vtkTriangleFilter.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>

#include "geometry/errors.hpp"

namespace air {

namespace {

// VTK reports reader errors through events; with an observer attached it does not print them,
// and we turn the first one into a FileError instead.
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

/// The algorithm and its executive (which reports "Algorithm ... returned failure").
void observe(vtkAlgorithm* a, vtkCallbackCommand* observer) {
  for (vtkObject* o : {static_cast<vtkObject*>(a), static_cast<vtkObject*>(a->GetExecutive())}) {
    o->AddObserver(vtkCommand::ErrorEvent, observer);
    o->AddObserver(vtkCommand::WarningEvent, observer);
  }
}

std::uint32_t littleEndian32(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i)
    v |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + i])) << (8U * i);
  return v;
}

/// vtkGLTFReader's document loader reports JSON and structure errors on an internal object that
/// no observer can reach, so VTK would print them: what it would reject is checked here first.
void checkGltf(const std::string& path, bool binary) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  std::string bytes(ec ? 0U : static_cast<std::size_t>(size), '\0');
  std::ifstream in(path, std::ios::binary);
  // (istreambuf_iterator trips -Wnull-dereference inside libstdc++.)
  if (ec || !in.read(bytes.data(), static_cast<std::streamsize>(bytes.size())))
    throw FileError(path, "", "cannot be read");
  std::string text = bytes;
  if (binary) {
    // Header: magic "glTF", version, length; then the JSON chunk: length, type "JSON", data.
    if (bytes.size() < 20 || bytes.compare(0, 4, "glTF") != 0)
      throw FileError(path, "", "not a binary glTF file (no glTF header)");
    if (littleEndian32(bytes, 4) != 2) throw FileError(path, "", "only glTF 2.0 is supported");
    const std::uint32_t length = littleEndian32(bytes, 12);
    if (littleEndian32(bytes, 16) != 0x4E4F534AU || 20U + length > bytes.size())
      throw FileError(path, "", "truncated or malformed binary glTF (no JSON chunk)");
    text = bytes.substr(20, length);
  }
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw FileError(path, "", std::string("not valid glTF (its JSON does not parse): ") + e.what());
  }
  if (!doc.is_object() || !doc.contains("asset") || !doc["asset"].is_object())
    throw FileError(path, "", "not glTF 2.0 (no asset)");
  const auto& version = doc["asset"]["version"];
  if (!version.is_string() || version.get<std::string>().rfind('2', 0) != 0)
    throw FileError(path, "", "only glTF 2.0 is supported");
  if (!doc.contains("meshes") || !doc["meshes"].is_array() || doc["meshes"].empty())
    throw FileError(path, "", "holds no meshes");
  if (doc.contains("scenes")) {
    const auto& scenes = doc["scenes"];
    if (!scenes.is_array()) throw FileError(path, "scenes", "must be a list");
    for (std::size_t i = 0; i < scenes.size(); ++i)
      if (!scenes[i].is_object() || !scenes[i].contains("nodes") || !scenes[i]["nodes"].is_array())
        throw FileError(path, "scenes[" + std::to_string(i) + "]", "a scene without nodes");
  }
}

/// The leaves of a glTF reader's multiblock output (one per primitive), appended into one.
vtkSmartPointer<vtkPolyData> readGltf(const std::string& path, bool binary,
                                      vtkCallbackCommand* observer, const std::string& error) {
  checkGltf(path, binary);
  auto reader = vtkSmartPointer<vtkGLTFReader>::New();
  observe(reader, observer);
  reader->SetFileName(path.c_str());
  reader->Update();
  if (!error.empty()) throw FileError(path, "", "cannot be read: " + error);
  vtkMultiBlockDataSet* blocks = reader->GetOutput();
  if (blocks == nullptr) throw FileError(path, "", "cannot be read (no glTF scene)");
  auto append = vtkSmartPointer<vtkAppendPolyData>::New();
  observe(append, observer);
  auto it = vtkSmartPointer<vtkDataObjectTreeIterator>::Take(blocks->NewTreeIterator());
  it->VisitOnlyLeavesOn();
  int parts = 0;
  for (it->InitTraversal(); it->IsDoneWithTraversal() == 0; it->GoToNextItem()) {
    if (auto* poly = vtkPolyData::SafeDownCast(it->GetCurrentDataObject()); poly != nullptr) {
      append->AddInputData(poly);
      ++parts;
    }
  }
  if (parts == 0) throw FileError(path, "", "holds no meshes (empty glTF scene)");
  append->Update();
  return append->GetOutput();
}

}  // namespace

vtkSmartPointer<vtkPolyData> readTriangulatedMesh(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw FileError(path, "", "mesh file not found");
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });

  std::string error;
  const auto observer = errorObserver(&error);
  auto triangulate = vtkSmartPointer<vtkTriangleFilter>::New();
  observe(triangulate, observer);
  triangulate->PassVertsOff();
  triangulate->PassLinesOff();
  if (ext == ".gltf" || ext == ".glb") {
    triangulate->SetInputData(readGltf(path, ext == ".glb", observer, error));
  } else {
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
      throw FileError(path, "", "unknown mesh format (use .obj, .stl, .ply, .gltf or .glb)");
    }
    observe(reader, observer);
    triangulate->SetInputConnection(reader->GetOutputPort());
  }
  triangulate->Update();
  if (!error.empty()) throw FileError(path, "", "cannot be read: " + error);
  vtkPolyData* poly = triangulate->GetOutput();
  if (poly == nullptr || poly->GetNumberOfCells() == 0 || poly->GetPoints() == nullptr)
    throw FileError(path, "", "holds no triangles (empty, truncated or not a mesh)");
  return poly;
}

}  // namespace air
