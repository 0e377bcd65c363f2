# Recordings (design.md §7): TUM RGB-D layout per camera, motors, rig.yaml and a manifest.
air_add_library(air_recording
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES format.cpp manifest.cpp recorder.cpp player.cpp
  PUBLIC air::ports air::rig opencv_core
  PRIVATE opencv_imgcodecs yaml-cpp)
