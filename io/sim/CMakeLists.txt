# The virtual rig. Three targets:
#   air_sim_world (air::sim_world): scene files, tessellation, Embree ray casting  -> world.cmake
#   air_sim       (air::sim): sensor models, light transport, servos, VirtualRig   -> sensors.cmake
#   air_sim_calibration: the calibration wizard run hands-free on the virtual rig -> calibration.cmake
foreach(part world sensors calibration)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake")
    include("${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake")
  endif()
endforeach()
