# The paper's evaluation metric: checkerboard corner dislocation (§4).
air_add_library(air_eval
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES corner_dislocation.cpp
  PUBLIC air::geometry opencv_core
  PRIVATE opencv_imgproc opencv_calib3d)
