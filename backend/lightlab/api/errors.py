"""Every error the service answers, as one JSON shape: `{"error": {"status", "message", "path"?}}`.

`path` names the bad value where there is one: the JSON path inside a scene (`lights[2].spot_cutoff`,
or `scene.lights[2].spot_cutoff` inside a preset), a body field (`version`), a query parameter
(`renderer`) or a form field (`image`). Routes raise `ApiError`; the handlers here turn FastAPI's
and Starlette's own errors into the same shape, and `CatchAllMiddleware` makes sure an unexpected
exception is logged with its traceback and answered with a JSON 500 that shows no traceback.
"""

from __future__ import annotations

import json
import logging
import re
import uuid
from collections.abc import Callable, Sequence
from datetime import datetime
from typing import Any, Protocol

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, Response
from pydantic import BaseModel, Field
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.requests import ClientDisconnect
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from ..jsontext import decoder_refusal
from ..scene import SceneError

log = logging.getLogger("lightlab.api")


class ErrorDetail(BaseModel):
    status: int = Field(description="the HTTP status, repeated")
    message: str = Field(description="what is wrong, for a person")
    path: str | None = Field(default=None, description="the bad value: a JSON path, body field or parameter")
    current: dict[str, Any] | None = Field(
        default=None, description="only in the 409 of a stale version: the preset as it is now (its `version`, "
                                  "`author` and `updated` say who wrote it and when)")


class ErrorResponse(BaseModel):
    """The body of every error response."""

    error: ErrorDetail


class ApiError(Exception):
    """An error answered as JSON; `headers` are added to the response (Retry-After, WWW-Authenticate),
    `extra` to its `error` object (`current` of a stale version's 409). `failure` names a failure that
    would happen again if the same job ran again (timeout, crash, memory): it is remembered a while."""

    def __init__(self, status: int, message: str, path: str | None = None,
                 headers: dict[str, str] | None = None, extra: dict[str, Any] | None = None,
                 failure: str | None = None) -> None:
        super().__init__(message)
        self.status = status
        self.message = message
        self.path = path or None
        self.headers = headers or {}
        self.extra = extra or {}
        self.failure = failure

    @classmethod
    def from_scene_error(cls, exc: SceneError, prefix: str = "") -> ApiError:
        """422 for an invalid scene (400 for one that is not JSON at all), the path under `prefix`."""
        path = ".".join(p for p in (prefix, exc.path) if p)
        if exc.message.startswith("not valid JSON") or exc.message.startswith("not JSON data"):
            return cls(400, f"{prefix}: {exc.message}" if prefix else exc.message, prefix or None)
        return cls(422, f"{path}: {exc.message}" if path else exc.message, path)


class ClientGoneError(Exception):
    """The client closed its connection while its request waited for a job: nobody reads the answer."""


class Versioned(Protocol):
    """What a stale write's 409 says of the current version: a preset's or an exercise's row."""

    version: int
    author: str
    updated: datetime


def stale_version(kind: str, slug: str, expected: int, current_version: int, current: Versioned | None,
                  public: dict[str, Any] | None) -> ApiError:
    """409 for a write that started from `expected`: who wrote the current version and when, and `public`
    (that `kind`, as its GET returns it) under `error.current`, so that a page can offer to load it or to
    write over it without asking again."""
    version = current_version if current is None else max(current_version, current.version)
    by = "" if current is None else (f" (written by {current.author or 'an instructor who gave no name'} "
                                     f"at {current.updated.isoformat()})")
    return ApiError(409, f"version {expected} is stale: {kind} {slug!r} is at version {version} now{by}; "
                         f"reload it and make the edit again from version {version}", "version",
                    headers={"X-Current-Version": str(version)},
                    extra=None if public is None else {"current": public})


def error_body(status: int, message: str, path: str | None = None,
               extra: dict[str, Any] | None = None) -> dict[str, Any]:
    detail: dict[str, Any] = {"status": status, "message": message}
    if path:
        detail["path"] = path
    detail.update(extra or {})
    return {"error": detail}


def error_response(status: int, message: str, path: str | None = None,
                   headers: dict[str, str] | None = None, extra: dict[str, Any] | None = None) -> JSONResponse:
    return JSONResponse(error_body(status, message, path, extra), status_code=status, headers=headers)


def responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """The OpenAPI `responses` entry documenting these error statuses of a route."""
    return {status: {"model": ErrorResponse, "description": DESCRIPTIONS[status]} for status in statuses}


DESCRIPTIONS = {
    400: "Malformed request: not JSON, not a readable file, a missing part",
    401: "No instructor token: send `Authorization: Bearer <token>`",
    403: "Wrong instructor token, or a read-only (lesson) preset",
    404: "No such preset, exercise, version or mesh",
    409: "Conflict: the slug is taken, or the edit started from a stale version (the message says the current one)",
    413: "Request body or uploaded file too large",
    422: "Invalid value: `path` names it (for a scene, the JSON path of the first bad value)",
    429: "This client is over a limit (render jobs per minute or at once, or wrong instructor tokens): retry after "
         "`Retry-After` seconds",
    500: "A bug: logged with its traceback and an incident id; the response shows only the id",
    501: "The renderer cannot run on this server (a library is missing)",
    503: "The render pool is saturated, a render worker died, or the database is unreachable: retry after "
         "`Retry-After` seconds",
    504: "The render took longer than the time limit",
    507: "The store of uploaded meshes is full (its quota, or the disk) and nothing can be removed",
}


# --------------------------------------------------------------------------- FastAPI's own errors


def _loc_path(loc: Sequence[int | str]) -> str:
    """`('body', 'tags', 0)` -> `tags[0]`; `('query', 'renderer')` -> `renderer`."""
    parts = list(loc)
    if parts and parts[0] in ("body", "query", "path", "header", "cookie", "form"):
        parts = parts[1:]
    out = ""
    for part in parts:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def _validation_message(err: dict[str, Any]) -> str:
    kind = err.get("type", "")
    msg = str(err.get("msg", "is not valid"))
    if kind == "missing":
        return "is required"
    if kind == "extra_forbidden":
        return "unknown field"
    if kind == "string_pattern_mismatch":
        pattern = (err.get("ctx") or {}).get("pattern", "")
        return f"must match {pattern}" if pattern else msg
    return msg[0].lower() + msg[1:] if msg else msg


def _is_json(content_type: str) -> bool:
    media = content_type.split(";", 1)[0].strip().lower()
    return media == "application/json" or (media.startswith("application/") and media.endswith("+json"))


async def request_validation_handler(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, RequestValidationError)
    errors = list(exc.errors())
    if not errors:
        return error_response(422, "the request is not valid")
    first = errors[0]
    if first.get("type") == "json_invalid":
        reason = (first.get("ctx") or {}).get("error", "JSON decode error")
        return error_response(400, f"the body is not valid JSON: {reason}")
    if tuple(first.get("loc", ())) == ("body",) and first.get("type") in ("model_attributes_type", "dict_type") \
            and not _is_json(request.headers.get("content-type", "")):
        given = request.headers.get("content-type")
        return error_response(400, "the body must be a JSON object sent with Content-Type: application/json "
                                   f"(got {f'Content-Type: {given}' if given else 'no Content-Type'})")
    path = _loc_path(first.get("loc", ()))
    message = _validation_message(first)
    return error_response(422, f"{path}: {message}" if path else message, path)


def allowed_methods(app: FastAPI, path: str) -> list[str]:
    """The methods the OpenAPI document has for `path` (`{param}` matching one path segment)."""
    segments = path.rstrip("/").split("/")
    methods: set[str] = set()
    for template, operations in app.openapi().get("paths", {}).items():
        parts = template.rstrip("/").split("/")
        if len(parts) == len(segments) and all(
                p == s or (p.startswith("{") and p.endswith("}") and s) for p, s in zip(parts, segments, strict=True)):
            methods |= {m.upper() for m in operations}
    return sorted(methods)


