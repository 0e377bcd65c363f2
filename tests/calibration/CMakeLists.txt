air_add_test(air_test_calibration LABEL unit
  SOURCES test_motor_axes.cpp test_intrinsics.cpp test_projector_rear.cpp test_wizard.cpp synthetic_views.cpp
  LIBS air::calibration opencv_calib3d opencv_imgproc)
set(AIR_CALIBRATION_PARTS graycode CACHE STRING "Separately written calibration parts to build")
foreach(part ${AIR_CALIBRATION_PARTS})
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake")
    include("${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake")
  endif()
endforeach()
