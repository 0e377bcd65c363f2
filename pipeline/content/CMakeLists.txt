# air_content (air::content): what applications show, as pass 1 draws it (design.md §5): the
# evaluation checkerboard, 360-degree panoramas, pipe layouts. yaml-cpp stays private (only
# yaml_field.hpp includes it, and no public header includes that).
air_add_library(air_content
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/checker_content.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/panorama_content.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/pipe_layout.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/pipe_mesh.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/layout_scene.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/make_content.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/yaml_field.cpp
  PUBLIC air::geometry Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs yaml-cpp)
