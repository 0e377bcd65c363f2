air_add_test(air_test_calibration LABEL unit
  SOURCES test_motor_axes.cpp test_intrinsics.cpp test_projector_rear.cpp test_wizard.cpp synthetic_views.cpp
  LIBS air::calibration opencv_calib3d opencv_imgproc)

# Gray-code projector calibration: tests on synthetic captures, and its benchmark.
air_add_test(air_test_graycode LABEL unit
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_graycode.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_graycode_capture.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/graycode_synth.cpp ${CMAKE_CURRENT_SOURCE_DIR}/synthetic_views.cpp
  LIBS air::calibration opencv_imgproc opencv_imgcodecs opencv_calib3d)
target_include_directories(air_test_graycode PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

if(AIR_BUILD_BENCHMARKS)
  add_executable(air_bench_graycode ${CMAKE_CURRENT_SOURCE_DIR}/bench_graycode.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/graycode_synth.cpp)
  target_include_directories(air_bench_graycode PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(air_bench_graycode PRIVATE air_warnings air::calibration opencv_imgproc
    benchmark::benchmark_main)
  set_target_properties(air_bench_graycode PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bench)
endif()
