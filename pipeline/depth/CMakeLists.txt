# air_depth (air::depth): the surface stage (design.md §5 "Surface"): depth filtering, hole
# filling, fusion of earlier pan/tilt views, meshing on the pixel grid, the mesh to world.
# OpenCV only (core, imgproc): no PCL here, so its headers stay out of every includer.
air_add_library(air_depth
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/depth_checks.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/depth_discontinuity.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/depth_rays.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/depth_filter.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/hole_filler.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/depth_mesher.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/surface_fusion.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/surface_stage.cpp
  PUBLIC air::geometry air::ports air::rig opencv_core
  PRIVATE opencv_imgproc)
# The per-pixel loops are written branch-free to vectorise; GCC vectorises them at -O3 only.
target_compile_options(air_depth PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
