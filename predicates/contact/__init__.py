"""Groundings of the sleeve contact state (success / part / lost): the geometric rule and the torch model."""
