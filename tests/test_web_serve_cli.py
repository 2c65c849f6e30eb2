"""`leaffab serve` as a process: prints its URL, answers on loopback, warns for another host, stops
cleanly on Ctrl-C and leaves no temporary files behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")


def start(*args, tmp: Path):
    env = {**os.environ, "TMPDIR": str(tmp)}
    proc = subprocess.Popen([sys.executable, "-m", "leaffab", "serve", "--port", "0", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env, stdin=subprocess.DEVNULL)
    line = proc.stdout.readline()
    assert line.startswith("leaffab serve: http://"), (line, proc.stderr.read() if proc.poll() is not None else "")
    return proc, line.split()[2]


def test_serve_prints_its_loopback_url_and_stops_cleanly_on_ctrl_c(tmp_path):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    proc, url = start(tmp=tmp)
    try:
        assert url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(url, timeout=30) as r:
            assert b"/static/app.js" in r.read()
        # A build makes and removes a temporary folder (TMPDIR is the test's own).
        body = urllib.request.urlopen(url + "api/initial", timeout=30).read()
        req = urllib.request.Request(url + "api/build.zip", data=body, method="POST",
                                     headers={"content-type": "application/json"})
        assert urllib.request.urlopen(req, timeout=300).read()[:2] == b"PK"
    finally:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    assert proc.returncode in (0, 130)
    assert "Traceback" not in err
    assert list(tmp.iterdir()) == []


def test_serve_on_another_host_warns(tmp_path):
    proc, url = start("--host", "0.0.0.0", tmp=tmp_path)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert url.startswith("http://0.0.0.0:")
    assert "leaffab: warning: --host 0.0.0.0" in err


def test_serve_refuses_a_bad_port_in_one_line(tmp_path):
    r = subprocess.run([sys.executable, "-m", "leaffab", "serve", "--port", "70000"], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 2 and r.stderr.startswith("leaffab: error: --port 70000")


def test_the_server_imports_ezdxf_before_its_threads_start():
    # ezdxf's import swaps XDG_CONFIG_HOME and stdout for the whole process (leaffab.thirdparty);
    # before, the first build in a request thread did that while the server's other threads ran.
    code = """
import os, sys, threading
seen = []
start = threading.Thread.start
def spy(self):
    seen.append(("ezdxf" in sys.modules, os.environ.get("XDG_CONFIG_HOME")))
    start(self)
threading.Thread.start = spy
from leaffab.web.server import serve_in_thread
bg = serve_in_thread()
bg.stop()
print(seen[0][0], seen[0][1] == os.environ.get("XDG_CONFIG_HOME"))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["True", "True"]
