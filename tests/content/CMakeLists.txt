# Tests of air::content: the checkerboard, the panorama, pipes and their YAML layout, makeContent,
# and the demo panorama against its generator. Ground truth is worked out independently in each
# test (corners by hand, ray casts at the sphere, analytic centrelines).

# The demo panorama's generator (resources/content/make_demo_panorama.cpp): OpenCV only.
add_executable(air_make_demo_panorama ${AIR_SOURCE_RESOURCE_DIR}/content/make_demo_panorama.cpp)
target_link_libraries(air_make_demo_panorama PRIVATE air_warnings opencv_core opencv_imgproc
  opencv_imgcodecs)

air_add_test(air_test_content LABEL unit
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/test_checker.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_panorama.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_pipes.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_layout_file.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_make_content.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_demo_panorama.cpp
  LIBS air::content opencv_imgcodecs opencv_imgproc)
target_include_directories(air_test_content PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(air_test_content PRIVATE
  AIR_MAKE_DEMO_PANORAMA="$<TARGET_FILE:air_make_demo_panorama>")
add_dependencies(air_test_content air_make_demo_panorama)

# Tests of air::io_content (io/content_files): mesh files through VTK (tests/data/content), the
# shipped layout.
if(TARGET air_io_content)
  air_add_test(air_test_io_content LABEL unit
    SOURCES
      ${CMAKE_CURRENT_SOURCE_DIR}/test_mesh_files.cpp
      ${CMAKE_CURRENT_SOURCE_DIR}/test_layout_scene.cpp
    LIBS air::io_content)
  target_include_directories(air_test_io_content PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()

# Per-frame and load costs of each content kind (scripts/run-benchmarks finds it in tests/bench).
if(AIR_BUILD_BENCHMARKS AND TARGET air_io_content)
  add_executable(air_bench_content ${CMAKE_CURRENT_SOURCE_DIR}/bench_content.cpp)
  target_link_libraries(air_bench_content PRIVATE air_warnings air::io_content
    benchmark::benchmark_main)
  target_compile_definitions(air_bench_content PRIVATE
    AIR_RESOURCE_DIR_FOR_TESTS="${AIR_SOURCE_RESOURCE_DIR}")
  set_target_properties(air_bench_content PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bench)
endif()
