"""Run the app under uvicorn: on a given socket (tests and ``--port 0`` pick a free port) and in
the foreground for ``leaffab serve`` (Ctrl-C stops it; uvicorn shuts down cleanly)."""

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


def _server(app):
    import uvicorn

    prepare()
    config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="off", timeout_graceful_shutdown=5)
    return uvicorn.Server(config)


def serve_forever(app, sock: socket.socket) -> None:
    """Serve until Ctrl-C (uvicorn handles SIGINT/SIGTERM and closes the socket)."""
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


def serve_in_thread(design_path: Path | None = None, host: str = "127.0.0.1") -> Background:
    """Start a server on a free port of ``host`` in a daemon thread and wait until it accepts."""
    from leaffab.web.app import create_app

    sock = bind(host, 0)
    server = _server(create_app(design_path))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    for _ in range(600):
        if server.started:
            break
        threading.Event().wait(0.05)
    return Background(url_of(sock), server, thread, sock)
