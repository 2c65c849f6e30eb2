"""The page's slow work as jobs (leaffab/web/jobs.py): started at once, polled with its progress,
cancelled, its result fetched; and the one dE_g of the views."""

from __future__ import annotations

import copy
import io
import json
import subprocess
import sys
import threading
import time
import zipfile

import pytest

pytest.importorskip("starlette")
pytest.importorskip("httpx")

import warnings  # noqa: E402

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient  # noqa: E402

from leaffab.progress import Cancelled  # noqa: E402
from leaffab.web.app import create_app  # noqa: E402
from leaffab.web.jobs import Busy, Jobs  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(), base_url="http://127.0.0.1") as c:
        yield c


@pytest.fixture(scope="module")
def initial(client):
    return client.get("/api/initial").json()


def poll(client, job: str, until=lambda s: s["state"] != "running", timeout_s: float = 600) -> tuple[dict, list]:
    seen = []
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        s = client.get(f"/api/jobs/{job}").json()
        seen.append(s)
        if until(s):
            return s, seen
        time.sleep(0.1)
    raise AssertionError(f"job {job} still {seen[-1]}")


def test_the_window_job_reports_its_stages_and_gives_the_window_of_leaffab_window(client, initial):
    start = client.post("/api/jobs/window", json=initial).json()
    assert start["state"] == "running" and len(start["job"]) >= 20
    done, seen = poll(client, start["job"])
    assert done["state"] == "done", done
    stages = [s["stage"] for s in seen]
    assert any(st.startswith("window") for st in stages)
    assert all(s["elapsed_s"] >= 0 for s in seen) and done["elapsed_s"] >= max(s["elapsed_s"] for s in seen[:-1])
    r = subprocess.run([sys.executable, "-m", "leaffab", "window", "--json"], capture_output=True,
                       text=True, check=True)
    want = json.loads(r.stdout)
    got = done["result"]
    assert got["h_trigger_m"] == pytest.approx(want["h_trigger_m"], abs=1e-12)
    assert (got["h_escape_m"] is None) == (want["h_escape_m"] is None)
    if want["h_escape_m"] is not None:
        assert got["h_escape_m"] == pytest.approx(want["h_escape_m"], abs=1e-12)
    assert got["h_star_m"] == pytest.approx(want["h_star_m"], rel=1e-12)
    assert got["loss_factor"] == pytest.approx(want["loss_factor"], rel=1e-12)


def test_a_cancelled_build_job_stops_its_build_and_gives_no_result(client, initial):
    start = client.post("/api/jobs/build.zip", json=initial).json()
    running, _ = poll(client, start["job"], until=lambda s: s["stage"].startswith("build 2/"))
    assert running["state"] == "running" and running["stage"] == "build 2/5: cut files"
    assert client.delete(f"/api/jobs/{start['job']}").json()["job"] == start["job"]
    done, _ = poll(client, start["job"])
    assert done["state"] == "cancelled" and done["error"] is None
    r = client.get(f"/api/jobs/{start['job']}/result").json()
    assert "cancelled" in r["errors"][0]["message"]


def test_a_build_job_counts_its_steps_and_its_zip_is_the_direct_downloads(client, initial):
    doc = copy.deepcopy(initial)
    doc["design"].pop("calibration")
    doc["data_id"] = None
    start = client.post("/api/jobs/build.zip", json=doc).json()
    done, seen = poll(client, start["job"])
    assert done["state"] == "done", done
    numbered = [s["stage"] for s in seen if s["stage"].startswith("build ")]
    assert numbered and all(st.split(":")[0] in {f"build {i}/4" for i in range(1, 5)} | {"build"} for st in numbered)
    counted = [s for s in seen if s["total"]]
    assert all(0 <= s["done"] <= s["total"] for s in counted)
    r = client.get(f"/api/jobs/{start['job']}/result")
    assert r.headers["content-disposition"] == 'attachment; filename="paper-prototype-build.zip"'
    assert r.content == client.post("/api/build.zip", json=doc).content
    with zipfile.ZipFile(io.BytesIO(r.content)) as zf:
        assert "paper-prototype.toml" in zf.namelist() and "report.html" in zf.namelist()


