# Tests of air_tracking (issue 4). Unit tests run on exact synthetic depth (synthetic_rear.*) and
# need only the pipeline; integration tests run the virtual rig's scenes (resources/scenes/
# tracking_*.yaml) against its truth.
air_add_test(air_test_tracking LABEL unit
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_tracking_units.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/synthetic_rear.cpp
  LIBS air::tracking)
target_include_directories(air_test_tracking PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

if(NOT AIR_PIPELINE_ONLY)
  add_library(air_tracking_test_sim STATIC ${CMAKE_CURRENT_SOURCE_DIR}/tracking_sim.cpp)
  target_include_directories(air_tracking_test_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(air_tracking_test_sim PUBLIC air::tracking air::sim PRIVATE air_warnings)
  air_add_test(air_test_tracking_sim LABEL integration
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_head_tracking_sim.cpp
    LIBS air_tracking_test_sim)
endif()

# Speed of the head stage (target: one rear frame <= 5 ms median on 2 cores).
if(AIR_BUILD_BENCHMARKS AND NOT AIR_PIPELINE_ONLY)
  add_executable(air_bench_tracking ${CMAKE_CURRENT_SOURCE_DIR}/bench_tracking.cpp)
  target_link_libraries(air_bench_tracking PRIVATE air_warnings air::tracking air::sim
    benchmark::benchmark_main)
  set_target_properties(air_bench_tracking PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bench)
endif()
