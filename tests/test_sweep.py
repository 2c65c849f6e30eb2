"""``leaffab sweep``: the SPEC reader, the samplers, the engine (serial, process pool, Dask), the
checkpoints that make a killed sweep resume, and the table read back by other programs."""

from __future__ import annotations

import csv
import itertools
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from leaffab.design.template import template_files

pa = pytest.importorskip("pyarrow")  # the sweep extra is in the test extra; without it these cannot run
pq = pytest.importorskip("pyarrow.parquet")


@pytest.fixture(scope="module")
def base(tmp_path_factory) -> Path:
    """The paper prototype as a design file of its own, as leaffab init writes it (its calibration
    data copied beside it)."""
    d = tmp_path_factory.mktemp("sweep-base")
    p = d / "base.toml"
    for path, data in template_files("paper-prototype", destination=p).items():
        path.write_bytes(data)
    return p


def write_spec(folder: Path, base: Path, body: str, name: str = "spec.toml") -> Path:
    spec = folder / name
    spec.write_text(f'base = "{base.as_posix()}"\n' + body)
    return spec


GRID = '[grid]\n"pattern.n_cell" = [4, 5]\n"pet.gap_mm" = [8.0, 11.5]\n'


@pytest.fixture(scope="module")
def serial_table(tmp_path_factory, base):
    """The reference: the 2 x 2 grid evaluated in this process, one row after the other."""
    from leaffab.cli import main

    d = tmp_path_factory.mktemp("serial")
    spec = write_spec(d, base, GRID)
    out = d / "serial.parquet"
    assert main(["sweep", str(spec), "-o", str(out), "--workers", "1"]) == 0
    return out


# -- the SPEC -------------------------------------------------------------------------------------

@pytest.mark.parametrize("body, needle", [
    ('[grid]\n"pattern.n_cell" = [4]\nsamples = 3\n[colour]\n', "unknown key 'colour'"),
    ('[grid]\n"pattern.n_cells" = [4]\n', "'pattern.n_cells' is not a design key: [pattern] has no key 'n_cells'"),
    ('[grid]\n"paint.n_cell" = [4]\n', "no section [paint]"),
    ("[grid]\n", "[grid]: is empty"),
    ('[grid]\n"pattern.n_cell" = []\n', "the list of values is empty"),
    ('[grid]\n"pattern.n_cell" = [2]\n', "'pattern.n_cell': must be >= 3"),
    ('[grid]\n"pattern.n_cell" = [4]\n[lhs]\nsamples = 2\n"pattern.L1_mm" = [40.0, 80.0]\n', "not both"),
    ('[lhs]\nsamples = 2\n"pattern.L1_mm" = [80.0, 40.0]\n', "low 80 is above high 40"),
    ('[lhs]\nsamples = 2\n"pet.creases" = [1, 2]\n', "draws numbers"),
    ('[lhs]\n"pattern.L1_mm" = [40.0, 80.0]\n', "missing 'samples'"),
    ('[lhs]\nsamples = 0\n"pattern.L1_mm" = [40.0, 80.0]\n', "samples: expected an integer >= 1"),
    ('[grid]\n"layers.thickness_mm" = [0.5]\n', "cannot be varied"),
    ('[grid]\n"pattern.n_cell" = [3, 4, 5, 6, 7, 8, 9, 10, 11, 12]\n"pattern.L1_mm" = ['
     + ", ".join(f"{40 + i}.0" for i in range(100)) + ']\n"pet.gap_mm" = ['
     + ", ".join(f"{1 + i}.0" for i in range(201)) + "]\n", "more than the limit"),
])
def test_bad_spec_is_one_line_naming_the_file_and_key(tmp_path, base, run_cli, body, needle):
    spec = write_spec(tmp_path, base, body)
    code, out, err = run_cli("sweep", spec, "-o", tmp_path / "r.parquet")
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("leaffab: error: ") and str(spec) in err
    assert needle in err
    assert not (tmp_path / "r.parquet").exists()


def test_spec_without_base_or_with_a_missing_one_is_refused(tmp_path, run_cli):
    spec = tmp_path / "spec.toml"
    spec.write_text('[grid]\n"pattern.n_cell" = [4]\n')
    code, _, err = run_cli("sweep", spec, "-o", tmp_path / "r.parquet")
    assert code == 2 and "base:" in err
    spec.write_text('base = "nowhere.toml"\n[grid]\n"pattern.n_cell" = [4]\n')
    code, _, err = run_cli("sweep", spec, "-o", tmp_path / "r.parquet")
    assert code == 2 and "nowhere.toml: design file does not exist" in err


