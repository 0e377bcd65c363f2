air_add_library(air_calibration
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES chessboard.cpp intrinsics_calibration.cpp motor_axis_calibration.cpp
    rear_camera_calibration.cpp projector_calibration.cpp
  PUBLIC air::rig opencv_core
  PRIVATE opencv_imgproc opencv_calib3d opencv_aruco Ceres::ceres)
# Parts written separately add their sources here.
foreach(part graycode)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake")
    include("${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake")
  endif()
endforeach()
