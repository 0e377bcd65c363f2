# Reports for people: PNG plots drawn with OpenCV and markdown tables.
air_add_library(air_report
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES plot.cpp calibration_report.cpp
  PUBLIC air::calibration opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs)
