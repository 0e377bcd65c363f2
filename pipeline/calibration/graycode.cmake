# Gray-code projector calibration (Moreno & Taubin), part of air_calibration.
target_sources(air_calibration PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/graycode_patterns.cpp
  ${CMAKE_CURRENT_LIST_DIR}/graycode_capture.cpp
  ${CMAKE_CURRENT_LIST_DIR}/graycode_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/graycode_result.cpp
  ${CMAKE_CURRENT_LIST_DIR}/graycode_calibration.cpp)
target_link_libraries(air_calibration PRIVATE opencv_structured_light opencv_imgcodecs
  opencv_imgproc opencv_calib3d)
