# The outside world: devices, files, windows, and the virtual rig.
foreach(module sim recording report)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    add_subdirectory(${module})
  endif()
endforeach()
