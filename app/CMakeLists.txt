# The `air` executable (design.md §2): one subcommand per job, each in its own cmd_*.cpp, listed
# in command_registry.cpp. Output: build/<preset>/app/air.
add_executable(air main.cpp command_registry.cpp summaries.cpp depth_images.cpp cmd_play.cpp
  cmd_info.cpp cmd_sim_render.cpp cmd_sim_mesh.cpp cmd_record.cpp cmd_calibrate.cpp
  cmd_run.cpp cmd_eval.cpp cmd_devices.cpp cmd_doctor.cpp cmd_console.cpp)
target_link_libraries(air PRIVATE air_warnings air::recording air::rig air::sim air::sim_world air::sim_cloud
  air::sim_calibration air::report air::runner air::io_content air::devices air::console CLI11::CLI11 nlohmann_json::nlohmann_json opencv_core
  opencv_imgproc opencv_imgcodecs)
target_compile_definitions(air PRIVATE AIR_VERSION="${PROJECT_VERSION}")
