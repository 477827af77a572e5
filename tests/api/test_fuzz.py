"""A property-based fuzz of the whole API from its own OpenAPI document (schemathesis): no 500, ever,
and every answer conforms to the document (documented status, content type, headers and body shape,
405 for undocumented methods, invalid data rejected).

The app runs with small limits (viewport, triangles) so that the renders the fuzz asks for are quick;
writes carry the instructor token so that the fuzz gets past the authorization into the routes.
"""

from __future__ import annotations

import atexit
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.python import asgi
from schemathesis.specs.openapi.checks import positive_data_acceptance

from lightlab.api import create_app
from lightlab.api.config import Settings

from .conftest import AUTH, UNLIMITED_CLIENTS

_DATA = Path(tempfile.mkdtemp(prefix="lightlab-fuzz-"))
APP = create_app(Settings(data_dir=_DATA / "data", instructor_token=AUTH["Authorization"].split()[1],
                          **UNLIMITED_CLIENTS,
                          render_prestart=False, render_workers=1, render_timeout_s=20,
                          max_viewport_pixels=64 * 64, max_scene_triangles=2_000, max_upload_triangles=2_000,
                          max_upload_bytes=64 * 1024, max_body_bytes=256 * 1024, max_scene_bytes=256 * 1024,
                          max_preset_bytes=256 * 1024, frontend_dir=_DATA / "none"))
atexit.register(shutil.rmtree, _DATA, ignore_errors=True)
schema = schemathesis.openapi.from_asgi("/openapi.json", APP)


@pytest.fixture(scope="module")
def session() -> Iterator[Any]:
    """One client for every call: the app's lifespan (and its render worker) lasts the whole fuzz."""
    with asgi.get_client(APP) as client:  # type: ignore[arg-type]  # its ASGI alias is narrower than Starlette's
        yield client


@schema.parametrize()
@settings(max_examples=20, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.data_too_large])
def test_api_conforms_and_never_fails(case: Any, session: Any) -> None:
    # Every check but "schema-valid data is accepted": a scene's semantic rules (eye != center, the
    # attenuation not all 0, indices in range, ...) and the server's limits are beyond JSON Schema,
    # and they are answered with a documented 422.
    case.call_and_validate(session=session, headers=AUTH, excluded_checks=[positive_data_acceptance])
