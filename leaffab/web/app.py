"""The Starlette application of ``leaffab serve``: the page, its static files and a JSON API.

Requests are stateless: each one carries the whole design (the page's design table), so two tabs
never see each other's designs. Only uploaded test data are kept, in memory, by content
(:mod:`leaffab.web.store`). Work runs in Starlette's thread pool so that one slow build does not
stall the page's other requests.
"""

from __future__ import annotations

import json
from pathlib import Path

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from leaffab.errors import LeaffabError
from leaffab.web import adapters
from leaffab.web.fielderrors import field_error
from leaffab.web.jobs import Busy, Jobs
from leaffab.web.schema_json import schema_json
from leaffab.web.store import Store, safe_name

MAX_BODY_BYTES = 16 * 1024 * 1024
"""Largest request body: a design is a few kB, a test export a few MB."""

CSP = ("default-src 'self'; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'; "
       "connect-src 'self'; object-src 'none'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'")


class BodyLimit:
    """ASGI middleware: refuse a request body over ``limit`` bytes with 413, by its declared length
    and by what actually arrives (a chunked body declares none)."""

    def __init__(self, app, limit: int = MAX_BODY_BYTES):
        self.app, self.limit = app, limit

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        for name, value in scope.get("headers", ()):
            if name == b"content-length" and (not value.isdigit() or int(value) > self.limit):
                return await _too_large(self.limit)(scope, receive, send)
        seen = 0

        async def limited():
            nonlocal seen
            message = await receive()
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > self.limit:
                    raise _BodyTooLarge
            return message

        try:
            await self.app(scope, limited, send)
        except _BodyTooLarge:
            await _too_large(self.limit)(scope, receive, send)


class _BodyTooLarge(Exception):
    pass


def _too_large(limit: int) -> Response:
    return JSONResponse({"errors": [{"message": f"request body over {limit // (1024 * 1024)} MB", "section": None,
                                     "key": None, "index": None}]}, status_code=413)


