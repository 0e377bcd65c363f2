air_add_test(air_test_calibration LABEL unit
  SOURCES test_motor_axes.cpp test_intrinsics.cpp test_projector_rear.cpp test_wizard.cpp
    test_charuco.cpp test_depth_color.cpp test_rig_comparison.cpp synthetic_views.cpp
  LIBS air::calibration opencv_calib3d opencv_imgproc opencv_aruco)

# Gray-code projector calibration: tests on synthetic captures, and its benchmark.
air_add_test(air_test_graycode LABEL unit
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_graycode.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_graycode_capture.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_graycode_step.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/graycode_synth.cpp ${CMAKE_CURRENT_SOURCE_DIR}/synthetic_views.cpp
  LIBS air::calibration opencv_imgproc opencv_imgcodecs opencv_calib3d)
target_include_directories(air_test_graycode PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

if(AIR_BUILD_BENCHMARKS)
  add_executable(air_bench_graycode ${CMAKE_CURRENT_SOURCE_DIR}/bench_graycode.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/graycode_synth.cpp)
  target_include_directories(air_bench_graycode PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(air_bench_graycode PRIVATE air_warnings air::calibration opencv_imgproc opencv_imgcodecs
    benchmark::benchmark_main)
  set_target_properties(air_bench_graycode PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bench)
  if(NOT AIR_PIPELINE_ONLY)
    # The CLI run as a user runs it, for its time and peak memory as a process of its own.
    target_compile_definitions(air_bench_graycode PRIVATE AIR_CLI_FOR_BENCH="$<TARGET_FILE:air>")
    add_dependencies(air_bench_graycode air)
  endif()
endif()

# The calibration scene's boards against the projector and cameras (geometry only, no rendering),
# and the benchmark of every step's solve from virtual-rig captures: they need the virtual rig.
if(NOT AIR_PIPELINE_ONLY)
  air_add_test(air_test_calibration_scene LABEL unit
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_calibration_scene.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_projected_corners.cpp
    LIBS air::sim_calibration)
  if(AIR_BUILD_BENCHMARKS)
    add_executable(air_bench_calibration ${CMAKE_CURRENT_SOURCE_DIR}/bench_calibration.cpp)
    target_link_libraries(air_bench_calibration PRIVATE air_warnings air::sim_calibration
      benchmark::benchmark_main)
    target_compile_definitions(air_bench_calibration PRIVATE
      AIR_RESOURCE_DIR_FOR_BENCH="${AIR_SOURCE_RESOURCE_DIR}")
    set_target_properties(air_bench_calibration PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bench)
  endif()
endif()
