"""Headers on every answer that tell a browser what the lab's pages may do.

`X-Content-Type-Options: nosniff` keeps a browser from reading a JSON error or an uploaded mesh's
JSON as a script or a page. The Content-Security-Policy allows the lab's own scripts, styles and
fetches only (images also as `data:` and `blob:`, which the comparison's heatmaps and the snapshots
are), no plugins, no `<base>` tricks; `frame-ancestors` is a setting, since an exercise is meant to
be embedded in a course's pages. The API's documentation (`/docs`, `/redoc`) loads Swagger UI and
ReDoc from their CDN with an inline script, so those two pages get a policy that allows that; so
does the example host page of the embed (`/embed-example.html`, a stand-in for a course's own page,
which frames any lab address it is given).
"""

from __future__ import annotations

from starlette.types import ASGIApp, Message, Receive, Scope, Send

DOCS_PATHS = ("/docs", "/redoc")
EXAMPLE_PATHS = ("/embed-example.html",)
DOCS_CDN = "https://cdn.jsdelivr.net"


def content_security_policy(frame_ancestors: str, *, page: str = "lab") -> str:
    """The policy of the lab's pages (`lab`), of the API's documentation (`docs`) or of the embed's
    example host page (`example`)."""
    scripts, styles, images, frames = "'self'", "'self'", "'self' data: blob:", "'self'"
    if page == "docs":
        scripts = styles = f"'self' 'unsafe-inline' {DOCS_CDN}"
        images = f"'self' data: {DOCS_CDN} https://fastapi.tiangolo.com"
    elif page == "example":
        scripts = styles = "'self' 'unsafe-inline'"
        frames = "http: https:"
    return "; ".join([
        "default-src 'self'", f"script-src {scripts}", f"style-src {styles}", f"img-src {images}",
        "connect-src 'self'", "worker-src 'self' blob:", f"frame-src {frames}", "object-src 'none'",
        "base-uri 'none'", "form-action 'self'", f"frame-ancestors {frame_ancestors}",
    ])


class SecurityHeadersMiddleware:
    def __init__(self, app: ASGIApp, frame_ancestors: str = "*") -> None:
        self.app = app
        self.policies = {page: content_security_policy(frame_ancestors, page=page).encode()
                         for page in ("lab", "docs", "example")}

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        path = scope["path"]
        policy = self.policies["docs" if path in DOCS_PATHS else "example" if path in EXAMPLE_PATHS else "lab"]

        async def with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = [(k, v) for k, v in message.get("headers", [])
                           if k.lower() not in (b"x-content-type-options", b"content-security-policy")]
                headers += [(b"x-content-type-options", b"nosniff"), (b"content-security-policy", policy),
                            (b"referrer-policy", b"same-origin")]
                message = {**message, "headers": headers}
            await send(message)

        await self.app(scope, receive, with_headers)
