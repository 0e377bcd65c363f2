# air_depth: filled in by its module's work (issue 4).
