"""One exception handler: domain errors become RFC 9457 problem-details bodies, never stack traces.

The mapping from the :mod:`domain.errors` tree to HTTP lives here and only here.
"""

from __future__ import annotations

import logging
import math
from http import HTTPStatus
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from domain.errors import (
    BackendError,
    CapacityError,
    InvalidStateError,
    NotFoundError,
    PddlError,
    PlannerBusyError,
    PlanningLimitError,
    PlanValidationError,
    RateLimitedError,
    RegistryMismatchError,
    RunEndedError,
    SafetyLimitError,
    ScenarioError,
    TooLargeError,
    UnauthorizedError,
    UnfastenError,
    UnknownNameError,
    UnsupportedPddlError,
)

MEDIA_TYPE = "application/problem+json"
ECHO = 200  # characters of any client input echoed in an error: a body never grows with its input
MAX_DETAIL = 1000
MAX_ERRORS = 50
TYPE_BASE = "https://unfasten.dev/problems/"
log = logging.getLogger("unfasten.api")

# Most specific first: the first matching class gives status, problem type and response headers.
STATUS_OF: tuple[tuple[type[UnfastenError], int, str, dict[str, str]], ...] = (
    (PddlError, 422, "pddl-syntax", {}),
    (UnsupportedPddlError, 422, "unsupported-pddl", {}),
    (ScenarioError, 422, "invalid-scenario", {}),
    (UnknownNameError, 422, "unknown-name", {}),
    (InvalidStateError, 422, "invalid-state", {}),
    (PlanValidationError, 422, "invalid-plan", {}),
    # the request's own time limit or the memory cap was reached: a property of the request
    (PlanningLimitError, 422, "planning-limit", {}),
    (SafetyLimitError, 422, "safety-limit", {}),
    (NotFoundError, 404, "not-found", {}),
    (UnauthorizedError, 401, "unauthorized", {"WWW-Authenticate": "APIKey"}),
    (RunEndedError, 409, "run-ended", {}),
    (CapacityError, 429, "too-many-runs", {"Retry-After": "5"}),
    (RateLimitedError, 429, "rate-limited", {}),  # Retry-After from the error (retry_headers)
    (PlannerBusyError, 503, "planner-busy", {"Retry-After": "2"}),
    (TooLargeError, 413, "too-large", {}),
    (RegistryMismatchError, 500, "registry-mismatch", {}),
    (BackendError, 503, "backend-failure", {}),
)


def problem_body(status: int, slug: str, detail: str, instance: str, **extra: Any) -> dict[str, Any]:
    """Return an RFC 9457 problem-details body."""
    body: dict[str, Any] = {
        "type": TYPE_BASE + slug,
        "title": HTTPStatus(status).phrase,
        "status": status,
        "detail": _clip(detail, MAX_DETAIL),
        "instance": _clip(instance, ECHO),
    }
    body.update({k: _bounded(v) for k, v in extra.items() if v is not None})
    return body


def _bounded(value: Any) -> Any:
    """Return a field of an error bounded like the detail: strings clipped, lists cut, recursively."""
    if isinstance(value, str):
        return _clip(value, MAX_DETAIL)
    if isinstance(value, list | tuple):
        return [_bounded(v) for v in value[:MAX_ERRORS]]
    if isinstance(value, dict):
        return {_clip(str(k), ECHO): _bounded(v) for k, v in list(value.items())[:MAX_ERRORS]}
    return value


def problem(status: int, slug: str, detail: str, request: Request, **extra: Any) -> JSONResponse:
    """Return a problem-details response."""
    body = problem_body(status, slug, detail, request.url.path, **extra)
    return JSONResponse(body, status_code=status, media_type=MEDIA_TYPE)


def rendered(error: UnfastenError, instance: str) -> tuple[int, dict[str, Any], dict[str, str]]:
    """Return the status, problem body and headers of a domain error (for code outside a handler)."""
    for cls, status, kind, headers in STATUS_OF:
        if isinstance(error, cls):
            body = problem_body(status, kind, str(error), instance, **domain_extras(error))
            return status, body, {**headers, **retry_headers(error)}
    return 500, problem_body(500, "internal", "the service failed; the fault is logged", instance), {}


def domain_extras(error: UnfastenError) -> dict[str, Any]:
    """Return the machine-readable fields of a domain error (where, what requirement, which names)."""
    if isinstance(error, PddlError):
        return {"source": error.source, "line": error.line, "column": error.column, "expected": error.detail}
    if isinstance(error, UnsupportedPddlError):
        return {"requirement": error.requirement}
    if isinstance(error, ScenarioError):
        return {"source": error.source, "line": error.line, "field": error.field or None}
    if isinstance(error, PlanningLimitError):
        return {"limit": error.limit, "phase": error.phase}
    if isinstance(error, UnknownNameError):
        return {"kind": error.kind, "name": error.name, "choices": error.choices[:50]}
    if isinstance(error, RateLimitedError):
        return {"retry_after": round(error.retry_after, 3)}
    return {}


def retry_headers(error: UnfastenError) -> dict[str, str]:
    """Return the Retry-After an error says itself (whole seconds, at least one; RFC 9110 10.2.3)."""
    if isinstance(error, RateLimitedError):
        return {"Retry-After": str(max(1, math.ceil(error.retry_after)))}
    return {}


async def on_domain_error(request: Request, error: Exception) -> JSONResponse:
    """Map an UnfastenError subclass to its status and problem type."""
    assert isinstance(error, UnfastenError)
    status, body, headers = rendered(error, request.url.path)
    if status >= 500:
        log.error("domain fault on %s: %r", request.url.path, error)
    return JSONResponse(body, status_code=status, media_type=MEDIA_TYPE, headers=headers)


async def on_validation_error(request: Request, error: Exception) -> JSONResponse:
    """Render request validation failures as 422 with the offending locations."""
    assert isinstance(error, RequestValidationError)
    errors = [
        {
            "loc": [_clip(str(p), ECHO) for p in e.get("loc", ())],
            "msg": _clip(str(e.get("msg", "")), ECHO),
            "type": str(e.get("type", "")),
        }
        for e in error.errors()[:MAX_ERRORS]
    ]
    return problem(422, "invalid-request", "the request does not match the schema", request, errors=errors)


async def on_http_error(request: Request, error: Exception) -> JSONResponse:
    """Render Starlette's own HTTP errors (404 on unknown paths, 405) as problem details."""
    assert isinstance(error, StarletteHTTPException)
    response = problem(error.status_code, "http", str(error.detail), request)
    if error.headers:
        response.headers.update(error.headers)
    return response


async def on_unexpected(request: Request, error: Exception) -> JSONResponse:
    """Log any other exception and answer 500 without its text or trace.

    The server closes the connection after an unhandled fault, so the answer says so
    (``Connection: close``, RFC 9112 section 9.6) and the client opens a fresh one.
    """
    log.exception("unexpected fault on %s", request.url.path, exc_info=error)
    response = problem(500, "internal", "the service failed; the fault is logged", request)
    response.headers["Connection"] = "close"
    return response


def _clip(text: str, limit: int) -> str:
    """Return ``text`` cut to ``limit`` characters, marked when cut."""
    return text if len(text) <= limit else text[:limit] + f"… ({len(text)} characters)"


def install(app: FastAPI) -> None:
    """Register every handler on ``app``."""
    app.add_exception_handler(UnfastenError, on_domain_error)
    app.add_exception_handler(RequestValidationError, on_validation_error)
    app.add_exception_handler(StarletteHTTPException, on_http_error)
    app.add_exception_handler(Exception, on_unexpected)
