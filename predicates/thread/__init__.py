"""The thread-state grounding of the unfasten skill: the neural thread judge."""
