air_add_library(air_ports
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES clock.cpp
  PUBLIC air::geometry opencv_core Threads::Threads)