def test_grid_rows_are_every_combination_with_the_last_key_fastest(tmp_path, base):
    from leaffab.sweep.spec import read_spec

    spec = read_spec(write_spec(tmp_path, base, '[grid]\n"pet.gap_mm" = [8.0, 11.5, 2]\n"pattern.n_cell" = [4, 6]\n'))
    assert spec.columns == ("pet.gap_mm", "pattern.n_cell")
    assert spec.rows == ((8.0, 4), (8.0, 6), (11.5, 4), (11.5, 6), (2.0, 4), (2.0, 6))
    assert isinstance(spec.rows[-1][0], float)  # an integer written for a float key is a float


def test_latin_hypercube_puts_one_row_in_every_stratum_and_follows_its_seed(tmp_path, base):
    from leaffab.sweep.spec import read_spec

    body = '[lhs]\nsamples = 20\nseed = {seed}\n"pattern.L1_mm" = [40.0, 150.0]\n"pattern.n_cell" = [3, 22]\n'
    a = read_spec(write_spec(tmp_path, base, body.format(seed=1), "a.toml"))
    b = read_spec(write_spec(tmp_path, base, body.format(seed=1), "b.toml"))
    c = read_spec(write_spec(tmp_path, base, body.format(seed=2), "c.toml"))
    assert a.rows == b.rows and a.rows != c.rows
    L1 = [r[0] for r in a.rows]
    assert sorted(math.floor((x - 40.0) / 110.0 * 20) for x in L1) == list(range(20))
    # 20 samples over the 20 integers 3..22: every cell count exactly once.
    assert sorted(r[1] for r in a.rows) == list(range(3, 23))


def test_setting_a_crease_stiffness_replaces_the_other_kind(tmp_path, base):
    from leaffab.design.loader import design_from_dict
    from leaffab.sweep.keys import with_values

    data = {"pattern": {"n_cell": 5, "L1_mm": 70.0, "L2_mm": 30.0}, "creases": {"main": {"kappa": 0.0, "rest_angle_deg": 0.0}}}
    d = design_from_dict(with_values(data, {"creases.main.kappa_per_width": 0.5, "creases.sub.kappa": 0.2}))
    assert d.main.kappa is None and d.main.kappa_per_width == 0.5 and d.main.rest_angle_deg == 0.0
    assert d.sub.kappa == 0.2  # [creases.sub] was absent: it started from the schema's defaults


# -- what a row holds -----------------------------------------------------------------------------

def rows_of(path: Path) -> list[dict]:
    return pq.read_table(path).to_pylist()


def test_rows_have_the_contract_columns_and_the_swept_values(serial_table):
    table = pq.read_table(serial_table)
    for name in ("pattern.n_cell", "pet.gap_mm", "cuts", "refusal", "h_star_m", "delta_E_g_J", "h_trigger_m",
                 "h_escape_m", "leaf_mass_g"):
        assert name in table.column_names
    assert table.schema.field("pattern.n_cell").type == pa.int64()
    assert table.schema.field("cuts").type == pa.bool_()
    rows = table.to_pylist()
    assert [(r["pattern.n_cell"], r["pet.gap_mm"]) for r in rows] == list(itertools.product([4, 5], [8.0, 11.5]))
    assert all(r["cuts"] and r["refusal"] == "" for r in rows)


def test_h_star_of_each_row_is_the_closed_form_of_boundary_only_pet(serial_table, base):
    """Boundary-only PET: both minima at E = 0, so dE_g = n/2 k_B rest^2 (docs/model.md §6), with
    k_B = kappa_per_width w_eff (w_eff of the laminate as cut); h* = dE_g / (m g). The row came from the landscape's numerical search."""
    from dataclasses import replace

    from leaffab.asbuilt import solve
    from leaffab.design import load_design
    from leaffab.prediction.calibrated import apply_calibration, design_calibration, from_cal_json

    design = load_design(base)
    cal = from_cal_json(design_calibration(design).to_json_dict(), where="test")
    for r in rows_of(serial_table):
        d = replace(design, pattern=replace(design.pattern, n_cell=r["pattern.n_cell"]),
                    pet=replace(design.pet, gap_mm=r["pet.gap_mm"]))
        # k_B on the laminate as cut (docs/model.md §8): the covered length of the design's own cut
        springs = solve(d).springs_of(apply_calibration(d, cal))
        w_eff = springs.w_eff_mm[springs.mask("boundary")][0]
        k = cal.kappa_per_width * w_eff
        dEg = r["pattern.n_cell"] / 2 * k * math.radians(cal.rest_angle_deg) ** 2 / 1000.0
        assert r["delta_E_g_J"] == pytest.approx(dEg, rel=1e-6)
        assert r["h_star_m"] == pytest.approx(dEg / (design.ball.mass_g / 1000 * 9.80665), rel=1e-6)
        assert r["h_trigger_m"] > r["h_star_m"]  # h* is the quasi-static lower bound (docs/model.md §9)


