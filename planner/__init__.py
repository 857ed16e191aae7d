"""Planning from the grounded state with unified-planning, and the replan loop."""
