"""CLI command modules; each exposes ``register(app, bench)`` and is registered in ``api/cli.py``."""
