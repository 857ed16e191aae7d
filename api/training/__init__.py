"""Training of the neural groundings: the simulator makes labelled evidence, ``predicates`` fits the model.

The composition root does the asking: a trainer here runs the simulator for evidence labelled by
its ground truth and hands the data to ``predicates`` for fitting, calibration and the card.
A learning round (``learning_round.py``, docs/learning.md) does the same from recorded runs: their
evidence labelled by what happened next or the simulator's truth, a candidate version, its gate.
"""
