"""Free-space motion: approach poses, camera views and moves that keep the tool clear of the pack."""
