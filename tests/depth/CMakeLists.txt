# tests of air_depth (issue 4).
