"""The built frontend (`Settings.frontend_dir`: `frontend/dist` in a checkout) at `/`, or a short page saying
where it was looked for and how to build it.

The folder is looked at on each request, so a frontend built while the service runs is served at
once. A path that is not a file and has no extension (a client-side route) gets `index.html`;
`/api/...` is never answered from here. The files are the router's default (not a mount at `/`),
so that a wrong method on an API path is a 405.
"""

from __future__ import annotations

import gzip
import html
import os
from pathlib import Path

from fastapi import FastAPI
from starlette.datastructures import Headers
from starlette.exceptions import HTTPException
from starlette.responses import FileResponse, HTMLResponse, Response
from starlette.staticfiles import PathLike, StaticFiles
from starlette.types import Scope

from .meshstore import ByteLRU

# Text files are sent gzip-compressed to a browser that takes it (the script is 279 KB, 92 KB gzipped: a
# school's network feels the difference); images and the like are sent as they are.
COMPRESSED_SUFFIXES = (".js", ".css", ".html", ".svg", ".json", ".map", ".txt")

NOT_BUILT = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>Lighting Lab</title>
<style>body{font:16px/1.5 system-ui,sans-serif;max-width:40em;margin:3em auto;padding:0 1em}
code{background:#eee;padding:.1em .3em;border-radius:3px}</style></head>
<body><h1>Lighting Lab</h1>
<p>The service is running, but the browser app is not built yet: there is no <code>index.html</code> in
<code>{directory}</code>. Build it with <code>npm run build</code> in the repository (it writes
<code>frontend/dist</code>), and start <code>lightlab serve</code> from the repository's root, or give the built
folder with <code>lightlab serve --frontend-dir DIR</code> or <code>LIGHTLAB_FRONTEND_DIR</code>.</p>
<ul><li><a href="/docs">/docs</a>: the API, with its OpenAPI document</li>
<li><a href="/api/presets">/api/presets</a>: the lesson and instructor presets</li></ul>
</body></html>
"""


class FrontendFiles(StaticFiles):
    def __init__(self, directory: Path) -> None:
        super().__init__(directory=directory, html=True, check_dir=False)
        self.root = directory
        self.compressed = ByteLRU(16 * 1024 * 1024)  # by path, size and time: a new build is compressed anew

    async def check_config(self) -> None:
        """The folder may not exist yet: that is answered per request."""

    def file_response(self, full_path: PathLike, stat_result: os.stat_result, scope: Scope,
                      status_code: int = 200) -> Response:
        """Starlette's answer (with its 304 for a matching If-None-Match), gzip-compressed for a text file when
        the request accepts it. Its ETag becomes weak (W/): the bytes differ, the file is the same."""
        response = super().file_response(full_path, stat_result, scope, status_code)
        accepts = "gzip" in Headers(scope=scope).get("accept-encoding", "").lower()
        if not (isinstance(response, FileResponse) and scope["method"] == "GET" and accepts
                and str(full_path).endswith(COMPRESSED_SUFFIXES)):
            return response
        key = f"{full_path}:{stat_result.st_size}:{stat_result.st_mtime_ns}"
        body = self.compressed.get(key)
        if body is None:
            with open(full_path, "rb") as f:
                body = gzip.compress(f.read(), compresslevel=6, mtime=0)
            self.compressed.put(key, body)
        headers = {k: v for k, v in response.headers.items() if k.lower() not in ("content-length", "etag")}
        headers["etag"] = "W/" + response.headers["etag"]
        headers.update({"content-encoding": "gzip", "vary": "Accept-Encoding"})
        return Response(body, status_code=status_code, headers=headers)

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
                return HTMLResponse(NOT_BUILT.replace("{directory}", html.escape(str(self.root))))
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
