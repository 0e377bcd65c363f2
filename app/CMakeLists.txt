# The `air` executable (design.md §2): one subcommand per job, each in its own cmd_*.cpp, listed
# in command_registry.cpp. Output: build/<preset>/app/air.
set(AIR_APP_SOURCES main.cpp command_registry.cpp summaries.cpp depth_images.cpp cmd_play.cpp
  cmd_info.cpp)
set(AIR_APP_LIBS air::recording air::rig CLI11::CLI11 nlohmann_json::nlohmann_json opencv_core
  opencv_imgproc opencv_imgcodecs)
# The virtual-rig subcommands need air::sim (io/sim).
if(TARGET air_sim)
  list(APPEND AIR_APP_SOURCES cmd_sim_render.cpp cmd_record.cpp cmd_calibrate.cpp)
  list(APPEND AIR_APP_LIBS air::sim air::sim_world air::sim_calibration air::report)
  set(AIR_APP_HAVE_SIM ON)
else()
  message(WARNING "air: air::sim is not available; building without `air sim` and `air record`")
endif()
add_executable(air ${AIR_APP_SOURCES})
target_link_libraries(air PRIVATE air_warnings ${AIR_APP_LIBS})
target_compile_definitions(air PRIVATE AIR_VERSION="${PROJECT_VERSION}"
  $<$<BOOL:${AIR_APP_HAVE_SIM}>:AIR_HAVE_SIM>)
