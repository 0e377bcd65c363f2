# Installation (`cmake --install`) and the Debian package (`cpack -G DEB`, design.md §2):
#   bin/air
#   share/air/            shaders, scenes, content (the program finds them from bin/../share/air)
#   share/air/udev/60-air.rules and lib/udev/rules.d/60-air.rules   camera and servo access
#   share/applications/air.desktop, share/icons/hicolor/scalable/apps/air.svg
#   share/doc/air/README.md
# The package's Depends come from dpkg-shlibdeps (the libraries the binary links: OpenCV, VTK,
# PCL, Embree, Ceres, OpenNI2, libfreenect, libusb, libserialport, GLFW, ...); data it reads at
# run time that no library pulls in is listed by hand (Recommends).
include(GNUInstallDirs)

install(TARGETS air RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(DIRECTORY "${AIR_SOURCE_RESOURCE_DIR}/" DESTINATION "${CMAKE_INSTALL_DATADIR}/air"
  PATTERN "make_*" EXCLUDE)
install(FILES udev/60-air.rules DESTINATION "${CMAKE_INSTALL_DATADIR}/air/udev")
# Relative to the prefix: /usr/lib/udev/rules.d for the package (Debian 12 has merged /usr).
install(FILES udev/60-air.rules DESTINATION lib/udev/rules.d)
install(FILES air.desktop DESTINATION "${CMAKE_INSTALL_DATADIR}/applications")
install(FILES air.svg DESTINATION "${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps")
install(FILES "${CMAKE_SOURCE_DIR}/README.md" DESTINATION "${CMAKE_INSTALL_DOCDIR}")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME air)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "Anywhere Immersive Reality: projection AR on a steerable projector-camera rig")
set(CPACK_PACKAGE_DESCRIPTION
  "AIR calibrates a pan/tilt rig carrying a projector and an RGB-D camera, senses the surfaces \
in front of it live, tracks the user's head with a second RGB-D camera and projects content so \
that it looks undistorted from the user's eye. Without hardware everything runs on a virtual \
rig with simulated Kinect sensors, projector light and servos.")
set(CPACK_PACKAGE_CONTACT "AIR maintainers <air-maintainers@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_STRIP_FILES ON)  # debug info stays in the build tree
# Face cascades (head tracking's face refinement), Mesa's GL drivers (the projector window and
# the GPU renderer on any machine), Xvfb for a headless run.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "opencv-data, libgl1-mesa-dri")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "xvfb, xauth")
set(CPACK_PACKAGE_DIRECTORY "${CMAKE_BINARY_DIR}/package")
include(CPack)
