# air_sim_world (air::sim_world): scene files (yaml-cpp), tessellation, mesh files (VTK readers)
# and Embree ray casting. Embree, yaml-cpp and VTK stay private: no public header includes them.
air_add_library(air_sim_world
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/scene.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/mesh_io.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/tessellation.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/world.cpp
  PUBLIC air::rig opencv_core opencv_imgcodecs
  PRIVATE embree yaml-cpp Threads::Threads
    VTK::CommonCore VTK::CommonDataModel VTK::FiltersCore VTK::FiltersGeneral VTK::IOGeometry
    VTK::IOPLY)
# Last fallback of resourceDir(): the source tree's resources/.
target_compile_definitions(air_sim_world PRIVATE
  AIR_SOURCE_RESOURCE_DIR="${AIR_SOURCE_RESOURCE_DIR}")
vtk_module_autoinit(TARGETS air_sim_world
  MODULES VTK::CommonCore VTK::CommonDataModel VTK::FiltersCore VTK::FiltersGeneral
    VTK::IOGeometry VTK::IOPLY)
