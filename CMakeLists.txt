cmake_minimum_required(VERSION 3.22)
# C is needed: Debian's PCL config pulls in VTK, whose MPI target wants the C language.
project(air VERSION 0.1.0 DESCRIPTION "Anywhere Immersive Reality" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(AIR_BUILD_TESTS "Build the tests" ON)
option(AIR_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(AIR_PIPELINE_ONLY "Build only pipeline/ and its tests (quick iteration on the maths)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(AirCompiler)      # warnings, ccache, helper functions
include(AirDependencies)  # every find_package of the project lives here

# Where the running program finds shaders, scenes and content (overridable with AIR_RESOURCE_DIR).
set(AIR_SOURCE_RESOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/resources")

add_subdirectory(pipeline)
if(NOT AIR_PIPELINE_ONLY)
  add_subdirectory(io)
  add_subdirectory(widgets)
  add_subdirectory(app)
  add_subdirectory(packaging)  # install rules and the .deb (cpack)
endif()

if(AIR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
