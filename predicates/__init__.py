"""Grounding of sensor readings into symbolic facts with confidences."""
