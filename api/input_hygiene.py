"""ASGI middleware that refuses NUL characters in the request path and query string with 422.

A NUL is never part of a run id, a scenario name or a filter, and PostgreSQL rejects it in any
text value (``invalid byte sequence``), which would surface as a 500 from deep in the store.
Refusing it at the edge keeps the answer a 422 on every backend. NULs in JSON bodies are
refused by the schemas (``api/schemas/``).
"""

from __future__ import annotations

import json
from urllib.parse import unquote_to_bytes

from starlette.types import ASGIApp, Receive, Scope, Send

from api.problem_details import MEDIA_TYPE, problem_body


class RefuseNul:
    """Answer 422 to a request whose decoded path or query string holds a NUL."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Check the path and query, then pass the request on."""
        if scope["type"] == "http" and _has_nul(scope):
            body = problem_body(
                422, "invalid-request", "NUL characters are not accepted in the path or query", "(path)"
            )
            payload = json.dumps(body).encode()
            headers = [
                (b"content-type", MEDIA_TYPE.encode()),
                (b"content-length", str(len(payload)).encode()),
            ]
            await send({"type": "http.response.start", "status": 422, "headers": headers})
            await send({"type": "http.response.body", "body": payload})
            return
        await self.app(scope, receive, send)


def _has_nul(scope: Scope) -> bool:
    path = str(scope.get("path", ""))
    raw = scope.get("raw_path") or b""
    query = scope.get("query_string") or b""
    return (
        "\x00" in path
        or b"\x00" in unquote_to_bytes(bytes(raw))
        or b"\x00" in unquote_to_bytes(bytes(query))
    )
