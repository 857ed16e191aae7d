"""Training of the neural groundings: the simulator makes labelled evidence, ``predicates`` fits the model.

The composition root does the asking: a trainer here runs the simulator for evidence labelled by
its ground truth and hands the data to ``predicates`` for fitting, calibration and the card.
"""
