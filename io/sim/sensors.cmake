# air_sim (air::sim): the virtual rig's sensor models, light transport, servos and VirtualRig.
# Built on air_sim_world (scene and Embree World); needs it to exist.
if(NOT TARGET air_sim_world)
  message(STATUS "air_sim: air_sim_world is not defined yet; skipping the virtual rig")
  return()
endif()
air_add_library(air_sim
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/noise_hash.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/sensor_rays.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/depth_sensor_model.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/depth_renderer.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/projector_light.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/color_renderer.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/virtual_servo.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/virtual_rig.cpp
  PUBLIC air::sim_world air::ports air::rig
  PRIVATE opencv_imgproc)
