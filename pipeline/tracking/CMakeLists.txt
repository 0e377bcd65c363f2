# air_tracking (air::tracking): head tracking on the rear RGB-D camera (design.md §5 "Head"):
# background model, person segmentation, head and eye, optional face cascades, Kalman filter,
# tracks with a primary user, and the viewer state the renderer acts on.
air_add_library(air_tracking
  INCLUDE "${CMAKE_CURRENT_SOURCE_DIR}/.."
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/depth_noise.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/background_model.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/person_segmenter.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/head_estimator.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/eye_filter.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/face_detector.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/head_tracker.cpp
  PUBLIC air::rig air::ports air::geometry opencv_core
  PRIVATE opencv_imgproc opencv_objdetect)
