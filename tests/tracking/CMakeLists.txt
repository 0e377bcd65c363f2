# tests of air_tracking (issue 4).
