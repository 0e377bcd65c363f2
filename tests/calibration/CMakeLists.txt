air_add_test(air_test_calibration LABEL unit
  SOURCES test_motor_axes.cpp test_intrinsics.cpp synthetic_views.cpp
  LIBS air::calibration opencv_calib3d opencv_imgproc)
