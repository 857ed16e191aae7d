"""The API documentation page (Swagger UI at ``/docs``) served with no network.

FastAPI's default pages load Swagger UI and ReDoc from a CDN, so ``/docs`` is blank on a cell
without internet. The same assets ship inside the ``fastapi-offline`` package (MIT); they are
served from ``/static/docs`` and the page points there. ReDoc is not offered: its bundle fetches
its logo from its vendor's CDN.
"""

from __future__ import annotations

from importlib import resources

from fastapi import FastAPI
from fastapi.openapi.docs import get_swagger_ui_html
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles

STATIC = "/static/docs"
FAVICON = "data:,"  # no icon request at all


def install(app: FastAPI) -> None:
    """Mount the bundled assets and add the ``/docs`` page (to an app made with ``docs_url=None``)."""
    assets = resources.files("fastapi_offline") / "static"
    app.mount(STATIC, StaticFiles(directory=str(assets)), name="docs-assets")
    openapi_url = app.openapi_url or "/openapi.json"

    @app.get("/docs", include_in_schema=False)
    def swagger() -> HTMLResponse:
        return get_swagger_ui_html(
            openapi_url=openapi_url,
            title=f"{app.title} · API",
            swagger_js_url=f"{STATIC}/swagger-ui-bundle.js",
            swagger_css_url=f"{STATIC}/swagger-ui.css",
            swagger_favicon_url=FAVICON,
        )

