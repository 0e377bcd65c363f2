# Computation only: no window system, device SDK or VTK rendering here (design.md §2).
add_subdirectory(geometry)
add_subdirectory(rig)
add_subdirectory(ports)
add_subdirectory(calibration)
