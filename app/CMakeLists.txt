if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/main.cpp")
  add_executable(air main.cpp)
  target_link_libraries(air PRIVATE air_warnings air::rig)
endif()