def test_leaf_mass_by_area_and_crease_length_matches_the_drop_model(prototype):
    from leaffab.dynamics.model import drop_model
    from leaffab.sweep.evaluate import leaf_mass_g

    assert leaf_mass_g(prototype) == pytest.approx(drop_model(prototype).tables.mass_kg * 1000, rel=1e-9)


def test_leaf_size_is_the_farthest_tip_and_the_bounding_box(prototype):
    from leaffab.sweep.evaluate import leaf_size_mm

    radius, width, height = leaf_size_mm(prototype)
    a = math.pi / 5  # G_k = (L1 + Lo) e_k + L2 u_k, u_k at alpha from e_k (docs/model.md §2)
    assert radius == pytest.approx(math.hypot(140 + 30 * math.cos(a), 30 * math.sin(a)), rel=1e-12)
    assert width > radius and height > radius


def test_a_design_the_schema_refuses_is_a_row_that_does_not_cut(base):
    from leaffab.design.loader import parse_toml
    from leaffab.sweep.evaluate import Inputs, Task, evaluate_task, row_id

    data = parse_toml(base.read_bytes(), where="base")
    values = {"pattern.L2_mm": 0.01}  # 7000 times shorter than L1: the proportions rule refuses it
    _, _, row = evaluate_task(Task(0, row_id(data, values, Inputs()), data, str(base), tuple(values.items()), Inputs()))
    assert row["cuts"] is False and row["refusal_reason"] == "invalid design"
    assert "more than 1000 times shorter" in row["refusal"]
    assert row["h_star_m"] is None


# -- the engine -----------------------------------------------------------------------------------

def test_a_process_pool_and_a_dask_cluster_give_the_table_of_a_serial_run(tmp_path, base, serial_table, run_cli):
    distributed = pytest.importorskip("distributed")
    spec = write_spec(tmp_path, base, GRID)
    code, _, err = run_cli("sweep", spec, "-o", tmp_path / "pool.parquet", "--workers", "2")
    assert code == 0, err
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as cluster:
        code, out, err = run_cli("sweep", spec, "-o", tmp_path / "dask.parquet", "--scheduler",
                                 cluster.scheduler_address, "--json")
    assert code == 0, err
    assert json.loads(out)["computed"] == 4
    reference = rows_of(serial_table)
    assert rows_of(tmp_path / "pool.parquet") == reference
    assert rows_of(tmp_path / "dask.parquet") == reference
    # Deterministic output: the same rows are the same bytes, wherever they were computed.
    assert (tmp_path / "pool.parquet").read_bytes() == serial_table.read_bytes()
    assert (tmp_path / "dask.parquet").read_bytes() == serial_table.read_bytes()


def test_a_scheduler_that_does_not_answer_is_one_line(tmp_path, base, run_cli):
    pytest.importorskip("distributed")
    import socket

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    spec = write_spec(tmp_path, base, '[grid]\n"pattern.n_cell" = [5]\n')
    code, _, err = run_cli("sweep", spec, "-o", tmp_path / "r.parquet", "--scheduler", f"tcp://127.0.0.1:{port}")
    assert code == 2 and err.count("\n") == 1 and "cannot connect to a Dask scheduler" in err


def test_missing_optional_libraries_say_how_to_install_them(tmp_path, base, run_cli, monkeypatch):
    spec = write_spec(tmp_path, base, '[grid]\n"pattern.n_cell" = [5]\n')
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # import pyarrow now raises ImportError
    code, _, err = run_cli("sweep", spec, "-o", tmp_path / "r.parquet")
    assert code == 2 and "pip install 'leaffab[sweep]'" in err and "-o RESULTS.csv" in err
    monkeypatch.setitem(sys.modules, "distributed", None)
    code, _, err = run_cli("sweep", spec, "-o", tmp_path / "r.csv", "--scheduler", "tcp://127.0.0.1:1")
    assert code == 2 and "needs dask.distributed: pip install 'leaffab[sweep]'" in err


