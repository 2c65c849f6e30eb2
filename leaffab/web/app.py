"""The Starlette application of ``leaffab serve``: the page, its static files and a JSON API.

Requests are stateless: each one carries the whole design (the page's design table), so two tabs
never see each other's designs. Only uploaded test data are kept, in memory, by content
(:mod:`leaffab.web.store`). Work runs in Starlette's thread pool so that one slow build does not
stall the page's other requests.
"""

from __future__ import annotations

import asyncio
import json
import math
import os
import re
import threading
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
from leaffab.web.jobs import Busy as JobsFull
from leaffab.web.jobs import Jobs
from leaffab.web.schema_json import schema_json
from leaffab.web.store import Store, safe_name
from leaffab.web.worker import Busy, HeavyGate, run_isolated

MAX_BODY_BYTES = 16 * 1024 * 1024
"""Largest request body: a design is a few kB, a test export a few MB."""

CSP = ("default-src 'self'; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'; "
       "connect-src 'self'; object-src 'none'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'")


BODY_BASE_S = 10.0
"""A request body may take this long, plus one second per :data:`BODY_MIN_RATE` bytes received
(Apache's RequestReadTimeout default is body=20,MinRate=500): a 16 MB upload on a slow network
is fine, a body trickled at 1 byte/s is not."""

BODY_MIN_RATE = 500
"""Bytes per second a body must keep up after :data:`BODY_BASE_S`."""

MAX_JSON_DEPTH = 32
"""Deepest nesting of a JSON request (a design document nests 4 deep)."""

MAX_NUMBER_CHARS = 40
"""Longest number in a JSON request (a float's repr has at most 24 characters)."""

HEAVY_SLOTS = max(1, min(4, os.cpu_count() or 1))
"""Heavy requests (uploads, calibrations, laser layers, build ZIPs) that run at once, one a core."""

HEAVY_QUEUE = 8
"""Heavy requests that may wait for a slot; beyond them the answer is 503 "busy"."""


def _error_body(message: str) -> dict:
    return {"errors": [{"message": message, "section": None, "key": None, "index": None}]}


class BodyGuard:
    """ASGI middleware: refuse a request body over ``limit`` bytes with 413, by its declared length
    and by what actually arrives (a chunked body declares none), and one that arrives slower than
    :data:`BODY_BASE_S` plus :data:`BODY_MIN_RATE` with 408."""

    def __init__(self, app, limit: int = MAX_BODY_BYTES, base_s: float = BODY_BASE_S,
                 min_rate: float = BODY_MIN_RATE):
        self.app, self.limit, self.base_s, self.min_rate = app, limit, base_s, min_rate

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        for name, value in scope.get("headers", ()):
            if name == b"content-length" and (not value.isdigit() or int(value) > self.limit):
                return await _too_large(self.limit)(scope, receive, send)
        seen = 0
        start = asyncio.get_running_loop().time()
        started = False

        async def guarded():
            nonlocal seen
            left = start + self.base_s + seen / self.min_rate - asyncio.get_running_loop().time()
            try:
                message = await asyncio.wait_for(receive(), max(left, 0.001))
            except asyncio.TimeoutError:
                raise _BodyTooSlow from None
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > self.limit:
                    raise _BodyTooLarge
            return message

        async def tracking(message):
            nonlocal started
            started = started or message["type"] == "http.response.start"
            await send(message)

        try:
            await self.app(scope, guarded, tracking)
        except _BodyTooLarge:
            if not started:
                await _too_large(self.limit)(scope, receive, send)
        except _BodyTooSlow:
            if not started:
                await JSONResponse(_error_body(f"the request body came too slowly (less than {self.min_rate:g} "
                                               "bytes per second)"), status_code=408,
                                   headers={"connection": "close"})(scope, receive, send)


class _BodyTooLarge(Exception):
    pass


class _BodyTooSlow(Exception):
    pass


def _too_large(limit: int) -> Response:
    return JSONResponse(_error_body(f"request body over {limit // (1024 * 1024)} MB"), status_code=413)


