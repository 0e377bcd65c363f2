# Tests of the `air` executable: they run the built binary (AIR_BINARY) as a user would.
# TIMEOUT: `calibrate all` then `eval` of six scenes took 386 s beside other tests (ctest -j2)
# on the 2-core machine, and over 600 s with a second job loading it.
air_add_test(test_app LABEL integration TIMEOUT 1200 SOURCES test_cli.cpp
  LIBS air::rig air::sim air::calibration nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)
target_compile_definitions(test_app PRIVATE AIR_BINARY="$<TARGET_FILE:air>")
target_include_directories(test_app PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/../recording")
add_dependencies(test_app air)