async def http_exception_handler(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, StarletteHTTPException)
    headers = dict(exc.headers or {})
    message = {404: f"nothing at {request.url.path}",
               405: f"{request.method} is not allowed on {request.url.path}"}.get(exc.status_code)
    if message is None:
        message = str(exc.detail) if exc.detail else "request failed"
    cause = exc.__cause__
    if exc.status_code == 400 and cause is not None:  # FastAPI could not decode the JSON body
        refusal = decoder_refusal(cause)
        if refusal is not None:
            message = f"the body is {refusal}"
        elif isinstance(cause, UnicodeDecodeError):
            message = f"the body is not valid JSON: it is not UTF-8 text (byte {cause.start})"
        else:
            message = f"the body is not valid JSON ({type(cause).__name__})"
    if exc.status_code == 405:
        # Starlette names the methods of the first route with this path only; list them all
        methods = allowed_methods(request.app, request.url.path)
        if methods:
            headers["Allow"] = ", ".join(methods)
            message += f" (allowed: {headers['Allow']})"
    return error_response(exc.status_code, message, headers=headers)


async def api_error_handler(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, ApiError)
    return error_response(exc.status, exc.message, exc.path, exc.headers, exc.extra)


async def client_gone_handler(request: Request, exc: Exception) -> Response:
    # 499, as nginx logs it: the client closed the request; no one receives this answer
    log.info("%s %s: the client went away; its job was cancelled", request.method, request.url.path)
    return Response(status_code=499)


def install_handlers(app: FastAPI) -> None:
    app.add_exception_handler(ApiError, api_error_handler)
    app.add_exception_handler(ClientGoneError, client_gone_handler)
    app.add_exception_handler(RequestValidationError, request_validation_handler)
    app.add_exception_handler(StarletteHTTPException, http_exception_handler)


# --------------------------------------------------------------------------- middleware


class BodyTooLargeError(StarletteHTTPException):
    def __init__(self, limit: int, path: str) -> None:
        super().__init__(413, f"the request body is larger than the limit of {limit} bytes for {path}")


async def _send_json(send: Send, status: int, body: dict[str, Any], headers: dict[str, str] | None = None) -> None:
    payload = json.dumps(body).encode()
    raw = [(b"content-type", b"application/json"), (b"content-length", str(len(payload)).encode())]
    raw += [(k.lower().encode(), v.encode()) for k, v in (headers or {}).items()]
    await send({"type": "http.response.start", "status": status, "headers": raw})
    await send({"type": "http.response.body", "body": payload})


class BodyLimitMiddleware:
    """413 for a request body over its limit: at once from Content-Length, or while it streams in.

    `limits` maps a path pattern (a regular expression matched in full against the path) to its
    limit, or to a function of the request's scope that answers it, the first that matches winning;
    every other path gets `default`.
    """

    def __init__(self, app: ASGIApp, default: int,
                 limits: dict[str, int | Callable[[Scope], int]] | None = None) -> None:
        self.app = app
        self.default = default
        self.limits = [(re.compile(pattern), limit) for pattern, limit in (limits or {}).items()]

    def limit_for(self, path: str, scope: Scope | None = None) -> int:
        for pattern, limit in self.limits:
            if pattern.fullmatch(path):
                return limit(scope or {}) if callable(limit) else limit
        return self.default

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        limit = self.limit_for(scope["path"], scope)
        declared = None
        for name, value in scope.get("headers", []):
            if name == b"content-length":
                try:
                    declared = int(value)
                except ValueError:
                    await _send_json(send, 400, error_body(400, "the Content-Length header is not a number"))
                    return
        if declared is not None and declared > limit:
            message = (f"the request body ({declared} bytes) is larger than the limit of {limit} bytes "
                       f"for {scope['path']}")
            await _send_json(send, 413, error_body(413, message), {"connection": "close"})
            return
        received = 0

        async def limited_receive() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > limit:
                    raise BodyTooLargeError(limit, scope["path"])
            return message

        await self.app(scope, limited_receive, send)


class CatchAllMiddleware:
    """Log an unexpected exception with its traceback and answer a JSON 500 that shows none."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = False

        async def tracking_send(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, receive, tracking_send)
        except ClientDisconnect:  # the client went away while its body was read: nobody to answer
            log.info("%s %s: the client went away before its body was read", scope.get("method"), scope.get("path"))
        except Exception:
            incident = uuid.uuid4().hex[:12]
            log.exception("incident %s: unexpected error in %s %s", incident, scope.get("method"), scope.get("path"))
            if started:
                raise  # the response is half sent; let the server drop the connection
            message = f"internal error (incident {incident}; the traceback is in the server log)"
            await _send_json(send, 500, error_body(500, message))
