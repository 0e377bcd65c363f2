# tests of air_content (issue 4).
