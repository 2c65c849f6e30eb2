"""Run the app under uvicorn: on a given socket (tests and ``--port 0`` pick a free port) and in
the foreground for ``leaffab serve`` (Ctrl-C or SIGTERM stops it within a few seconds: running
work is cancelled and its worker processes killed, without a traceback).

The server defends itself on the wire: a request's line and headers must arrive within
:data:`HEADER_TIMEOUT_S` (a half-sent request is answered 408 and closed), an idle keep-alive
connection is closed after :data:`KEEP_ALIVE_S`, headers are at most :data:`MAX_HEADER_BYTES`, and
at most :data:`MAX_CONNECTIONS` connections are served at once (uvicorn answers 503 beyond). The
body's own timeout, the JSON limits and the cap on heavy work are the app's
(:mod:`leaffab.web.app`, :mod:`leaffab.web.worker`)."""

from __future__ import annotations

import socket
import threading
from dataclasses import dataclass
from pathlib import Path

MISSING_MESSAGE = ("leaffab serve needs the web extra: pip install 'leaffab[web]' (Starlette and uvicorn); "
                   "missing: {}")


def require_web() -> None:
    """A LeaffabError that says how to install the web framework when it is missing."""
    from leaffab.errors import LeaffabError

    missing = []
    for module in ("starlette", "uvicorn"):
        try:
            __import__(module)
        except ImportError:
            missing.append(module)
    if missing:
        raise LeaffabError(MISSING_MESSAGE.format(", ".join(missing)))


def bind(host: str, port: int) -> socket.socket:
    """A listening TCP socket on ``host:port`` (port 0: a free one)."""
    from leaffab.errors import LeaffabError

    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        raise LeaffabError(f"--host {host} --port {port}: cannot listen there ({exc.strerror})") from None
    sock.listen(128)
    sock.set_inheritable(True)
    return sock


def url_of(sock: socket.socket) -> str:
    host, port = sock.getsockname()[:2]
    return f"http://[{host}]:{port}/" if ":" in host else f"http://{host}:{port}/"


def prepare() -> None:
    """What must happen before the server's threads start: importing the libraries whose import
    changes the process's environment or stdout (:func:`leaffab.thirdparty.import_ezdxf`), so that
    no request thread ever sees that change."""
    from leaffab.thirdparty import import_ezdxf

    import_ezdxf()


HEADER_TIMEOUT_S = 10.0
"""A request line and its headers must arrive within this (Apache's RequestReadTimeout: header=20-40)."""

KEEP_ALIVE_S = 5.0
"""An idle keep-alive connection is closed after this (uvicorn's default)."""

MAX_HEADER_BYTES = 16 * 1024
"""Largest request line and headers (the page sends about 1 kB)."""

MAX_CONNECTIONS = 100
"""Connections served at once; uvicorn answers 503 beyond."""

SHUTDOWN_S = 2.0
"""On SIGINT/SIGTERM, running requests get this long before they are cancelled."""


def _protocol(header_timeout_s: float):
    """uvicorn's h11 protocol with a deadline for the request line and headers (uvicorn has none:
    a client that sends half a request line would hold its connection forever)."""
    from uvicorn.protocols.http.h11_impl import H11Protocol

    class GuardedH11Protocol(H11Protocol):
        _header_timer = None
        _timed_cycle = None

        def _arm(self) -> None:
            self._disarm()
            self._timed_cycle = self.cycle
            self._header_timer = self.loop.call_later(header_timeout_s, self._header_timeout)

        def _disarm(self) -> None:
            if self._header_timer is not None:
                self._header_timer.cancel()
                self._header_timer = None

        def _header_timeout(self) -> None:
            self._header_timer = None
            if not self.transport.is_closing() and self.cycle is self._timed_cycle:
                body = b"request headers did not arrive in time"
                self.transport.write(b"HTTP/1.1 408 Request Timeout\r\ncontent-type: text/plain; charset=utf-8\r\n"
                                     b"content-length: %d\r\nconnection: close\r\n\r\n%s" % (len(body), body))
                self.transport.close()

        def connection_made(self, transport) -> None:
            super().connection_made(transport)
            self._arm()

        def handle_events(self) -> None:
            super().handle_events()
            if self.cycle is not self._timed_cycle:
                self._disarm()  # the headers of a request are in

        def on_response_complete(self) -> None:
            super().on_response_complete()
            if not self.transport.is_closing():
                self._arm()  # the next request on this connection has its own deadline

        def connection_lost(self, exc) -> None:
            self._disarm()
            super().connection_lost(exc)

    return GuardedH11Protocol


class _QuietCancel:
    """A logging filter: a request cancelled because the server stops is no error to print."""

    def filter(self, record) -> bool:
        import asyncio

        exc = record.exc_info[1] if record.exc_info else None
        return not isinstance(exc, (asyncio.CancelledError, KeyboardInterrupt))


def _server(app, *, header_timeout_s: float = HEADER_TIMEOUT_S):
    import logging

    import uvicorn

    prepare()
    config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="off",
                            timeout_graceful_shutdown=SHUTDOWN_S, timeout_keep_alive=KEEP_ALIVE_S,
                            limit_concurrency=MAX_CONNECTIONS, h11_max_incomplete_event_size=MAX_HEADER_BYTES,
                            http=_protocol(header_timeout_s))
    server = uvicorn.Server(config)
    for name in ("uvicorn.error", "uvicorn"):
        logging.getLogger(name).addFilter(_QuietCancel())
    return server


def serve_forever(app, sock: socket.socket) -> None:
    """Serve until SIGINT or SIGTERM (uvicorn handles them, closes the socket, cancels what still
    runs after :data:`SHUTDOWN_S`, then raises the signal again, which the CLI reports)."""
    _server(app).run(sockets=[sock])


@dataclass
class Background:
    """A server in a thread (tests, benchmark): ``url``; ``stop()`` shuts it down and joins."""

    url: str
    _server: object
    _thread: threading.Thread
    _sock: socket.socket

    def stop(self) -> None:
        self._server.should_exit = True
        self._thread.join(timeout=30)
        self._sock.close()


def serve_in_thread(design_path: Path | None = None, host: str = "127.0.0.1", *,
                    header_timeout_s: float = HEADER_TIMEOUT_S, **app_options) -> Background:
    """Start a server on a free port of ``host`` in a daemon thread and wait until it accepts;
    ``app_options`` go to :func:`leaffab.web.app.create_app`."""
    from leaffab.web.app import create_app

    sock = bind(host, 0)
    server = _server(create_app(design_path, **app_options), header_timeout_s=header_timeout_s)
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    for _ in range(600):
        if server.started:
            break
        threading.Event().wait(0.05)
    return Background(url_of(sock), server, thread, sock)
