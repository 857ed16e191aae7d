"""The composition root: CLI, FastAPI service, persistence and the trace viewer."""
