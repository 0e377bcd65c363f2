# Google Benchmark programs (design.md §8): every air_bench_* executable here lands in
# <build>/tests/bench/, where scripts/run-benchmarks finds and runs them (`make bench`).
#
# air_add_benchmark(<air_bench_name> SOURCES ... LIBS ...): one program, linked with
# benchmark::benchmark_main (each source holds BENCHMARK(...) registrations only).
function(air_add_benchmark name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE air_warnings benchmark::benchmark_main ${A_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
endfunction()

# The virtual rig's sensors: one depth frame, one 1080p colour frame with projector light.
air_add_benchmark(air_bench_sim SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bench_sim_sensors.cpp
  LIBS air::sim)

# Ray-casting speed of air::sim_world (Embree): primary rays of the front depth and color cameras,
# shadow rays, world updates. Targets (2 cores): 512x424 well under 6 ms, 1920x1080 under 40 ms.
air_add_benchmark(air_bench_world SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bench_world.cpp
  LIBS air::sim_world)
target_compile_definitions(air_bench_world PRIVATE
  AIR_RESOURCE_DIR_FOR_TESTS="${AIR_SOURCE_RESOURCE_DIR}")

# `air_benchmarks` builds every benchmark program; `run_benchmarks` builds and runs them all
# through scripts/run-benchmarks (JSON and medians in <build>/bench-results).
get_property(air_bench_targets DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
list(FILTER air_bench_targets INCLUDE REGEX "^air_bench_")
set(AIR_BENCHMARK_TARGETS ${air_bench_targets} CACHE INTERNAL "Google Benchmark programs")
add_custom_target(air_benchmarks DEPENDS ${air_bench_targets})
add_custom_target(run_benchmarks
  COMMAND "${CMAKE_SOURCE_DIR}/scripts/run-benchmarks" "${CMAKE_BINARY_DIR}"
          "${CMAKE_BINARY_DIR}/bench-results"
  DEPENDS ${air_bench_targets}
  WORKING_DIRECTORY "${CMAKE_BINARY_DIR}"
  USES_TERMINAL
  COMMENT "Running ${air_bench_targets}")
