# Tests of air::console (widgets/console): settings, placement, script and engine without a
# window (unit / integration), and the real console windows under Xvfb (gui).
air_add_test(air_test_console LABEL unit
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_console_parts.cpp
  LIBS air::console air::sim opencv_imgproc)
target_include_directories(air_test_console PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/../recording")

add_executable(air_test_console_gui ${CMAKE_CURRENT_SOURCE_DIR}/test_console_gui.cpp)
target_link_libraries(air_test_console_gui PRIVATE air_warnings GTest::gtest GTest::gtest_main
  air::console air::sim air::sim_calibration air::calibration air::runner nlohmann_json::nlohmann_json opencv_imgcodecs
  opencv_imgproc)
target_compile_definitions(air_test_console_gui PRIVATE
  AIR_AIR_EXE="$<TARGET_FILE:air>" AIR_RESOURCE_DIR_FOR_TESTS="${AIR_SOURCE_RESOURCE_DIR}")
add_dependencies(air_test_console_gui air)
# Each group runs as its own CTest test, under an X server of its own (xvfb-run -a): the two
# hands-free calibrations take minutes each.
find_program(AIR_XVFB_RUN_CONSOLE xvfb-run)
set(air_console_gui_groups
  "views:-*HandsFree*:*GrayCode*"
  "wizard:*HandsFree*"
  "graycode:*GrayCode*")
foreach(group ${air_console_gui_groups})
  string(REPLACE ":" ";" parts "${group}")
  list(GET parts 0 name)
  # Everything after the first colon. Not REGEX REPLACE "^[^:]*:": CMake matches "^" again after
  # each replacement, which stripped the views group's negative pattern too (it ran *GrayCode*).
  string(FIND "${group}" ":" colon)
  math(EXPR colon "${colon} + 1")
  string(SUBSTRING "${group}" ${colon} -1 filter)
  if(AIR_XVFB_RUN_CONSOLE)
    add_test(NAME air_test_console_gui_${name}
      COMMAND sh ${PROJECT_SOURCE_DIR}/tests/xvfb_test.sh "${AIR_XVFB_RUN_CONSOLE}" 1920x1080x24
        $<TARGET_FILE:air_test_console_gui> --gtest_filter=${filter})
  else()
    add_test(NAME air_test_console_gui_${name}
      COMMAND air_test_console_gui --gtest_filter=${filter})
  endif()
  # RUN_SERIAL: the console's frame loop yields to every other process (nice 19, so that its
  # own window stays fluid); beside another test it would crawl.
  set_tests_properties(air_test_console_gui_${name} PROPERTIES LABELS gui TIMEOUT 900 RUN_SERIAL ON
    ENVIRONMENT "AIR_RESOURCE_DIR=${AIR_SOURCE_RESOURCE_DIR}")
endforeach()

if(AIR_BUILD_BENCHMARKS)
  add_executable(air_bench_console ${CMAKE_CURRENT_SOURCE_DIR}/bench_console.cpp)
  target_link_libraries(air_bench_console PRIVATE air_warnings air::console
    benchmark::benchmark_main)
  set_target_properties(air_bench_console PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bench)
endif()
