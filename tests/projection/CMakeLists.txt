# tests of air_projection (issue 4).
