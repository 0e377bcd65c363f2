# Every find_package of AIR. Each dependency and why it is there: README.md, "Dependencies".
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d objdetect
  aruco structured_light)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(embree 3 REQUIRED)
# Ceres: the joint nonlinear refinements of the calibrations (motor axes, rear camera, projector).
find_package(Ceres 2.1 REQUIRED)
# VTK: its data model and mesh readers (the virtual rig's scenes, content meshes), and the
# operator console (widgets/): rendering, widgets (sliders, buttons, the box widget), charts.
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonColor CommonTransforms
  FiltersCore FiltersGeneral FiltersSources IOGeometry IOPLY IOImage RenderingCore
  RenderingOpenGL2 RenderingFreeType InteractionStyle InteractionWidgets ChartsCore
  RenderingContext2D RenderingContextOpenGL2 ViewsContext2D)

# PCL: the real Kinect clouds (.pcd) the tests read from tests/data, meshed by `air sim mesh`
# (organised fast mesh, RANSAC table plane), and the console's pipe placement.
find_package(PCL 1.13 REQUIRED COMPONENTS common io sample_consensus segmentation filters surface
  features kdtree search)
# OpenGL 3.3 core for the projector output and the GPU distortion correction: GLFW makes the
# context and window, libepoxy loads the GL functions.
find_package(OpenGL REQUIRED)
find_package(glfw3 3.3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

if(AIR_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(AIR_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Real devices (io/devices): OpenNI2 for PrimeSense-family and other OpenNI2 RGB-D cameras and
# .oni files, libfreenect for the Kinect 360, libusb for the Pololu Maestro servo board and USB
# discovery, libserialport for StandardFirmata boards over serial.
pkg_check_modules(OPENNI2 REQUIRED IMPORTED_TARGET libopenni2)
pkg_check_modules(FREENECT REQUIRED IMPORTED_TARGET libfreenect)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
