# Tests of the `air` executable: they run the built binary (AIR_BINARY) as a user would.
# TIMEOUT: `calibrate all` then `eval` of six scenes takes 7-8 minutes alone on the 2-core
# machine, and CI runs another test beside it.
air_add_test(test_app LABEL integration TIMEOUT 1200 SOURCES test_cli.cpp
  LIBS air::rig air::sim nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)
target_compile_definitions(test_app PRIVATE AIR_BINARY="$<TARGET_FILE:air>")
target_include_directories(test_app PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/../recording")
add_dependencies(test_app air)