class BadRequest(LeaffabError):
    """A request body that is no design document at all (not JSON, nested or sized beyond the
    limits): answered 400, not as a field error."""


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


def _bounded_number(text: str):
    if len(text) > MAX_NUMBER_CHARS:
        raise BadRequest(f"a number of {len(text):,} characters; at most {MAX_NUMBER_CHARS} are read")
    return text


def _depth(raw: bytes) -> int:
    """Deepest nesting of ``[`` and ``{`` outside JSON strings; linear (a cheap count first)."""
    if raw.count(b"[") + raw.count(b"{") <= MAX_JSON_DEPTH:
        return 0
    depth = deepest = 0
    for m in re.finditer(rb'[\[\]{}]|"(?:[^"\\]|\\.)*"', raw):
        ch = m.group(0)
        if ch in (b"[", b"{"):
            depth += 1
            deepest = max(deepest, depth)
        elif ch in (b"]", b"}"):
            depth -= 1
    return deepest


def parse_json(raw: bytes) -> dict:
    """A request's JSON object, or :class:`BadRequest` (400): not JSON, nested deeper than
    :data:`MAX_JSON_DEPTH`, a number longer than :data:`MAX_NUMBER_CHARS` or not finite."""
    depth = _depth(raw)
    if depth > MAX_JSON_DEPTH:
        raise BadRequest(f"the request nests {depth:,} deep; a design document nests at most {MAX_JSON_DEPTH}")

    def number(text: str, kind=float):
        value = kind(_bounded_number(text))
        if kind is float and not math.isfinite(value):
            raise BadRequest(f"the number {text} is not finite")
        return value

    def constant(text: str):
        raise BadRequest(f"{text} is not a number JSON allows")

    try:
        doc = json.loads(raw, parse_int=lambda t: number(t, int), parse_float=number, parse_constant=constant)
    except (ValueError, UnicodeDecodeError, RecursionError) as exc:
        if isinstance(exc, BadRequest):
            raise
        raise BadRequest("the request is not JSON") from None
    if not isinstance(doc, dict):
        raise BadRequest("expected a JSON object")
    return doc


async def _json_body(request: Request) -> dict:
    return parse_json(await request.body())


