# tests of air_eval (issue 4).
