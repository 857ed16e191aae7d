"""The robot skills behind the PDDL actions, one module per action (template method: ``primitive``)."""
