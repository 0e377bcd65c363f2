# Compiler settings shared by every AIR target.
find_program(AIR_CCACHE ccache)
if(AIR_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER "${AIR_CCACHE}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${AIR_CCACHE}")
endif()

add_library(air_warnings INTERFACE)
target_compile_options(air_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
  -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(AIR_WERROR)
  target_compile_options(air_warnings INTERFACE -Werror)
endif()

# air_add_library(NAME <target> ALIAS <alias> SOURCES ... [PUBLIC ...] [PRIVATE ...] INCLUDE <dir>)
# One library target per module, with an air:: alias and the project's warnings.
function(air_add_library name)
  cmake_parse_arguments(A "" "INCLUDE" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(${name} ${A_SOURCES})
  string(REPLACE "air_" "" short "${name}")
  add_library(air::${short} ALIAS ${name})
  target_include_directories(${name} PUBLIC "${A_INCLUDE}")
  target_link_libraries(${name} PUBLIC ${A_PUBLIC} PRIVATE air_warnings ${A_PRIVATE})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
