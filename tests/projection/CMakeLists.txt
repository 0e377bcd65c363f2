# Tests of air_projection and air_projection_gl (issue 4): user-perspective projection, the
# virtual screen's fit, the rasteriser, lens pre-distortion and the CPU correction against
# analytic truth (label unit); the OpenGL renderer against the CPU one (label gl, under Xvfb).
add_library(air_projection_test_scenes STATIC ${CMAKE_CURRENT_SOURCE_DIR}/projection_scenes.cpp)
target_include_directories(air_projection_test_scenes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(air_projection_test_scenes PUBLIC air::geometry opencv_core
  PRIVATE air_warnings)

air_add_test(air_test_projection LABEL unit
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/test_off_axis_view.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_screen_fit.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_triangle_rasterizer.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_predistortion.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_cpu_correction.cpp
  LIBS air::projection air_projection_test_scenes opencv_imgproc opencv_calib3d)

# GL tests need a display: CTest runs the whole program through xvfb-run (one X server for all
# of them) rather than discovering tests one by one.
add_library(air_gl_test_context STATIC ${CMAKE_CURRENT_SOURCE_DIR}/gl_test_context.cpp)
target_include_directories(air_gl_test_context PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(air_gl_test_context PUBLIC glfw PRIVATE air_warnings)

add_executable(air_test_projection_gl ${CMAKE_CURRENT_SOURCE_DIR}/test_gl_correction.cpp)
target_link_libraries(air_test_projection_gl PRIVATE air_warnings GTest::gtest GTest::gtest_main
  air::projection_gl air_projection_test_scenes air_gl_test_context opencv_imgcodecs)
find_program(AIR_XVFB_RUN xvfb-run)
if(AIR_XVFB_RUN)
  add_test(NAME air_test_projection_gl
    COMMAND sh ${PROJECT_SOURCE_DIR}/tests/xvfb_test.sh "${AIR_XVFB_RUN}" 1280x1024x24
      $<TARGET_FILE:air_test_projection_gl>)
else()
  add_test(NAME air_test_projection_gl COMMAND air_test_projection_gl)
endif()
set_tests_properties(air_test_projection_gl PROPERTIES LABELS gl TIMEOUT 600)

# Benchmark (design.md §8): CPU correction at 1080p (target <= 60 ms on 2 cores) and the GL one
# on whatever GL the display offers (llvmpipe under xvfb-run -a).
if(AIR_BUILD_BENCHMARKS)
  add_executable(air_bench_projection ${CMAKE_CURRENT_SOURCE_DIR}/bench_projection.cpp)
  target_link_libraries(air_bench_projection PRIVATE air_warnings air::projection_gl
    air_projection_test_scenes air_gl_test_context benchmark::benchmark_main)
  set_target_properties(air_bench_projection PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bench)
endif()
