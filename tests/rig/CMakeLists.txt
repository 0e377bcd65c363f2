air_add_test(air_test_geometry LABEL unit SOURCES test_axis_rotation.cpp test_pinhole_camera.cpp
  test_depth_correction.cpp
  LIBS air::geometry opencv_calib3d)
air_add_test(air_test_rig LABEL unit SOURCES test_kinematics.cpp test_rig_calibration.cpp
  LIBS air::rig opencv_calib3d)
