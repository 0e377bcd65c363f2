air_add_library(air_rig
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES motor_axis.cpp motor_track.cpp pan_tilt_kinematics.cpp rig_calibration.cpp
  PUBLIC air::geometry air::ports
  PRIVATE opencv_core)
