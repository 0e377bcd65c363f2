# The operator console (design.md §2 widgets/): one library, air_console (air::console).
# Its engine, settings, placement and script parts are VTK-free; only console_window.cpp uses
# VTK's rendering, widgets and charts, and PCL (the plane snap) stays in pipe_placement.cpp.
air_add_library(air_console
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}"
  SOURCES
    console/console_settings.cpp
    console/pipe_placement.cpp
    console/console_frame.cpp
    console/console_engine.cpp
    console/console_script.cpp
    console/console_window.cpp
  PUBLIC air::live air::rig air::content
  PRIVATE air::sim air::sim_calibration air::io_content air::runner air::projection yaml-cpp
    opencv_imgproc opencv_imgcodecs ${PCL_LIBRARIES}
    VTK::CommonCore VTK::CommonDataModel VTK::CommonColor VTK::CommonTransforms
    VTK::FiltersSources VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingFreeType
    VTK::InteractionStyle VTK::InteractionWidgets VTK::ChartsCore VTK::RenderingContext2D
    VTK::RenderingContextOpenGL2 VTK::ViewsContext2D VTK::IOImage)
target_include_directories(air_console SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
vtk_module_autoinit(TARGETS air_console
  MODULES VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::InteractionStyle
    VTK::RenderingContextOpenGL2)
