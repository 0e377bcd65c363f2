# Real devices (design.md §7): RGB-D cameras through OpenNI2 and libfreenect, servo boards
# (StandardFirmata over serial, Pololu Maestro over USB) behind the one place that enforces
# limits, speed and park (ServoPanTilt), and discovery of what is plugged in (air devices,
# air doctor). Device SDK headers stay in the .cpp files.
air_add_library(air_devices
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES device_clock.cpp servo_pan_tilt.cpp serial_port.cpp firmata_board.cpp
    usb_transport.cpp maestro_board.cpp openni2_source.cpp reconnecting_source.cpp camera_feed.cpp
    freenect_source.cpp known_devices.cpp device_discovery.cpp display_probe.cpp rig_check.cpp
    device_factory.cpp
  PUBLIC air::ports air::rig
  PRIVATE PkgConfig::OPENNI2 PkgConfig::FREENECT PkgConfig::LIBUSB PkgConfig::SERIALPORT
    glfw opencv_imgproc opencv_imgcodecs Threads::Threads ${CMAKE_DL_LIBS})
