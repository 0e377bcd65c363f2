air_add_library(air_geometry
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES pinhole_camera.cpp axis_rotation.cpp pose.cpp errors.cpp depth_correction.cpp
  PUBLIC Eigen3::Eigen opencv_core
  PRIVATE opencv_calib3d)
