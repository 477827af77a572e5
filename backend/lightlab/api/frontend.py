"""The built frontend (`frontend/dist`) at `/`, or a short page saying it is not built yet.

The folder is looked at on each request, so a frontend built while the service runs is served at
once. A path that is not a file and has no extension (a client-side route) gets `index.html`;
`/api/...` is never answered from here. The files are the router's default (not a mount at `/`),
so that a wrong method on an API path is a 405.
"""

from __future__ import annotations

import os
from pathlib import Path

from fastapi import FastAPI
from starlette.exceptions import HTTPException
from starlette.responses import HTMLResponse, Response
from starlette.staticfiles import StaticFiles
from starlette.types import Scope

NOT_BUILT = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>Lighting Lab</title>
<style>body{font:16px/1.5 system-ui,sans-serif;max-width:40em;margin:3em auto;padding:0 1em}
code{background:#eee;padding:.1em .3em;border-radius:3px}</style></head>
<body><h1>Lighting Lab</h1>
<p>The service is running, but the browser app is not built yet (there is no <code>frontend/dist</code>).
Build it with <code>npm run build</code>.</p>
<ul><li><a href="/docs">/docs</a>: the API, with its OpenAPI document</li>
<li><a href="/api/presets">/api/presets</a>: the lesson and instructor presets</li></ul>
</body></html>
"""


class FrontendFiles(StaticFiles):
    def __init__(self, directory: Path) -> None:
        super().__init__(directory=directory, html=True, check_dir=False)
        self.root = directory

    async def check_config(self) -> None:
        """The folder may not exist yet: that is answered per request."""

    async def get_response(self, path: str, scope: Scope) -> Response:
        # The request's own path, not `path` (normalized: "/api/meshes/../../x" would be "x"); a path with a
        # ".." segment is never a file of the app, nor a route of it, and is not redirected anywhere.
        raw = str(scope["path"])
        if raw == "/api" or raw.startswith("/api/") or path.split(os.sep, 1)[0] == "api" or ".." in raw.split("/"):
            raise HTTPException(status_code=404)
        if scope["method"] not in ("GET", "HEAD"):
            raise HTTPException(status_code=405, headers={"Allow": "GET, HEAD"})
        if not (self.root / "index.html").is_file():
            if path in (".", "index.html"):
                return HTMLResponse(NOT_BUILT)
            raise HTTPException(status_code=404)
        try:
            return await super().get_response(path, scope)
        except HTTPException as exc:
            is_route = exc.status_code == 404 and "." not in os.path.basename(path)
            if is_route:
                return await super().get_response(".", scope)
            raise


def install_frontend(app: FastAPI, directory: Path) -> None:
    """The frontend answers what no route matches at all (the router's default): a wrong method on an
    API path still gets the router's 405, an unknown API path a 404."""
    app.router.default = FrontendFiles(directory)
