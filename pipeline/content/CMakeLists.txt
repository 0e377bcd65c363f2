# air_content: filled in by its module's work (issue 4).
