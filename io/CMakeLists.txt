# The outside world: devices, files, windows, and the virtual rig.
add_subdirectory(sim)
add_subdirectory(recording)
add_subdirectory(report)
add_subdirectory(devices)
add_subdirectory(content_files)
add_subdirectory(runner)
