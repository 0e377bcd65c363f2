# air_io_content (air::io_content): content meshes from files through VTK's readers (OBJ, STL,
# PLY, glTF), and the loaders of each content kind's assets. VTK stays private except in
# vtk_mesh_reader.hpp, which only sources include (io/sim's mesh obstacles share it). The folder
# is not io/content: "content/..." includes name pipeline/content, and scripts/check-layers
# treats an io folder's name as an upper layer for pipeline/.
air_add_library(air_io_content
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/vtk_mesh_reader.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/content_mesh_file.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/content_loader.cpp
  PUBLIC air::content VTK::CommonCore
  PRIVATE nlohmann_json::nlohmann_json VTK::CommonDataModel VTK::CommonExecutionModel
    VTK::FiltersCore VTK::FiltersGeneral VTK::IOGeometry VTK::IOPLY)
vtk_module_autoinit(TARGETS air_io_content
  MODULES VTK::CommonCore VTK::CommonDataModel VTK::FiltersCore VTK::FiltersGeneral
    VTK::IOGeometry VTK::IOPLY)
