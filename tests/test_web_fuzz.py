"""Property-based fuzz of the web API from its OpenAPI schema (schemathesis): whatever
the request, the server answers without a 5xx, and every 422 names the field."""

from __future__ import annotations

import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error

from airtank.web.app import create_app

app = create_app()
schema = schemathesis.openapi.from_asgi("/openapi.json", app)


@schema.parametrize()
@settings(max_examples=25, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
def test_api_never_fails_on_any_request(case):
    response = case.call()
    case.validate_response(response, checks=[not_a_server_error])
    if response.status_code == 422:
        detail = response.json()["detail"]
        assert detail and all(isinstance(d.get("param"), str) and d.get("msg") for d in detail)
    assert response.status_code < 500


