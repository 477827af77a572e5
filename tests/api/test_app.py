"""The application as a whole: error shapes, unknown routes, CORS, the frontend at /, OpenAPI, health."""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from lightlab.api import create_app
from support import small_scene

from .conftest import AUTH, SettingsFactory, assert_error

Client = Callable[..., TestClient]


def test_unknown_route_and_method(client: TestClient) -> None:
    assert_error(client.get("/api/nothing-here"), 404, contains="/api/nothing-here")
    response = client.put("/api/render", json=small_scene())
    assert_error(response, 405, contains="PUT")
    assert "POST" in response.headers["allow"]
    assert_error(client.post("/"), 405)


def test_an_unexpected_exception_is_a_json_500_without_a_traceback(
        client: TestClient, caplog: pytest.LogCaptureFixture, monkeypatch: pytest.MonkeyPatch) -> None:
    state = client.app.state.lightlab  # type: ignore[attr-defined]

    def boom() -> None:
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(state.pool, "stats", boom)
    error = assert_error(client.get("/api/health"), 500, contains="incident")
    assert "ZeroDivisionError" not in error["message"] and "a bug" not in error["message"]
    logged = [r for r in caplog.records if r.levelname == "ERROR" and "incident" in r.getMessage()]
    assert logged and logged[0].exc_info is not None  # the traceback is in the log
    assert error["message"].split("incident ")[1].split(";")[0] in logged[0].getMessage()


def test_body_limit_middleware_on_raw_requests() -> None:
    """A Content-Length that is not a number is a 400; one over the limit is a 413 before any byte is read."""
    import asyncio
    import json

    from lightlab.api.errors import BodyLimitMiddleware

    async def app(scope: dict[str, object], receive: object, send: object) -> None:
        raise AssertionError("the app must not be called")

    async def call(headers: list[tuple[bytes, bytes]]) -> tuple[int, dict[str, Any]]:
        sent: list[dict[str, object]] = []

        async def receive() -> dict[str, object]:
            raise AssertionError("nothing may be read")

        async def send(message: dict[str, object]) -> None:
            sent.append(message)

        middleware = BodyLimitMiddleware(app, default=100, limits={"/api/meshes": 1000})  # type: ignore[arg-type]
        scope = {"type": "http", "path": "/api/render", "headers": headers}
        await middleware(scope, receive, send)  # type: ignore[arg-type]
        status = sent[0]["status"]
        assert isinstance(status, int)
        body = sent[1]["body"]
        assert isinstance(body, bytes)
        return status, json.loads(body)

    status, body = asyncio.run(call([(b"content-length", b"abc")]))
    assert status == 400 and "Content-Length" in body["error"]["message"]
    status, body = asyncio.run(call([(b"content-length", b"101")]))
    assert status == 413 and body["error"]["status"] == 413
    assert BodyLimitMiddleware(app, default=100, limits={"/api/meshes": 1000}).limit_for("/api/meshes") == 1000  # type: ignore[arg-type]


def test_cors_is_off_by_default(client: TestClient) -> None:
    response = client.options("/api/presets", headers={"Origin": "http://example.test",
                                                       "Access-Control-Request-Method": "GET"})
    assert "access-control-allow-origin" not in response.headers
    assert "access-control-allow-origin" not in client.get("/api/presets",
                                                           headers={"Origin": "http://example.test"}).headers


def test_cors_when_configured(make_client: Client) -> None:
    client = make_client(cors_origins=["http://localhost:5173"])
    preflight = client.options("/api/presets", headers={"Origin": "http://localhost:5173",
                                                        "Access-Control-Request-Method": "POST",
                                                        "Access-Control-Request-Headers": "authorization"})
    assert preflight.status_code == 200
    assert preflight.headers["access-control-allow-origin"] == "http://localhost:5173"
    error = client.get("/api/presets/nobody", headers={"Origin": "http://localhost:5173"})
    assert error.status_code == 404 and error.headers["access-control-allow-origin"] == "http://localhost:5173"
    other = client.get("/api/presets", headers={"Origin": "http://evil.test"})
    assert "access-control-allow-origin" not in other.headers


def test_cors_origins_from_the_environment(make_settings: SettingsFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    from lightlab.api.config import Settings

    monkeypatch.setenv("LIGHTLAB_CORS_ORIGINS", "http://a.test, http://b.test")
    assert Settings().cors_origins == ["http://a.test", "http://b.test"]
    monkeypatch.setenv("DATABASE_URL", "postgresql://u:p@db/lab")
    assert Settings().sqlalchemy_url == "postgresql+psycopg://u:p@db/lab"


def test_without_a_built_frontend_slash_says_so(client: TestClient) -> None:
    response = client.get("/")
    assert response.status_code == 200 and response.headers["content-type"].startswith("text/html")
    assert "not built" in response.text and 'href="/docs"' in response.text and 'href="/api/presets"' in response.text
    assert_error(client.get("/app.js"), 404)


def test_the_built_frontend_is_served(make_client: Client, tmp_path: Path) -> None:
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<!doctype html><title>Lighting Lab app</title>")
    (dist / "assets" / "app.js").write_text("console.log('lab')")
    client = make_client(frontend_dir=dist)
    assert "Lighting Lab app" in client.get("/").text
    assert "Lighting Lab app" in client.get("/", params={"preset": "flat-vs-smooth"}).text
    js = client.get("/assets/app.js")
    assert js.status_code == 200 and "javascript" in js.headers["content-type"]
    assert "Lighting Lab app" in client.get("/lessons/some-route").text  # a client-side route
    assert_error(client.get("/assets/missing.js"), 404)
    assert_error(client.get("/api/nothing"), 404)  # never the app for the API
    escape = client.get("/%2e%2e/%2e%2e/etc/passwd")
    assert "root:" not in escape.text


def test_text_files_of_the_frontend_are_sent_gzipped_to_a_browser_that_takes_it(make_client: Client,
                                                                                tmp_path: Path) -> None:
    import gzip

    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<!doctype html><title>Lighting Lab app</title>")
    script = "console.log('a lit sphere');\n" * 400
    (dist / "assets" / "app.js").write_text(script)
    (dist / "assets" / "icon.png").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(200))
    client = make_client(frontend_dir=dist)
    raw = client.get("/assets/app.js", headers={"Accept-Encoding": "identity"})
    assert "content-encoding" not in raw.headers and raw.text == script
    packed = client.get("/assets/app.js", headers={"Accept-Encoding": "gzip, deflate"})
    assert packed.headers["content-encoding"] == "gzip" and packed.headers["vary"] == "Accept-Encoding"
    assert packed.text == script  # the client unpacks it
    assert int(packed.headers["content-length"]) == len(gzip.compress(script.encode(), 6, mtime=0))
    etag = packed.headers["etag"]
    assert etag == "W/" + raw.headers["etag"]
    assert client.get("/assets/app.js", headers={"Accept-Encoding": "gzip", "If-None-Match": etag}).status_code == 304
    assert "content-encoding" not in client.get("/assets/icon.png", headers={"Accept-Encoding": "gzip"}).headers


