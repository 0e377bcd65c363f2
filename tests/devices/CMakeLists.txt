# Tests of air::devices: the servo policy, Firmata against a simulated board on a pseudo-terminal,
# Maestro requests through a recording transport, device clocks.
air_add_test(test_devices LABEL unit
  SOURCES test_device_clock.cpp test_servo_pan_tilt.cpp test_firmata.cpp firmata_simulator.cpp
    test_maestro.cpp test_reconnect.cpp
  LIBS air::devices)
# OpenNi2Source through the real OpenNI2 library and its Dummy device.
air_add_test(test_openni2 LABEL integration SOURCES test_openni2_dummy.cpp
  LIBS air::devices opencv_imgproc)

# OpenNi2Source through the real OpenNI2 core with a test driver behind it. OpenNI loads drivers
# from <the folder of libOpenNI2.so>/OpenNI2/Drivers, so the test root holds a copy of the
# library, the test driver and a link to OpenNI's own .oni file driver; the test binary
# re-executes itself with LD_LIBRARY_PATH pointing there.
set(air_openni_test_root "${CMAKE_CURRENT_BINARY_DIR}/openni_test_root")
find_library(AIR_OPENNI2_LIBRARY OpenNI2 REQUIRED)
get_filename_component(air_openni2_real "${AIR_OPENNI2_LIBRARY}" REALPATH)
get_filename_component(air_openni2_dir "${air_openni2_real}" DIRECTORY)
file(MAKE_DIRECTORY "${air_openni_test_root}/OpenNI2/Drivers")
configure_file("${air_openni2_real}" "${air_openni_test_root}/libOpenNI2.so.0" COPYONLY)
file(CREATE_LINK "${air_openni2_dir}/OpenNI2/Drivers/libOniFile.so.0"
  "${air_openni_test_root}/OpenNI2/Drivers/libOniFile.so.0" SYMBOLIC)
add_library(AirTestDevice MODULE openni_test_driver/air_test_device.cpp)
target_include_directories(AirTestDevice SYSTEM PRIVATE ${OPENNI2_INCLUDE_DIRS})
target_link_libraries(AirTestDevice PRIVATE air_warnings Threads::Threads)
# Debian's OpenNI loads drivers named lib*.so.0.
set_target_properties(AirTestDevice PROPERTIES SUFFIX ".so.0"
  LIBRARY_OUTPUT_DIRECTORY "${air_openni_test_root}/OpenNI2/Drivers")
air_add_test(test_openni2_driver LABEL integration SOURCES test_openni2_driver.cpp
  LIBS air::devices opencv_imgproc ${CMAKE_DL_LIBS})
target_compile_definitions(test_openni2_driver PRIVATE
  AIR_OPENNI_TEST_ROOT="${air_openni_test_root}")
add_dependencies(test_openni2_driver AirTestDevice)

# air doctor's judgement, the udev rules, discovery on this machine.
air_add_test(test_rig_check LABEL unit SOURCES test_rig_check.cpp LIBS air::devices)
target_compile_definitions(test_rig_check PRIVATE AIR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# FreenectSource through fakenect, libfreenect's drop-in player (re-executes itself with it).
find_path(AIR_FAKENECT_DIR NAMES libfreenect.so.0.5 PATH_SUFFIXES fakenect
  HINTS "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}" REQUIRED)
air_add_test(test_freenect LABEL integration SOURCES test_freenect.cpp LIBS air::devices)
target_compile_definitions(test_freenect PRIVATE AIR_FAKENECT_DIR="${AIR_FAKENECT_DIR}")

# air doctor and air devices, run as a user runs them.
air_add_test(test_doctor_cli LABEL integration SOURCES test_doctor_cli.cpp
  LIBS air::devices nlohmann_json::nlohmann_json)
target_compile_definitions(test_doctor_cli PRIVATE AIR_BINARY="$<TARGET_FILE:air>")
add_dependencies(test_doctor_cli air)

# The .deb built and installed into a fresh root, the installed air run from there
# (packaging/test-package.sh; label package). The variant in a debootstrap chroot needs root and
# network and takes minutes: only with -DAIR_PACKAGE_CHROOT_TEST=ON, run it with
# `ctest -L package`.
add_test(NAME package_install
  COMMAND "${CMAKE_SOURCE_DIR}/packaging/test-package.sh" "${CMAKE_BINARY_DIR}")
set_tests_properties(package_install PROPERTIES LABELS package TIMEOUT 600 RUN_SERIAL ON)
option(AIR_PACKAGE_CHROOT_TEST "Also test the .deb in a debootstrap chroot (root, network)" OFF)
if(AIR_PACKAGE_CHROOT_TEST)
  add_test(NAME package_install_chroot
    COMMAND "${CMAKE_SOURCE_DIR}/packaging/test-package.sh" "${CMAKE_BINARY_DIR}" --chroot)
  set_tests_properties(package_install_chroot PROPERTIES LABELS package TIMEOUT 2400 RUN_SERIAL ON)
endif()