# -- resuming -------------------------------------------------------------------------------------

THREE = '[grid]\n"pet.gap_mm" = [6.0, 8.0, 11.5]\n'


def _evaluations(log: Path) -> list[str]:
    return log.read_text().split() if log.exists() else []


def _paused_sweep(tmp_path, base, pause_at: str, *, workers: int):
    """(spec, results, evaluations log, pause folder, environment, process) of a sweep of three rows
    started in a subprocess that holds at ``pause_at`` until the pause folder releases it."""
    spec = write_spec(tmp_path, base, THREE)
    out = tmp_path / "r.parquet"
    log = tmp_path / "evaluations.log"
    pause = tmp_path / "pause"
    pause.mkdir()
    env = {**os.environ, "LEAFFAB_TEST_EVALUATIONS": str(log), "LEAFFAB_TEST_PAUSE": pause_at,
           "LEAFFAB_TEST_PAUSE_DIR": str(pause)}
    proc = subprocess.Popen([sys.executable, "-m", "leaffab.cli", "sweep", str(spec), "-o", str(out), "--workers",
                             str(workers), "--batch", "1"], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    return spec, out, log, pause, env, proc


def test_a_killed_sweep_resumes_without_recomputing_finished_rows(tmp_path, base):
    spec, out, log, pause, env, proc = _paused_sweep(tmp_path, base, "sweep-checkpoint", workers=1)
    try:
        deadline = time.monotonic() + 120
        while not (pause / "sweep-checkpoint").exists():  # the first row's checkpoint is on disk
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the sweep never wrote a checkpoint"
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert not out.exists()
    first = _evaluations(log)
    assert len(first) == 1
    parts = list((tmp_path / "r.parquet.parts").glob("part-*.json"))
    assert len(parts) == 1 and json.loads(parts[0].read_text())["rows"][0]["row_id"] == first[0]

    env = {**os.environ, "LEAFFAB_TEST_EVALUATIONS": str(log)}
    done = subprocess.run([sys.executable, "-m", "leaffab.cli", "sweep", str(spec), "-o", str(out), "--workers", "1",
                           "--json"], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    second = _evaluations(log)[1:]
    assert report["computed"] == 2 and report["reused"] == 1
    assert len(second) == 2 and first[0] not in second  # the finished row was not evaluated again
    rows = rows_of(out)
    assert sorted(r["row_id"] for r in rows) == sorted(first + second)
    assert not (tmp_path / "r.parquet.parts").exists()

    # A rerun of the finished sweep evaluates nothing and writes the same bytes.
    before = out.read_bytes()
    again = subprocess.run([sys.executable, "-m", "leaffab.cli", "sweep", str(spec), "-o", str(out), "--workers", "1",
                            "--json"], env=env, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0 and json.loads(again.stdout)["computed"] == 0
    assert len(_evaluations(log)) == 3 and out.read_bytes() == before


def _children(pid: int) -> list[int]:
    """The live child processes of ``pid`` (from /proc: the pool's workers)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid and fields[0] != "Z":
            out.append(int(stat.parent.name))
    return out


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_ctrl_c_with_a_process_pool_stops_at_once_and_keeps_the_finished_rows(tmp_path, base):
    """Row 2 is held mid-evaluation in its worker (a pause that is never released stands in for a
    long banded evaluation); SIGINT to the command must end it without waiting for that worker,
    end the workers, keep rows 0 and 1, and a rerun evaluates only row 2."""
    spec, out, log, pause, env, proc = _paused_sweep(tmp_path, base, "sweep-evaluate-2", workers=2)
    parts_dir = tmp_path / "r.parquet.parts"
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 300
        while not ((pause / "sweep-evaluate-2").exists() and len(list(parts_dir.glob("part-*.json"))) == 2):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "rows 0 and 1 did not finish with row 2 held"
            time.sleep(0.05)
        workers += _children(proc.pid)
        assert workers  # the pool's processes, one of them held in row 2
        os.kill(proc.pid, signal.SIGINT)
        start = time.monotonic()
        _, err = proc.communicate(timeout=60)
        stopped_s = time.monotonic() - start
    finally:
        if proc.poll() is None:  # the command did not stop: end it and its workers
            proc.kill()
            proc.wait()
            for w in workers:
                if _alive(w):
                    os.kill(w, signal.SIGKILL)
    try:
        assert proc.returncode == 130, err
        assert any(line.startswith("leaffab: interrupted (SIGINT)") for line in err.decode().splitlines()), err
        # the held evaluation never ends by itself: an exit at all means the command did not wait
        # for it; "promptly" is a generous bound for a loaded machine
        assert stopped_s < 30
        deadline = time.monotonic() + 10
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not [w for w in workers if _alive(w)], "pool workers outlived the interrupted command"
    finally:  # a failure here must not leave the held worker sleeping for ever
        for w in workers:
            if _alive(w):
                os.kill(w, signal.SIGKILL)
    assert not out.exists()
    first = _evaluations(log)
    assert len(first) == 3  # rows 0, 1 finished and row 2 started
    kept = sorted(r["row_id"] for p in parts_dir.glob("part-*.json") for r in json.loads(p.read_text())["rows"])
    assert len(kept) == 2

    env = {**os.environ, "LEAFFAB_TEST_EVALUATIONS": str(log)}
    done = subprocess.run([sys.executable, "-m", "leaffab.cli", "sweep", str(spec), "-o", str(out), "--workers", "1",
                           "--json"], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["computed"] == 1 and json.loads(done.stdout)["reused"] == 2
    second = _evaluations(log)[3:]
    assert len(second) == 1 and second[0] not in kept
    assert sorted(r["row_id"] for r in rows_of(out)) == sorted(kept + second)


def test_a_grown_grid_evaluates_only_the_new_rows(tmp_path, base, serial_table, monkeypatch, run_cli):
    import shutil

    log = tmp_path / "evaluations.log"
    monkeypatch.setenv("LEAFFAB_TEST_EVALUATIONS", str(log))
    out = tmp_path / "r.parquet"
    shutil.copy(serial_table, out)  # the 2 x 2 grid's results
    spec = write_spec(tmp_path, base, '[grid]\n"pattern.n_cell" = [4, 5]\n"pet.gap_mm" = [8.0, 11.5, 20.0]\n')
    code, out_text, err = run_cli("sweep", spec, "-o", out, "--workers", "1", "--json")
    assert code == 0, err
    assert json.loads(out_text)["computed"] == 2 and len(_evaluations(log)) == 2
    assert [r["pet.gap_mm"] for r in rows_of(out)] == [8.0, 11.5, 20.0, 8.0, 11.5, 20.0]


# -- other formats, inputs, the maps --------------------------------------------------------------

def test_csv_results_read_back_with_the_csv_module_equal_the_parquet_rows(tmp_path, base, serial_table, run_cli):
    spec = write_spec(tmp_path, base, GRID)
    code, _, err = run_cli("sweep", spec, "-o", tmp_path / "r.csv", "--workers", "1")
    assert code == 0, err
    with open(tmp_path / "r.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    reference = rows_of(serial_table)
    assert len(rows) == len(reference)
    for got, want in zip(rows, reference):
        assert int(got["pattern.n_cell"]) == want["pattern.n_cell"]
        assert float(got["h_trigger_m"]) == want["h_trigger_m"]  # repr round-trips exactly
        assert got["cuts"] == "true" and got["h_trigger_band_lo_m"] == ""


def test_results_are_never_written_onto_an_input(tmp_path, base, run_cli):
    import shutil

    from leaffab.resources import bundled_dir

    data = tmp_path / "data.csv"
    shutil.copy(bundled_dir("calibration") / "pet-crease-cyclic-100.csv", data)
    before = data.read_bytes()
    spec = write_spec(tmp_path, base, '[grid]\n"pattern.n_cell" = [5]\n')
    code, _, err = run_cli("sweep", spec, "-o", data, "--calibration", data)
    assert code == 2 and "refusing to overwrite an input file" in err
    assert data.read_bytes() == before


def test_plot_draws_the_maps_of_a_results_file(tmp_path, serial_table, run_cli):
    from PIL import Image

    code, out, err = run_cli("sweep", serial_table, "--plot", tmp_path / "maps.png")
    assert code == 0, err
    img = Image.open(tmp_path / "maps.png")
    assert img.format == "PNG" and img.size[0] > 1000
    code, _, err = run_cli("sweep", serial_table, "--plot", tmp_path / "maps.png", "--axes", "pet.gap_mm,nope")
    assert code == 2 and "'nope' is not a swept key" in err
    code, _, err = run_cli("sweep", serial_table, "-o", tmp_path / "x.parquet")
    assert code == 2 and "a results file" in err