def create_app(design_path: Path | None = None, *, allowed_hosts=("127.0.0.1", "localhost"),
               heavy_slots: int = HEAVY_SLOTS, heavy_queue: int = HEAVY_QUEUE, body_base_s: float = BODY_BASE_S
               ) -> Starlette:
    """The app for one server; ``design_path`` is the design the page opens with. ``heavy_slots``
    and ``heavy_queue`` size the gate of heavy requests; ``body_base_s`` the body timeout."""
    store = Store()
    initial = adapters.initial_state(design_path, store)
    static = Path(__file__).resolve().parent / "static"
    gate = HeavyGate(heavy_slots, heavy_queue)

    def guarded(work):
        async def endpoint(request: Request):
            try:
                return await work(request)
            except BadRequest as exc:
                return _errors(exc, 400)
            except LeaffabError as exc:
                return _errors(exc)
            except Busy:
                return JSONResponse(_error_body("the server is busy with other builds and uploads; try again in a "
                                                "moment"), status_code=503, headers={"retry-after": "5"})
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
        result = None
        if design.calibration is not None:
            result = store.calibration(adapters.calibration_key(design, entry))
            if result is None:
                async with gate:
                    result = await adapters.calibration_result(design, entry, store)
        return JSONResponse(await run_in_threadpool(adapters.quick_views, design, entry, store, result))

    async def folded(request: Request):
        design, _ = await design_of(request)
        return JSONResponse(await run_in_threadpool(adapters.folded_views, design))

    async def layers(request: Request):
        design, _ = await design_of(request)
        async with gate:
            return JSONResponse(await run_isolated(adapters.layer_views, design, what="laser layers"))

    async def design_toml(request: Request):
        design, _ = adapters.design_from_document(await _json_body(request), store, need_data=False)
        name = adapters.design_file_name(design)
        return Response(adapters.design_toml(design).encode(), media_type="application/toml",
                        headers={"content-disposition": f'attachment; filename="{name}"'})

    async def build_zip(request: Request):
        design, entry = await design_of(request)
        async with gate:
            children = []
            build = asyncio.get_running_loop().run_in_executor(
                None, lambda: adapters.build_zip(design, entry, on_process=children.append))
            try:
                data = await build
            except asyncio.CancelledError:  # the client left or the server stops: so does the build
                for proc in children:
                    if proc.poll() is None:
                        proc.kill()
                raise
        name = adapters.design_file_name(design)[: -len(".toml")] + "-build.zip"
        return Response(data, media_type="application/zip",
                        headers={"content-disposition": f'attachment; filename="{name}"'})

    async def upload_design(request: Request):
        label = request.query_params.get("name", "design.toml")
        content = await request.body()
        async with gate:
            doc = await run_isolated(adapters.parse_design_upload, content, label, what="the uploaded design file")
        return JSONResponse({"design": doc, "data_name": (doc.get("calibration") or {}).get("data")})

    async def upload_data(request: Request):
        content = await request.body()
        if not content:
            raise LeaffabError("[calibration] data: the uploaded file is empty")
        name = safe_name(request.query_params.get("name", "data.csv"))
        async with gate:
            await run_isolated(adapters.check_upload, content, name, what="[calibration] data: the uploaded file")
        entry = store.add(name, content)
        return JSONResponse({"data_id": store.key(entry), "data_name": entry.name, "bytes": len(content)})

    jobs = Jobs(max_running=max(heavy_slots, 1))

    async def slot():
        """A slot of the heavy-work gate held by a job for its whole run (not just its request):
        the release it returns may be called from the job's thread, once or more."""
        await gate.__aenter__()  # Busy (503) at once when every slot and the queue are taken
        loop = asyncio.get_running_loop()
        held = [True]
        lock = threading.Lock()

        def release() -> None:
            with lock:
                if not held:
                    return
                held.clear()
            try:
                loop.call_soon_threadsafe(lambda: loop.create_task(gate.__aexit__(None, None, None)))
            except RuntimeError:  # the loop has closed: the server has stopped
                pass

        return release

    async def start_job(kind: str, work):
        release = await slot()
        try:
            return JSONResponse(jobs.start(kind, work, on_end=release).status())
        except BaseException:
            release()
            raise

    async def start_build(request: Request):
        design, entry = await design_of(request)
        name = adapters.design_file_name(design)[: -len(".toml")] + "-build.zip"

        def work(job):
            def keep(proc):
                job.on_cancel = proc.kill
            data = adapters.build_zip(design, entry, progress=job.progress, on_process=keep)
            return {"bytes": data, "media": "application/zip", "filename": name}

        return await start_job("build.zip", work)

    async def start_window(request: Request):
        design, entry = await design_of(request)
        result = None
        if design.calibration is not None:  # the upload is read in a worker process, as for the views
            result = store.calibration(adapters.calibration_key(design, entry))
            if result is None:
                async with gate:
                    result = await adapters.calibration_result(design, entry, store)
        return await start_job("window", lambda job: adapters.window_view(design, entry, store, result=result,
                                                                          progress=job.progress))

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
            except JobsFull as exc:
                return JSONResponse(_error_body(str(exc)), status_code=503, headers={"retry-after": "5"})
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
        Middleware(BodyGuard, base_s=body_base_s),
        Middleware(SecurityHeaders),
        # A page elsewhere cannot reach this server through a rebound DNS name.
        Middleware(TrustedHostMiddleware, allowed_hosts=list(allowed_hosts)),
    ]
    app = Starlette(routes=routes, middleware=middleware)
    app.state.jobs = jobs  # the server cancels them when it stops (leaffab.web.server)
    return app
