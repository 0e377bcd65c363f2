# The virtual rig (design.md §6), three targets.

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
  PRIVATE air::io_content embree yaml-cpp Threads::Threads
    VTK::CommonCore VTK::CommonDataModel VTK::FiltersCore VTK::FiltersGeneral VTK::IOGeometry
    VTK::IOPLY)
# Last fallback of resourceDir(): the source tree's resources/.
target_compile_definitions(air_sim_world PRIVATE
  AIR_SOURCE_RESOURCE_DIR="${AIR_SOURCE_RESOURCE_DIR}")
vtk_module_autoinit(TARGETS air_sim_world
  MODULES VTK::CommonCore VTK::CommonDataModel VTK::FiltersCore VTK::FiltersGeneral
    VTK::IOGeometry VTK::IOPLY)

# air_sim (air::sim): the virtual rig's sensor models, light transport, servos and VirtualRig.
# Built on air_sim_world (scene and Embree World); needs it to exist.
air_add_library(air_sim
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/noise_hash.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/sensor_rays.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/depth_sensor_model.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/depth_renderer.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/projector_light.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/color_renderer.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/color_imaging.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/virtual_servo.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/factory_models.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/virtual_rig.cpp
  PUBLIC air::sim_world air::ports air::rig
  PRIVATE opencv_imgproc)

# air_sim_calibration (air::sim_calibration): the calibration wizard run hands-free on the
# virtual rig.
air_add_library(air_sim_calibration
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sim_calibration.cpp
  PUBLIC air::sim air::calibration)

# air_sim_cloud (air::sim_cloud): real organised clouds (.pcd) meshed as scene geometry
# (`air sim mesh`). PCL stays private here; only the app links it.
air_add_library(air_sim_cloud
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cloud_mesh.cpp
  PUBLIC air::sim_world
  PRIVATE ${PCL_LIBRARIES})
target_include_directories(air_sim_cloud SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
