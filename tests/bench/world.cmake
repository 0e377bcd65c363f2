# Ray-casting speed of air::sim_world (Embree): primary rays of the front depth and color cameras,
# shadow rays, world updates. Targets (2 cores): 512x424 well under 6 ms, 1920x1080 under 40 ms.
air_add_benchmark(air_bench_world SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bench_world.cpp
  LIBS air::sim_world)
target_compile_definitions(air_bench_world PRIVATE
  AIR_RESOURCE_DIR_FOR_TESTS="${AIR_SOURCE_RESOURCE_DIR}")
