"""Robot skills behind the PDDL actions; they drive a ``RobotBackend`` and return outcomes."""
