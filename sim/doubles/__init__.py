"""Test doubles of a robot cell, named so: faked outcomes for tests and the planner bench, no physics."""
