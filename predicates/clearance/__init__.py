"""Groundings of target-clear / obstructs (is something over the head?): the rule and the torch model."""
