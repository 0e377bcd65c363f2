# Tests of air::depth (the surface stage) and of air::rig's MotorTrack.

# On synthetic depth images with exact answers.
air_add_test(air_test_depth LABEL unit
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/test_motor_track.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_depth_filter.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_hole_filler.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_depth_mesher.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_surface_errors.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_surface_correction.cpp
  LIBS air::depth opencv_imgproc)

# On the real Kinect frames in tests/data/kinect-real (PCL reads them and finds the
# table plane).
air_add_test(air_test_depth_real LABEL integration
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_surface_real.cpp
  LIBS air::depth opencv_imgproc ${PCL_LIBRARIES})
target_include_directories(air_test_depth_real SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

if(NOT AIR_PIPELINE_ONLY)
  # On the virtual rig, against its ground truth.
  air_add_test(air_test_depth_sim LABEL integration
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_surface_sim.cpp
    LIBS air::depth air::sim opencv_imgproc)

  if(AIR_BUILD_BENCHMARKS)
    add_executable(air_bench_depth ${CMAKE_CURRENT_SOURCE_DIR}/bench_depth.cpp)
    target_link_libraries(air_bench_depth PRIVATE air_warnings air::depth air::sim
      benchmark::benchmark_main)
    target_compile_definitions(air_bench_depth PRIVATE
      AIR_RESOURCE_DIR_FOR_TESTS="${AIR_SOURCE_RESOURCE_DIR}")
    set_target_properties(air_bench_depth PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bench)
  endif()
endif()
