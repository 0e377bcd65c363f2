# The live loop and the paper's evaluation on the virtual rig (io/runner), as a library; the
# real-rig loop with devices a test can unplug.
air_add_test(air_test_runner LABEL integration
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_run.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_evaluation.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test_live_run.cpp
  LIBS air::runner air::sim air::devices air::calibration)