class SecurityHeaders:
    """ASGI middleware: a Content-Security-Policy that lets the page load nothing from elsewhere."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        async def with_headers(message):
            if message["type"] == "http.response.start":
                headers = list(message.get("headers", []))
                headers += [(b"content-security-policy", CSP.encode()), (b"x-content-type-options", b"nosniff"),
                            (b"referrer-policy", b"no-referrer"), (b"cache-control", b"no-store")]
                message = {**message, "headers": headers}
            await send(message)

        await self.app(scope, receive, with_headers)


def _errors(exc: LeaffabError, status: int = 200) -> JSONResponse:
    # 200: a refused value is an ordinary answer to "what does this design give?" (a 4xx would
    # also be logged as a failed load in the browser's console on every keystroke).
    return JSONResponse({"errors": [field_error(str(exc)).to_json_dict()]}, status_code=status)


async def _json_body(request: Request) -> dict:
    try:
        doc = json.loads(await request.body())
    except (ValueError, UnicodeDecodeError):
        raise LeaffabError("the request is not JSON") from None
    if not isinstance(doc, dict):
        raise LeaffabError("expected a JSON object")
    return doc


def create_app(design_path: Path | None = None, *, allowed_hosts=("127.0.0.1", "localhost")) -> Starlette:
    """The app for one server; ``design_path`` is the design the page opens with."""
    store = Store()
    initial = adapters.initial_state(design_path, store)
    static = Path(__file__).resolve().parent / "static"

    def guarded(work):
        async def endpoint(request: Request):
            try:
                return await work(request)
            except LeaffabError as exc:
                return _errors(exc)
        return endpoint

    async def index(request: Request):
        return Response((static / "index.html").read_bytes(), media_type="text/html; charset=utf-8")

    async def schema(request: Request):
        return JSONResponse(schema_json())

    async def initial_design(request: Request):
        return JSONResponse(initial)

    async def design_of(request: Request):
        return adapters.design_from_document(await _json_body(request), store)

    async def views(request: Request):
        design, entry = await design_of(request)
        return JSONResponse(await run_in_threadpool(adapters.quick_views, design, entry, store))

    async def folded(request: Request):
        design, _ = await design_of(request)
        return JSONResponse(await run_in_threadpool(adapters.folded_views, design))

    async def layers(request: Request):
        design, _ = await design_of(request)
        return JSONResponse(await run_in_threadpool(adapters.layer_views, design))

    async def design_toml(request: Request):
        design, _ = adapters.design_from_document(await _json_body(request), store, need_data=False)
        name = adapters.design_file_name(design)
        return Response(adapters.design_toml(design).encode(), media_type="application/toml",
                        headers={"content-disposition": f'attachment; filename="{name}"'})

    async def build_zip(request: Request):
        design, entry = await design_of(request)
        data = await run_in_threadpool(adapters.build_zip, design, entry)
        name = adapters.design_file_name(design)[: -len(".toml")] + "-build.zip"
        return Response(data, media_type="application/zip",
                        headers={"content-disposition": f'attachment; filename="{name}"'})

    async def upload_design(request: Request):
        label = request.query_params.get("name", "design.toml")
        doc = await run_in_threadpool(adapters.parse_design_upload, await request.body(), label)
        return JSONResponse({"design": doc, "data_name": (doc.get("calibration") or {}).get("data")})

    async def upload_data(request: Request):
        content = await request.body()
        if not content:
            raise LeaffabError("[calibration] data: the uploaded file is empty")
        entry = store.add(safe_name(request.query_params.get("name", "data.csv")), content)
        return JSONResponse({"data_id": store.key(entry), "data_name": entry.name, "bytes": len(content)})

    jobs = Jobs()

    async def start_build(request: Request):
        design, entry = await design_of(request)
        name = adapters.design_file_name(design)[: -len(".toml")] + "-build.zip"

        def work(job):
            def keep(proc):
                job.on_cancel = proc.kill
            data = adapters.build_zip(design, entry, progress=job.progress, on_process=keep)
            return {"bytes": data, "media": "application/zip", "filename": name}

        return JSONResponse(jobs.start("build.zip", work).status())

    async def start_window(request: Request):
        design, entry = await design_of(request)
        job = jobs.start("window", lambda job: adapters.window_view(design, entry, store, progress=job.progress))
        return JSONResponse(job.status())

    def job_of(request: Request):
        job = jobs.get(request.path_params["job"])
        if job is None:
            raise LeaffabError("no such job (it finished more than ten minutes ago, or this server restarted)")
        return job

    async def job_status(request: Request):
        job = job_of(request)
        status = job.status()
        if status["state"] == "done" and job.kind == "window":
            status["result"] = job.result
        if status["state"] == "error":  # at its field, as every other error of the page
            status["errors"] = [field_error(status["error"]).to_json_dict()]
        return JSONResponse(status)

    async def job_result(request: Request):
        job = job_of(request)
        if job.state != "done":
            raise LeaffabError(f"the job is {job.state}, not done")
        r = job.result
        if isinstance(r, dict) and "bytes" in r:
            return Response(r["bytes"], media_type=r["media"],
                            headers={"content-disposition": f'attachment; filename="{r["filename"]}"'})
        return JSONResponse(r)

    async def job_cancel(request: Request):
        job = job_of(request)
        job.cancel()
        return JSONResponse(job.status())

    def busy_guarded(work):
        async def checked(request: Request):
            try:
                return await work(request)
            except Busy as exc:
                return JSONResponse({"errors": [{"message": str(exc), "section": None, "key": None, "index": None}]},
                                    status_code=503, headers={"retry-after": "5"})
        return guarded(checked)

    routes = [
        Route("/", index),
        Route("/api/schema", schema),
        Route("/api/initial", initial_design),
        Route("/api/views", guarded(views), methods=["POST"]),
        Route("/api/folded", guarded(folded), methods=["POST"]),
        Route("/api/layers", guarded(layers), methods=["POST"]),
        Route("/api/design.toml", guarded(design_toml), methods=["POST"]),
        Route("/api/build.zip", guarded(build_zip), methods=["POST"]),
        Route("/api/upload/design", guarded(upload_design), methods=["POST"]),
        Route("/api/upload/data", guarded(upload_data), methods=["POST"]),
        Route("/api/jobs/build.zip", busy_guarded(start_build), methods=["POST"]),
        Route("/api/jobs/window", busy_guarded(start_window), methods=["POST"]),
        Route("/api/jobs/{job}", guarded(job_status), methods=["GET"]),
        Route("/api/jobs/{job}", guarded(job_cancel), methods=["DELETE"]),
        Route("/api/jobs/{job}/result", guarded(job_result), methods=["GET"]),
        Mount("/static", StaticFiles(directory=static), name="static"),
    ]
    middleware = [
        Middleware(BodyLimit),
        Middleware(SecurityHeaders),
        # A page elsewhere cannot reach this server through a rebound DNS name.
        Middleware(TrustedHostMiddleware, allowed_hosts=list(allowed_hosts)),
    ]
    return Starlette(routes=routes, middleware=middleware)
