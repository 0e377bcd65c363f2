# Tests of air::sim_world: scene files, tessellation and ray casting against analytic answers.
air_add_test(test_sim_world LABEL unit
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/test_scene_load.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_scene_errors.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_world_rays.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_world_board.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_world_motion.cpp
  LIBS air::sim_world air::calibration opencv_calib3d opencv_imgproc)

# Tests of air::sim: sensor models, light transport, servos and the VirtualRig, each against
# the figures of /work/shared/sensors.md or the scene's ground truth.
air_add_test(test_sim_sensors LABEL unit
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/test_sensor_depth_noise.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_sensor_dropouts.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_sensor_rays.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_light_projector.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_servo_motion.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_virtual_rig_frames.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_imperfections.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_color_imaging.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_depth_errors.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_projector_imperfections.cpp
  LIBS air::sim opencv_imgproc opencv_imgcodecs)

# The Kinect 360 model against the real Kinect frames in tests/data/kinect-real (PCL reads them).
air_add_test(test_sim_real_data LABEL integration
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_real_data_kinect.cpp
  LIBS air::sim opencv_imgproc ${PCL_LIBRARIES})
target_include_directories(test_sim_real_data SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# `air sim mesh`'s mesher (air::sim_cloud) on a real Kinect frame of tests/data/kinect-real.
air_add_test(test_sim_cloud_mesh LABEL unit
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_cloud_mesh.cpp
  LIBS air::sim_cloud ${PCL_LIBRARIES})
target_include_directories(test_sim_cloud_mesh SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
