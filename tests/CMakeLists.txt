# GoogleTest through CTest. Labels: unit, integration, gl, gui (design.md §8).
include(GoogleTest)

set(AIR_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

# air_add_test(<name> LABEL <label> SOURCES ... LIBS ...)
function(air_add_test name)
  cmake_parse_arguments(A "" "LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE air_warnings GTest::gtest GTest::gtest_main ${A_LIBS})
  target_compile_definitions(${name} PRIVATE
    AIR_TEST_DATA_DIR="${AIR_TEST_DATA_DIR}"
    AIR_RESOURCE_DIR_FOR_TESTS="${AIR_SOURCE_RESOURCE_DIR}")
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 600)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${A_LABEL}" TIMEOUT ${A_TIMEOUT}
    ENVIRONMENT "AIR_RESOURCE_DIR=${AIR_SOURCE_RESOURCE_DIR}" DISCOVERY_TIMEOUT 60)
endfunction()

# One folder per module; each owns its CMakeLists.txt.
set(modules rig calibration depth tracking projection content eval)
if(NOT AIR_PIPELINE_ONLY)
  list(APPEND modules sim recording app devices runner console)
endif()
foreach(module ${modules})
  add_subdirectory(${module})
endforeach()

if(AIR_BUILD_BENCHMARKS AND NOT AIR_PIPELINE_ONLY)
  add_subdirectory(bench)
endif()

add_test(NAME layering COMMAND "${CMAKE_SOURCE_DIR}/scripts/check-layers")
set_tests_properties(layering PROPERTIES LABELS unit)
