"""`leaffab serve` defends itself: header and body timeouts on the wire, JSON depth and number
limits answered 400 (never 500), uploads and heavy work in worker processes with their own memory
limit, a cap on concurrent heavy requests answered "busy", and a quick, quiet stop on SIGINT and
SIGTERM. Servers run on loopback only, with short timeouts, and every loop is bounded."""

from __future__ import annotations

import asyncio
import copy
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor

import pytest

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")
pytest.importorskip("httpx")

import warnings  # noqa: E402

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient  # noqa: E402

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import _hostile as h  # noqa: E402
from leaffab.errors import LeaffabError  # noqa: E402
from leaffab.web.app import create_app  # noqa: E402
from leaffab.web.server import serve_in_thread  # noqa: E402
from leaffab.web.worker import run_isolated  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
JSON_ENDPOINTS = ("/api/views", "/api/folded", "/api/layers", "/api/design.toml", "/api/build.zip")


@pytest.fixture(scope="module")
def server():
    bg = serve_in_thread(header_timeout_s=1.0, body_base_s=1.0)
    yield bg
    bg.stop()


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(), base_url="http://127.0.0.1") as c:
        yield c


@pytest.fixture(scope="module")
def initial(client):
    doc = client.get("/api/initial").json()
    doc["design"].pop("calibration", None)
    doc["data_id"] = None
    return doc


def address(bg):
    host, port = bg.url.split("//")[1].rstrip("/").rsplit(":", 1)
    return host, int(port)


def read_until_closed(sock: socket.socket, timeout: float) -> bytes:
    sock.settimeout(timeout)
    data = b""
    try:
        while chunk := sock.recv(4096):
            data += chunk
    except socket.timeout:
        return data + b"<still open>"
    return data


def test_a_half_sent_request_line_is_answered_408_and_closed(server):
    with socket.create_connection(address(server), timeout=10) as s:
        s.sendall(b"GET / HT")
        t0 = time.monotonic()
        got = read_until_closed(s, 10)
    assert got.startswith(b"HTTP/1.1 408"), got
    assert time.monotonic() - t0 < 5


def test_two_hundred_half_sent_requests_are_all_closed(server):
    socks = []
    try:
        for i in range(200):
            s = socket.create_connection(address(server), timeout=10)
            s.sendall(b"POST /api/views HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: " + b"a" * (i % 50))
            socks.append(s)
        time.sleep(3)
        still_open = sum(read_until_closed(s, 0.2).endswith(b"<still open>") for s in socks)
    finally:
        for s in socks:
            s.close()
    assert still_open == 0
    with urllib.request.urlopen(server.url, timeout=30) as r:  # and it still serves
        assert r.status == 200


def test_a_body_trickled_byte_by_byte_is_answered_408(server):
    with socket.create_connection(address(server), timeout=10) as s:
        s.sendall(b"POST /api/upload/data?name=a.csv HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 1000\r\n\r\n")
        t0 = time.monotonic()
        reply = b""
        s.settimeout(0.25)
        for _ in range(40):  # at most 10 s of trickling
            try:
                s.sendall(b"1")
                reply += s.recv(4096)
                if reply:
                    break
            except socket.timeout:
                continue
            except OSError:
                break
        answered_s = time.monotonic() - t0
        # The status line and the body may come in separate packets on a loaded machine.
        if reply:
            reply += read_until_closed(s, 5)
    assert reply.startswith(b"HTTP/1.1 408"), reply
    assert b"too slowly" in reply and answered_s < 6


