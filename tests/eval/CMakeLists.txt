# tests of air_eval (the paper's corner-dislocation metric).
air_add_test(air_test_eval LABEL unit
  SOURCES test_corner_dislocation.cpp
  LIBS air::eval opencv_imgproc)
