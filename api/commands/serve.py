"""``unfasten serve``: the service under uvicorn, OpenAPI at ``/docs``."""

from __future__ import annotations

import os
from typing import Annotated

import typer


def serve(
    host: Annotated[str, typer.Option(help="interface to bind")] = "127.0.0.1",
    port: Annotated[int, typer.Option(help="TCP port", min=0, max=65535)] = 8000,
    workers: Annotated[int, typer.Option(help="uvicorn worker processes", min=1, max=64)] = 1,
    database_url: Annotated[str | None, typer.Option(help="overrides UNFASTEN_DATABASE_URL")] = None,
    log_level: Annotated[str, typer.Option(help="uvicorn log level")] = "info",
) -> None:
    """Start the REST service (settings from UNFASTEN_* variables; OpenAPI at /docs)."""
    import uvicorn

    from api.settings import Settings
    from api.storage.database import make_engine, upgrade

    if database_url is not None:
        os.environ["UNFASTEN_DATABASE_URL"] = database_url
    settings = Settings()
    if workers > 1 and settings.migrate_on_start:
        # migrate once here, so worker processes do not race each other on the schema
        engine = make_engine(settings.database_url)
        upgrade(engine)
        engine.dispose()
        os.environ["UNFASTEN_MIGRATE_ON_START"] = "false"
    uvicorn.run(
        "api.main:create_app",
        factory=True,
        host=host,
        port=port,
        workers=workers,
        log_level=log_level,
        access_log=False,
        timeout_graceful_shutdown=10,
    )


def register(app: typer.Typer, bench: typer.Typer) -> None:
    """Add ``serve`` to the app."""
    app.command("serve")(serve)
