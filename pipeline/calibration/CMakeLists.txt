air_add_library(air_calibration
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES chessboard.cpp board_geometry.cpp intrinsics_calibration.cpp motor_axis_calibration.cpp
    rear_camera_calibration.cpp projector_calibration.cpp depth_color_calibration.cpp
    wizard.cpp calibration_steps.cpp rig_comparison.cpp
    graycode_patterns.cpp graycode_capture.cpp graycode_decoder.cpp graycode_result.cpp
    graycode_calibration.cpp graycode_step.cpp
  PUBLIC air::rig opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_aruco opencv_structured_light
    Ceres::ceres)
