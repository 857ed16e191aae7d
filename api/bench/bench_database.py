"""The store a bench server runs on: a throw-away SQLite file or a throw-away PostgreSQL database.

``sqlite`` (the default) is a file in a temporary folder; ``postgres`` is a new database on
the local PostgreSQL server (``POSTGRES_ADMIN_URL``), and a ``postgresql…`` URL names the
server to make it on. Either way nothing of an existing store is read or written, and the
database is removed when the bench ends.
"""

from __future__ import annotations

import tempfile
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from sqlalchemy import create_engine, text
from sqlalchemy.engine import make_url
from sqlalchemy.exc import OperationalError

from domain.errors import BenchError

POSTGRES_ADMIN_URL = "postgresql+psycopg://postgres@127.0.0.1:5432/test"
KINDS = ("sqlite", "postgres")


@contextmanager
def bench_database(kind: str = "sqlite") -> Iterator[str]:
    """Yield the URL of an empty database of ``kind`` (sqlite, postgres or a PostgreSQL URL)."""
    if kind == "sqlite":
        with tempfile.TemporaryDirectory(prefix="unfasten-bench-") as folder:
            yield f"sqlite:///{Path(folder) / 'bench.db'}"
        return
    admin_url = POSTGRES_ADMIN_URL if kind == "postgres" else kind
    if not admin_url.startswith("postgresql"):
        raise BenchError(f"bench database {kind!r}: say sqlite, postgres or a postgresql URL")
    name = f"unfasten_bench_{uuid.uuid4().hex[:12]}"
    admin = create_engine(admin_url, isolation_level="AUTOCOMMIT", connect_args={"connect_timeout": 3})
    try:
        with admin.connect() as connection:
            connection.execute(text(f'CREATE DATABASE "{name}"'))
    except OperationalError as exc:
        admin.dispose()
        reason = str(exc.orig).strip().splitlines()[0] if exc.orig else str(exc)
        raise BenchError(f"no PostgreSQL answers at {admin_url} ({reason}); `make services`") from None
    try:
        yield make_url(admin_url).set(database=name).render_as_string(hide_password=False)
    finally:
        with admin.connect() as connection:
            connection.execute(text(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)'))
        admin.dispose()
