# air_projection: filled in by its module's work (issue 4).