def test_an_idle_keep_alive_connection_after_a_request_gets_a_header_deadline_too(server):
    with socket.create_connection(address(server), timeout=10) as s:
        s.sendall(b"GET /api/schema HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
        time.sleep(0.5)
        s.sendall(b"GET / HTTP/1.1\r\nHost: 12")  # the next request, half sent
        got = read_until_closed(s, 10)
    assert got.startswith(b"HTTP/1.1 200") and b"HTTP/1.1 408" in got


@pytest.mark.parametrize("body, why", [
    (b"[" * 100_000 + b"]" * 100_000, "nests 100,000 deep"),
    (b'{"design": {"pattern": {"n_cell": ' + b"9" * 400 + b"}}}", "a number of 400 characters"),
    (b'{"design": {"pattern": {"L1_mm": 1e400}}}', "is not finite"),
    (b'{"design": {"pattern": {"L1_mm": NaN}}}', "NaN is not a number JSON allows"),
    (b'{"design": ', "not JSON"),
    (b'"just a string"', "expected a JSON object"),
    (b"\xff\xfe", "not JSON"),
])
@pytest.mark.parametrize("endpoint", JSON_ENDPOINTS)
def test_json_beyond_the_limits_is_answered_400_never_500(client, endpoint, body, why):
    r = client.post(endpoint, content=body, headers={"content-type": "application/json"})
    assert r.status_code == 400, r.text
    (err,) = r.json()["errors"]
    assert why in err["message"]


def test_a_hostile_workbook_upload_is_refused_at_its_field_and_the_server_keeps_serving(client, tmp_path):
    for make in (h.far_cell, h.ods_repeated_rows, h.encrypted_xlsx, lambda d: h.content_types_bomb(d, lie=True)):
        path = make(tmp_path)
        r = client.post(f"/api/upload/data?name={path.name}", content=path.read_bytes())
        assert r.status_code == 200
        (err,) = r.json()["errors"]
        assert (err["section"], err["key"]) == ("calibration", "data"), err
        assert "leaffab-serve-" not in err["message"] and str(tmp_path) not in err["message"]
    assert client.get("/api/schema").status_code == 200


def test_the_temporary_copy_of_an_upload_goes_even_when_its_worker_dies(tmp_path, monkeypatch):
    import tempfile

    from leaffab.design import load_design
    from leaffab.resources import template_path
    from leaffab.web import adapters, worker
    from leaffab.web.store import Store

    async def dies(*args, what, **kw):
        raise LeaffabError(f"{what}: the work stopped (signal 6)")

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.setattr(worker, "run_isolated", dies)
    store = Store()
    entry = store.add("data.csv", b"Extension (mm),Load (N)\n1,2\n")
    design = load_design(template_path("paper-prototype"))
    with pytest.raises(LeaffabError, match="signal 6"):
        asyncio.run(adapters.calibration_result(design, entry, store))
    assert list(tmp_path.iterdir()) == []


def test_a_worker_that_runs_out_of_memory_aborts_or_hangs_is_one_message_and_the_server_lives():
    cases = [((bytearray, 8 * 1024 ** 3), {}, "needed more than"), ((os.abort,), {}, "the work stopped (signal 6"),
             ((time.sleep, 30), {"timeout_s": 1.0}, "took longer than 1 s")]
    for args, kw, why in cases:
        t0 = time.monotonic()
        with pytest.raises(LeaffabError, match=r"^probe: ") as info:
            asyncio.run(run_isolated(*args, what="probe", **kw))
        assert why in str(info.value)
        assert time.monotonic() - t0 < 30


def test_heavy_requests_beyond_the_queue_are_answered_busy(initial):
    with TestClient(create_app(heavy_slots=1, heavy_queue=0), base_url="http://127.0.0.1") as c:
        def layers(delay):
            time.sleep(delay)
            return c.post("/api/layers", json=initial)

        with ThreadPoolExecutor(2) as pool:
            first, second = pool.map(layers, [0.0, 0.3])
    assert first.status_code == 200 and "layers" in first.json()
    assert second.status_code == 503 and second.headers["retry-after"] == "5"
    assert "busy" in second.json()["errors"][0]["message"]


def _serve(tmp):
    env = {**os.environ, "TMPDIR": str(tmp)}
    proc = subprocess.Popen([sys.executable, "-m", "leaffab", "serve", "--port", "0"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env, stdin=subprocess.DEVNULL)
    line = proc.stdout.readline()
    assert line.startswith("leaffab serve: http://"), line
    return proc, line.split()[2]


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_serve_stops_quickly_and_quietly_during_a_build(tmp_path, sig):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    proc, url = _serve(tmp)
    body = urllib.request.urlopen(url + "api/initial", timeout=30).read()
    done = threading.Event()

    def build():
        req = urllib.request.Request(url + "api/build.zip", data=body, method="POST",
                                     headers={"content-type": "application/json"})
        try:
            urllib.request.urlopen(req, timeout=60).read()
        except OSError:
            pass
        done.set()

    threading.Thread(target=build, daemon=True).start()
    time.sleep(1.5)  # the build is running in its subprocess
    t0 = time.monotonic()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - t0 < 8, "stopping took too long"
    assert "Traceback" not in err and "CancelledError" not in err, err
    assert f"leaffab serve: stopped ({signal.Signals(sig).name})" in err
    assert proc.returncode == 0
    time.sleep(0.5)
    assert list(tmp.iterdir()) == []
    assert done.wait(30)


# --- fuzzing the JSON endpoints ----------------------------------------------------------------

LEAVES = st.one_of(st.none(), st.booleans(), st.integers(-10 ** 30, 10 ** 30),
                   st.floats(allow_nan=False, allow_infinity=False), st.text(max_size=20))
JSONS = st.recursive(LEAVES, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                     st.dictionaries(st.text(max_size=12), inner, max_size=4)),
                     max_leaves=20)


@st.composite
def documents(draw, base):
    doc = copy.deepcopy(base)
    design = doc["design"]
    for _ in range(draw(st.integers(0, 3))):
        section = draw(st.sampled_from(sorted(design) + ["nonsense"]))
        if section == "layers":
            continue
        table = design.setdefault(section, {}) if isinstance(design.get(section, {}), dict) else {}
        key = draw(st.sampled_from(sorted(table) + ["x"])) if table else "x"
        table[key] = draw(JSONS)
    if draw(st.booleans()):
        doc[draw(st.sampled_from(["design", "data_id", "extra"]))] = draw(JSONS)
    return doc


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                  HealthCheck.too_slow])
@given(data=st.data())
def test_any_json_document_is_answered_200_or_400_never_500(client, initial, data):
    doc = data.draw(documents(initial))
    endpoint = data.draw(st.sampled_from(["/api/views", "/api/folded", "/api/design.toml"]))
    r = client.post(endpoint, content=json.dumps(doc).encode(), headers={"content-type": "application/json"})
    assert r.status_code in (200, 400), (r.status_code, r.text[:300])
    if r.headers["content-type"].startswith("application/json"):
        body = r.json()
        if "errors" in body:
            (err,) = body["errors"]
            assert "internal error" not in err["message"] and "\n" not in err["message"], err
