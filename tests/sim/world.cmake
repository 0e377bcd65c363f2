# Tests of air::sim_world: scene files, tessellation and ray casting against analytic answers.
air_add_test(test_sim_world LABEL unit
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/test_scene_load.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_scene_errors.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_world_rays.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_world_board.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_world_motion.cpp
  LIBS air::sim_world opencv_calib3d opencv_imgproc)
