"""Property-based fuzz of the web API from its OpenAPI schema (schemathesis, in-process): whatever
the request, the server answers without a 5xx (issue 15), every 422 names the field, and the
answers are those the schema documents."""

from __future__ import annotations

import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import content_type_conformance, not_a_server_error
from schemathesis.specs.openapi.checks import (
    response_headers_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from airtank.web.app import create_app

app = create_app(workers=2, timeout_s=120.0)  # a run the schema allows finishes: 0 answers of 5xx
schema = schemathesis.openapi.from_asgi("/openapi.json", app)


@schema.parametrize()
@settings(max_examples=12, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
def test_api_never_fails_on_any_request(case):
    response = case.call()
    case.validate_response(response, checks=[not_a_server_error])
    if response.status_code == 422:
        detail = response.json()["detail"]
        assert detail and all(isinstance(d.get("param"), str) and d.get("msg") for d in detail)
    assert response.status_code < 500


@schema.parametrize()
@settings(max_examples=5, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
def test_api_answers_conform_to_its_schema(case):
    """The answers as documented: status codes (the guard's 400/403/413/421 included), content
    types, headers and bodies matching their schemas.  (schemathesis' data-acceptance checks are
    not run: a schema-valid string is not a valid TOML case or quantity — 422 naming the key, as the
    first test checks — and a few lax fields (a form field's extra keys) are accepted.)"""
    response = case.call()
    case.validate_response(response, checks=[not_a_server_error, status_code_conformance, content_type_conformance,
                                             response_headers_conformance, response_schema_conformance])
    assert response.status_code < 500