def test_openapi_documents_every_route_and_its_errors(client: TestClient) -> None:
    doc = client.get("/openapi.json").json()
    schemas = doc["components"]["schemas"]
    assert {"Scene", "Light", "Material", "ErrorResponse", "PresetPublic", "MeshData", "CompareResult"} <= set(schemas)
    expected = {
        ("/api/render", "post"): {"200", "304", "400", "413", "422", "501", "503", "504"},
        ("/api/presets", "get"): {"200"},
        ("/api/presets", "post"): {"201", "400", "401", "403", "409", "413", "422"},
        ("/api/presets/{slug}", "get"): {"200", "404"},
        ("/api/presets/{slug}", "patch"): {"200", "401", "403", "404", "409", "422"},
        ("/api/presets/{slug}", "delete"): {"204", "401", "403", "404", "409"},
        ("/api/presets/{slug}/versions", "get"): {"200", "404"},
        ("/api/presets/{slug}/versions/{version}", "get"): {"200", "404"},
        ("/api/presets/{slug}/rollback", "post"): {"200", "401", "403", "404", "409", "422"},
        ("/api/meshes", "post"): {"200", "201", "400", "413", "422", "503"},
        ("/api/meshes", "get"): {"200"},
        ("/api/meshes/{name}", "get"): {"200", "404"},
        ("/api/compare", "post"): {"200", "400", "413", "422", "503"},
        ("/api/code", "post"): {"200", "400", "413", "422", "503", "504"},
        ("/api/code/read", "post"): {"200", "400", "413", "422", "503", "504"},
        ("/api/health", "get"): {"200"},
    }
    for (path, method), statuses in expected.items():
        operation = doc["paths"][path][method]
        assert statuses <= set(operation["responses"]), (path, method, set(operation["responses"]))
        assert operation.get("summary"), (path, method)
        for status, response in operation["responses"].items():
            if status.startswith(("4", "5")):
                schema = response["content"]["application/json"]["schema"]
                assert schema == {"$ref": "#/components/schemas/ErrorResponse"}, (path, method, status)
    render = doc["paths"]["/api/render"]["post"]
    assert render["requestBody"]["content"]["application/json"]["schema"] == {"$ref": "#/components/schemas/Scene"}
    assert "image/png" in render["responses"]["200"]["content"]
    upload = doc["paths"]["/api/meshes"]["post"]["requestBody"]["content"]["multipart/form-data"]["schema"]
    assert upload["required"] == ["file"]
    assert "InstructorToken" in doc["components"]["securitySchemes"]
    docs = client.get("/docs")
    assert docs.status_code == 200 and "swagger" in docs.text.lower()


def test_health(client: TestClient) -> None:
    body = client.get("/api/health").json()
    assert body["status"] == "ok" and body["database"] == "sqlite" and body["lessons"] >= 8
    assert body["lesson_errors"] == [] and body["renderers"] == ["reference", "opengl"]
    assert body["draw_renderers"] == ["reference", "opengl", "pyrender"]
    assert body["limits"]["max_viewport_pixels"] > 0


def test_generated_token_when_none_is_given(make_settings: SettingsFactory, caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.DEBUG):
        app = create_app(make_settings(instructor_token=None))
    state = app.state.lightlab
    token = state.instructor_token
    assert len(token) >= 32 and state.token_file == state.settings.data_dir.absolute() / "instructor-token"
    assert state.token_file.read_text().strip() == token and state.token_file.stat().st_mode & 0o077 == 0
    logged = "\n".join(r.getMessage() for r in caplog.records)
    assert str(state.token_file) in logged and token not in logged  # the secret is never logged
    again = create_app(make_settings(instructor_token=None, data_dir=state.settings.data_dir)).state.lightlab
    assert again.instructor_token == token  # kept across restarts
    assert create_app(make_settings(data_dir=state.settings.data_dir)).state.lightlab.token_file is None
    with TestClient(app) as client:
        assert client.post("/api/presets", json={}, headers=AUTH).status_code == 403
        ok = client.post("/api/presets", headers={"Authorization": f"Bearer {token}"},
                         json={"slug": "p", "title": "P", "scene": small_scene()})
        assert ok.status_code == 201
