# Tests of air::recording: exact round trips, byte-identical re-recording, broken recordings.
air_add_test(test_recording LABEL unit
  SOURCES test_recording_format.cpp test_recording_roundtrip.cpp test_recording_errors.cpp
  LIBS air::recording opencv_imgcodecs)
# With the virtual rig linked: the same round trip on what its cameras really produce.
if(TARGET air::sim)
  air_add_test(test_recording_virtual_rig LABEL integration
    SOURCES test_recording_virtual_rig.cpp
    LIBS air::recording air::sim air::sim_world opencv_imgcodecs)
endif()
