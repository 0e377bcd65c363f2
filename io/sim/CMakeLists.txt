# The virtual rig. Two targets:
#   air_sim_world (air::sim_world): scene files, tessellation, Embree ray casting  -> world.cmake
#   air_sim       (air::sim): sensor models, light transport, servos, VirtualRig   -> sensors.cmake
foreach(part world sensors)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake")
    include("${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake")
  endif()
endforeach()
