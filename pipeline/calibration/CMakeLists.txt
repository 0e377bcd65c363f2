air_add_library(air_calibration
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES chessboard.cpp intrinsics_calibration.cpp motor_axis_calibration.cpp
    rear_camera_calibration.cpp projector_calibration.cpp
    wizard.cpp calibration_steps.cpp rig_comparison.cpp
  PUBLIC air::rig opencv_core
  PRIVATE opencv_imgproc opencv_calib3d opencv_aruco Ceres::ceres)
# Parts written separately add their sources here.
set(AIR_CALIBRATION_PARTS graycode CACHE STRING "Separately written calibration parts to build")
foreach(part ${AIR_CALIBRATION_PARTS})
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake")
    include("${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake")
  endif()
endforeach()
