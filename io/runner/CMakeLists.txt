# air_runner (air::runner): the live loop and the paper's evaluation on the virtual rig
# (`air run --sim`, `air eval`), and the correction renderer with its own GL context.
air_add_library(air_runner
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES sim_run.cpp sim_evaluation.cpp eval_report.cpp projector_window.cpp live_run.cpp
  PUBLIC air::live air::eval air::sim
  PRIVATE air::calibration air::devices air::projection_gl air::report glfw PkgConfig::EPOXY OpenGL::GL opencv_imgcodecs
    opencv_imgproc)
