"""Schemathesis against the app's own OpenAPI on SQLite and PostgreSQL: no generated input causes a 5xx."""

from __future__ import annotations

import os

import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from api.main import create_app
from api.settings import Settings

SCHEMA = schemathesis.openapi.from_dict(create_app(Settings(database_url="sqlite://")).openapi())
# examples per operation: a quick pass in CI; UNFASTEN_FUZZ_EXAMPLES=200 for the service's full round
EXAMPLES = int(os.environ.get("UNFASTEN_FUZZ_EXAMPLES", "25"))
CHECKS = [not_a_server_error, status_code_conformance, content_type_conformance, response_schema_conformance]


@SCHEMA.parametrize()
@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
def test_no_server_error_on_generated_input(case: schemathesis.Case, fuzz_base_url: str) -> None:
    case.call_and_validate(base_url=fuzz_base_url, checks=CHECKS)
