# air_live (air::live): one frame of the live pipeline (design.md §5) from the stages of
# pipeline/depth, tracking, content and projection. No devices, no threads of its own beyond
# running the head stage beside the surface stage.
air_add_library(air_live
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES frame_pipeline.cpp
  PUBLIC air::depth air::tracking air::content air::projection air::rig opencv_core
  PRIVATE opencv_imgproc Threads::Threads)