def test_a_job_error_is_at_its_field(client, initial):
    doc = copy.deepcopy(initial)
    doc["design"].pop("calibration")
    doc["data_id"] = None
    doc["design"]["fabrication"]["kerf_mm"] = 3.0  # the cut refuses it
    start = client.post("/api/jobs/build.zip", json=doc).json()
    done, _ = poll(client, start["job"])
    assert done["state"] == "error"
    (err,) = done["errors"]
    assert (err["section"], err["key"]) == ("fabrication", "kerf_mm")


def test_an_unknown_job_is_an_error_not_a_crash(client):
    r = client.get("/api/jobs/nosuchjob")
    assert r.status_code == 200 and "no such job" in r.json()["errors"][0]["message"]
    assert "no such job" in client.delete("/api/jobs/nosuchjob").json()["errors"][0]["message"]


def test_jobs_beyond_the_running_limit_are_refused_as_busy_and_a_cancel_stops_in_process_work():
    jobs = Jobs(max_running=1)
    release = threading.Event()
    calls = []

    def slow(job):
        for i in range(1000):
            job.progress("step", i, 1000)
            calls.append(i)
            release.wait(0.01)
        return "finished"

    first = jobs.start("slow", slow)
    with pytest.raises(Busy):
        jobs.start("slow", slow)
    while not calls:
        time.sleep(0.01)
    first.cancel()
    end = time.monotonic() + 10
    while first.status()["state"] == "running" and time.monotonic() < end:
        time.sleep(0.01)
    assert first.status()["state"] == "cancelled" and len(calls) < 1000
    with pytest.raises(Cancelled):
        first.progress("after")
    assert jobs.start("slow", lambda job: "quick") is not None  # the slot is free again


def test_the_views_show_one_delta_e_g_the_calibrated_one(client, initial):
    v = client.post("/api/views", json=initial).json()
    assert v["landscape"]["delta_E_g_J"] == pytest.approx(v["prediction"]["delta_E_g_J"], rel=1e-9)
    r = subprocess.run([sys.executable, "-m", "leaffab", "predict", "--json"], capture_output=True, text=True, check=True)
    assert v["prediction"]["delta_E_g_J"] == pytest.approx(json.loads(r.stdout)["delta_E_g_J"], rel=1e-12)


def test_a_running_job_holds_a_heavy_work_slot_and_a_stopping_server_ends_its_build(initial, tmp_path, monkeypatch):
    import tempfile

    import httpx

    from leaffab.web.server import serve_in_thread

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # where the build ZIP's folder goes
    srv = serve_in_thread(heavy_slots=1, heavy_queue=0)
    jobs = srv._server.config.app.state.jobs
    try:
        with httpx.Client(base_url=srv.url, timeout=60) as c:
            start = c.post("/api/jobs/build.zip", json=initial).json()
            end = time.monotonic() + 300
            while not c.get(f"/api/jobs/{start['job']}").json()["stage"].startswith("build 2/"):
                assert time.monotonic() < end
                time.sleep(0.1)
            assert [p.name.startswith("leaffab-serve-") for p in tmp_path.iterdir()] == [True]
            # the build holds the one slot for its whole run, not only for its request
            busy = c.post("/api/layers", json=initial)
            assert busy.status_code == 503 and "busy" in busy.json()["errors"][0]["message"]
            assert c.post("/api/jobs/window", json=initial).status_code == 503
    finally:
        srv.stop()
    assert jobs.get(start["job"]).status()["state"] == "cancelled"
    assert list(tmp_path.iterdir()) == []  # the build was killed and its folder removed


def test_a_finished_job_gives_its_slot_back(initial):
    with TestClient(create_app(heavy_slots=1, heavy_queue=0), base_url="http://127.0.0.1") as c:
        doc = copy.deepcopy(initial)
        first = c.post("/api/jobs/window", json=doc).json()
        done, _ = poll(c, first["job"])
        assert done["state"] == "done", done
        end = time.monotonic() + 10
        while (r := c.post("/api/layers", json=doc)).status_code == 503:  # the release reaches the loop soon after
            assert time.monotonic() < end, r.json()
            time.sleep(0.05)
        assert r.status_code == 200 and "layers" in r.json()
