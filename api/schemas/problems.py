"""The RFC 9457 problem-details body every error response carries."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict


class ProblemPublic(BaseModel):
    """An error: type URI, title, status, detail, the request path, and fields of the fault."""

    model_config = ConfigDict(extra="allow")

    type: str
    title: str
    status: int
    detail: str
    instance: str


def _response(description: str) -> dict[str, Any]:
    return {"model": ProblemPublic, "description": description}


PROBLEM_RESPONSES: dict[int | str, dict[str, Any]] = {
    400: _response("the body could not be read (not JSON, not UTF-8)"),
    401: _response("missing or wrong API key"),
    404: _response("no such run or telemetry item"),
    409: _response("the run already ended"),
    413: _response("request body too large"),
    422: _response("the request, PDDL or scenario is invalid (says where)"),
    429: _response("all run workers are busy, or plan requests above the client's rate (Retry-After)"),
    500: _response("the service failed (logged; no trace in the body)"),
    503: _response("every planner worker is busy and the queue is full (Retry-After)"),
}


def problem_media_type(openapi: dict[str, Any]) -> dict[str, Any]:
    """Rewrite error responses of an OpenAPI document to ``application/problem+json``."""
    for path in openapi.get("paths", {}).values():
        for operation in path.values():
            for code, response in operation.get("responses", {}).items():
                content = response.get("content", {})
                if str(code)[0] in "45" and "application/json" in content:
                    content["application/problem+json"] = content.pop("application/json")
    return openapi
