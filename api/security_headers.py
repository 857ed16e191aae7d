"""ASGI middleware that adds security headers to every response, and a CSP to HTML pages.

``X-Content-Type-Options: nosniff`` stops a browser from reading JSON or telemetry as script;
the Content-Security-Policy of an HTML page (the trace viewer, the API docs) allows scripts,
styles and images from this origin and the inline ones the pages carry, and nothing else
(OWASP Secure Headers Project; MDN, Content-Security-Policy).
"""

from __future__ import annotations

from starlette.types import ASGIApp, Message, Receive, Scope, Send

# Every page is served with what it needs: the viewer's Plotly bundle and the docs' Swagger UI
# assets come from this origin (docs/viewer.md), so no other origin is allowed.
HTML_POLICY = (
    "default-src 'self'; script-src 'self' 'unsafe-inline'; style-src 'self' 'unsafe-inline'; "
    "img-src 'self' data: blob:; font-src 'self' data:; connect-src 'self'; frame-ancestors 'none'; "
    "base-uri 'self'; form-action 'self'"
)
ALWAYS = ((b"x-content-type-options", b"nosniff"),)
HTML = (
    (b"content-security-policy", HTML_POLICY.encode()),
    (b"x-frame-options", b"DENY"),
    (b"referrer-policy", b"no-referrer"),
)


class SecurityHeaders:
    """Add ``nosniff`` to every HTTP response, a CSP and framing policy to ``text/html`` ones."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Pass the request on; amend the response start message."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def amended(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = list(message.get("headers", []))
                names = {name.lower() for name, _ in headers}
                extra = list(ALWAYS)
                content_type = next((v for n, v in headers if n.lower() == b"content-type"), b"")
                if content_type.startswith(b"text/html"):
                    extra += HTML
                headers += [(n, v) for n, v in extra if n not in names]
                message = {**message, "headers": headers}
            await send(message)

        await self.app(scope, receive, amended)
