# air_sim_calibration (air::sim_calibration): the calibration wizard run hands-free on the
# virtual rig.
if(NOT TARGET air_sim)
  return()
endif()
air_add_library(air_sim_calibration
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sim_calibration.cpp
  PUBLIC air::sim air::calibration)
