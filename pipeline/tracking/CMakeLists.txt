# air_tracking: filled in by its module's work (issue 4).
