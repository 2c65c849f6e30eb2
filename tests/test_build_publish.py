"""A build folder is one build: real subprocesses are stopped by SIGINT, SIGTERM and
SIGKILL at fixed points of the publish (``LEAFFAB_TEST_PAUSE``, no timing), and the folder then
holds the complete old set or the complete new one, with no temporary file left behind."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from leaffab import atomic
from leaffab.errors import LeaffabError
from leaffab.resources import template_path

PROTOTYPE = template_path("paper-prototype")
THEORY = template_path("theory-identical-kappa")
OLD_SET = "leaffab: interrupted ({}); nothing was published, the files are as they were before this run"
NEW_SET = "leaffab: interrupted ({}) after this run's outputs were published; the new files in {} are complete"


def snapshot(folder: Path) -> dict[str, str]:
    """Every entry below ``folder`` (hidden ones too) with the SHA-256 of its bytes."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
            for p in sorted(folder.rglob("*"))}


def leftovers(folder: Path) -> list[str]:
    return [p.name for p in folder.rglob("*") if p.name.startswith(atomic.STAGING_PREFIX) or p.name.endswith(".tmp")]


def leaffab(*args, env=None, **kw):
    return subprocess.Popen([sys.executable, "-m", "leaffab", *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env={**os.environ, **(env or {})}, **kw)


def start_paused(args, points: str, tmp_path: Path, env=None):
    """Start ``leaffab ARGS`` with pause points ``points`` (comma-separated); returns (process, pause folder)."""
    pause = tmp_path / "pause"
    pause.mkdir(exist_ok=True)
    proc = leaffab(*args, env={"LEAFFAB_TEST_PAUSE": points, "LEAFFAB_TEST_PAUSE_DIR": str(pause), **(env or {})})
    return proc, pause


def wait_for(proc, pause: Path, point: str) -> None:
    deadline = time.monotonic() + 300
    while not (pause / point).exists():
        if proc.poll() is not None:
            raise AssertionError(f"leaffab ended before {point}: {proc.stderr.read()}")
        if time.monotonic() > deadline:
            proc.kill()
            raise AssertionError(f"leaffab never reached {point}")
        time.sleep(0.02)


def run_stopped(args, point: str, sig: int, tmp_path: Path, *, release: bool = False, signals: int = 1,
                then: str | None = None, then_signals: int = 0):
    """Run ``leaffab ARGS`` until it pauses at ``point``, send ``sig`` (``signals`` times); with
    ``release`` let it go on after the signal. With ``then``, wait for that second pause point,
    send ``then_signals`` more and release it. Returns (exit status, stderr)."""
    proc, pause = start_paused(args, point + ("," + then if then else ""), tmp_path)
    wait_for(proc, pause, point)
    for _ in range(signals):
        proc.send_signal(sig)
        time.sleep(0.05)
    if release:
        (pause / f"{point}.go").touch()
    if then:
        wait_for(proc, pause, then)
        for _ in range(then_signals):
            proc.send_signal(sig)
            time.sleep(0.05)
        (pause / f"{then}.go").touch()
    _, err = proc.communicate(timeout=300)
    return proc.returncode, err


@pytest.fixture(scope="module")
def old_build(tmp_path_factory):
    """A complete build of the paper prototype (with calibration and prediction)."""
    out = tmp_path_factory.mktemp("old") / "out"
    proc = leaffab("build", PROTOTYPE, "-o", out)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    return out


@pytest.fixture(scope="module")
def new_cut(tmp_path_factory):
    """What ``cut THEORY --format svg`` publishes into an empty folder."""
    out = tmp_path_factory.mktemp("new") / "out"
    proc = leaffab("cut", THEORY, "-o", out, "--format", "svg")
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    return snapshot(out)


@pytest.fixture
def folder(tmp_path, old_build):
    out = tmp_path / "out"
    shutil.copytree(old_build, out)
    return out


@pytest.mark.parametrize("point", ["staging", "committed"])
def test_sigint_while_staging_a_build_keeps_the_old_build_whole(folder, tmp_path, point):
    before = snapshot(folder)
    code, err = run_stopped(["build", THEORY, "-o", folder], point, signal.SIGINT, tmp_path)
    assert code == 130
    assert err.strip().splitlines() == [OLD_SET.format("SIGINT")]
    assert snapshot(folder) == before


def test_sigterm_after_rendering_keeps_the_old_build_and_exits_143(folder, tmp_path):
    before = snapshot(folder)
    code, err = run_stopped(["build", THEORY, "-o", folder], "rendered", signal.SIGTERM, tmp_path)
    assert code == 143
    assert err.strip().splitlines() == [OLD_SET.format("SIGTERM")]
    assert snapshot(folder) == before


def test_a_signal_during_the_renames_waits_until_the_new_set_is_complete(folder, tmp_path, new_cut):
    code, err = run_stopped(["cut", THEORY, "-o", folder, "--format", "svg"], "publishing", signal.SIGTERM, tmp_path,
                            release=True)
    assert code == 143, err
    assert err.strip().splitlines() == [NEW_SET.format("SIGTERM", folder)]
    # The earlier build's other files (pattern, report, calibration, DXF) went with the same publish.
    assert snapshot(folder) == new_cut


def test_sigkill_before_the_commit_leaves_a_staging_folder_that_recovery_removes(folder, tmp_path):
    before = snapshot(folder)
    code, _ = run_stopped(["cut", THEORY, "-o", folder, "--format", "svg"], "staging", signal.SIGKILL, tmp_path)
    assert code == -signal.SIGKILL
    assert leftovers(folder), "SIGKILL cannot be caught: the staging folder is still there"
    # The dead run's lock file stays too (unlocked: the kernel let go of the lock with the process).
    assert {k: v for k, v in snapshot(folder).items()
            if not k.startswith(atomic.STAGING_PREFIX) and k != atomic.LOCK} == before
    atomic.recover(folder)
    assert snapshot(folder) == before


def test_sigkill_after_the_commit_is_finished_by_the_next_run_into_the_folder(folder, tmp_path, new_cut):
    code, _ = run_stopped(["cut", THEORY, "-o", folder, "--format", "svg"], "publishing", signal.SIGKILL, tmp_path)
    assert code == -signal.SIGKILL
    assert leftovers(folder)
    atomic.recover(folder)
    # The earlier build's other files (pattern, report, calibration, DXF) went with the same publish.
    assert snapshot(folder) == new_cut


def test_the_next_run_into_a_folder_cleans_up_after_a_killed_one(folder, tmp_path, new_cut):
    run_stopped(["cut", THEORY, "-o", folder, "--format", "svg"], "staging", signal.SIGKILL, tmp_path)
    assert leftovers(folder)
    proc = leaffab("cut", THEORY, "-o", folder, "--format", "svg")
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    assert snapshot(folder) == new_cut


def test_a_staging_folder_of_a_running_process_is_left_alone(folder, tmp_path, monkeypatch):
    # A live run holds the folder's lock for as long as it stages: recovery cannot get the lock, so
    # it never touches the live run's staging folder, whatever its process id says.
    proc, pause = start_paused(["cut", THEORY, "-o", folder, "--format", "svg"], "staging", tmp_path)
    wait_for(proc, pause, "staging")
    monkeypatch.setenv("LEAFFAB_LOCK_WAIT", "0")
    with pytest.raises(LeaffabError, match="another leaffab run is writing into this folder"):
        atomic.recover(folder)
    assert leftovers(folder)
    (pause / "staging.go").touch()
    assert proc.wait(timeout=300) == 0
    assert not leftovers(folder)


def test_files_of_an_earlier_build_are_removed_when_unchanged_and_named_when_edited(folder, run_cli):
    (folder / "notes.txt").write_text("mine")
    code, out, err = run_cli("build", THEORY, "-o", folder)
    assert code == 0, err
    names = {p.name for p in folder.iterdir()}
    # The theory design has no [calibration]: the old calibration files go, as leaffab wrote them.
    assert "calibration.json" not in names and "calibration.svg" not in names
    assert "removed calibration.json, calibration.svg" in err
    # An edited file and a file leaffab never wrote stay, and the note names them.
    assert (folder / "notes.txt").read_text() == "mine"
    assert "notes.txt" in err
    record = json.loads((folder / atomic.RECORD).read_text())["files"]
    assert set(record) == {Path(line).name for line in out.split()}
    for name, digest in record.items():
        assert hashlib.sha256((folder / name).read_bytes()).hexdigest() == digest


def test_an_edited_leftover_of_an_earlier_build_is_kept_and_named(folder, run_cli):
    (folder / "calibration.svg").write_text("<svg/>")
    code, _, err = run_cli("cut", THEORY, "-o", folder, "--format", "svg")
    assert code == 0, err
    assert (folder / "calibration.svg").read_text() == "<svg/>"
    assert "kept calibration.svg" in err
    assert not (folder / "calibration.json").exists()


def test_a_folder_of_an_older_leaffab_without_a_record_is_listed_not_deleted(tmp_path, run_cli):
    out = tmp_path / "out"
    out.mkdir()
    (out / "pet.svg").write_text("<svg/>")
    code, _, err = run_cli("cut", THEORY, "-o", out, "--format", "dxf")
    assert code == 0, err
    assert (out / "pet.svg").read_text() == "<svg/>"
    assert "also holds pet.svg" in err


# --- the journal is leaffab's own or it is ignored ----------------------------------------------

def killed_after_commit(folder: Path, tmp_path: Path) -> Path:
    """A cut of THEORY killed after its commit: the folder keeps its staging folder with a journal."""
    code, _ = run_stopped(["cut", THEORY, "-o", folder, "--format", "svg"], "publishing", signal.SIGKILL, tmp_path)
    assert code == -signal.SIGKILL
    (staging,) = [p for p in folder.iterdir() if p.name.startswith(atomic.STAGING_PREFIX)]
    assert (staging / atomic.JOURNAL).is_file()
    return staging


def crafted_staging(folder: Path, journal: bytes, files: dict[str, bytes]) -> Path:
    staging = folder / f"{atomic.STAGING_PREFIX}999999-crafted"
    staging.mkdir()
    for name, data in files.items():
        (staging / name).write_bytes(data)
    (staging / atomic.JOURNAL).write_bytes(journal)
    return staging


@pytest.mark.parametrize("victim_name", ["relative", "absolute"])
def test_a_crafted_journal_never_touches_a_path_outside_the_folder(folder, tmp_path, run_cli, victim_name):
    outside = tmp_path / "outside.txt"
    outside.write_text("precious")
    name = "../outside.txt" if victim_name == "relative" else str(outside)
    plan = {"files": [name, "notes.txt"], "remove": [name]}  # the old, unsigned form, and worse
    (folder / "notes.txt").write_text("mine")
    staging = crafted_staging(folder, json.dumps(plan).encode(), {"notes.txt": b"replaced"})
    code, _, err = run_cli("cut", THEORY, "-o", folder, "--format", "svg")
    assert code == 0, err
    assert outside.read_text() == "precious"
    assert (folder / "notes.txt").read_text() == "mine"
    assert staging.is_dir() and (staging / "notes.txt").read_bytes() == b"replaced"  # left in place, named
    assert f"{staging}: not a staging folder of a leaffab run" in err


@pytest.mark.parametrize("damage", ["truncated", "not an object", "edited"])
def test_a_damaged_journal_is_one_note_and_never_blocks_later_runs(folder, tmp_path, run_cli, damage):
    staging = killed_after_commit(folder, tmp_path)
    journal = staging / atomic.JOURNAL
    raw = journal.read_bytes()
    journal.write_bytes({"truncated": raw[: len(raw) // 2], "not an object": b"[1, 2, 3]",
                         "edited": raw.replace(b'"pet.svg"', b'"../pet.svg"', 1)}[damage])
    before = {k: v for k, v in snapshot(folder).items() if k != atomic.LOCK}  # the killed run's lock goes
    for _ in range(2):  # the next run, and the one after it
        code, out, err = run_cli("pattern", THEORY, "-o", folder / "p.fold")
        assert code == 0, err
        notes = [line for line in err.splitlines() if str(staging) in line]
        assert len(notes) == 1 and notes[0].startswith("leaffab: note: ") and "left in place" in notes[0], err
        assert "internal error" not in err
    # Nothing was published from it: the folder is as it was, plus the pattern.
    assert {k: v for k, v in snapshot(folder).items() if k != "p.fold"} == before


def test_a_journal_copied_from_another_folder_is_not_this_folders(folder, tmp_path, run_cli):
    staging = killed_after_commit(folder, tmp_path)
    other = tmp_path / "other"
    other.mkdir()
    (other / "keep.txt").write_text("mine")
    shutil.copytree(staging, other / staging.name)
    code, _, err = run_cli("pattern", THEORY, "-o", other / "p.fold")
    assert code == 0, err
    assert "checksum does not match" in err
    assert sorted(p.name for p in other.iterdir()) == sorted(["keep.txt", "p.fold", staging.name])


def test_recovery_never_rolls_a_newer_set_back(folder, tmp_path, run_cli):
    # A run killed after its commit, whose journal a newer build did not see (put aside and back):
    # the newer set replaced the files the journal was written against, so it is stale.
    staging = killed_after_commit(folder, tmp_path)
    aside = tmp_path / "aside"
    shutil.move(staging, aside)
    code, _, err = run_cli("build", PROTOTYPE, "-o", folder)
    assert code == 0, err
    newer = snapshot(folder)
    shutil.move(aside, staging)
    notes = atomic.recover(folder)
    assert snapshot(folder) == newer
    assert any("were not published" in n and "changed since" in n for n in notes), notes
    assert not leftovers(folder)


def test_a_dead_runs_staging_is_recovered_whatever_its_process_id_says(tmp_path):
    # The name says the writer is this very (live) process, as a run in another PID namespace
    # can: the folder's lock is free, so the writer is dead, and its staging folder goes.
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "a.txt").write_text("old")
    name = f"{atomic.STAGING_PREFIX}{os.getpid()}-dead"
    staging = folder / name
    staging.mkdir()
    (staging / atomic.INTENT).write_bytes(atomic._signed(folder, {"staging": name, "files": ["a.txt"], "seq": 1}))
    (staging / "a.txt").write_text("half")
    assert atomic.recover(folder) == []
    assert sorted(p.name for p in folder.iterdir()) == ["a.txt"] and (folder / "a.txt").read_text() == "old"


@pytest.mark.skipif(shutil.which("unshare") is None, reason="needs util-linux unshare")
def test_a_run_killed_in_another_pid_namespace_is_recovered_on_the_host(folder, tmp_path, new_cut):
    probe = subprocess.run(["unshare", "--pid", "--fork", "true"], capture_output=True)
    if probe.returncode != 0:
        pytest.skip(f"this kernel refuses a PID namespace here: {probe.stderr.decode().strip()}")
    pause = tmp_path / "pause"
    pause.mkdir()
    env = {**os.environ, "LEAFFAB_TEST_PAUSE": "publishing", "LEAFFAB_TEST_PAUSE_DIR": str(pause)}
    proc = subprocess.Popen(["unshare", "--pid", "--fork", "--kill-child", sys.executable, "-m", "leaffab", "cut",
                             str(THEORY), "-o", str(folder), "--format", "svg"], env=env, stderr=subprocess.PIPE)
    wait_for(proc, pause, "publishing")
    (staging,) = [p for p in folder.iterdir() if p.name.startswith(atomic.STAGING_PREFIX)]
    assert staging.name.startswith(f"{atomic.STAGING_PREFIX}1-")  # PID 1 there; init is alive here
    proc.kill()  # --kill-child: the namespace's leaffab dies with unshare
    proc.wait(timeout=60)
    time.sleep(0.2)
    atomic.recover(folder)
    assert snapshot(folder) == new_cut


# --- one run per folder ------------------------------------------------------------------------

def test_a_second_run_into_a_busy_folder_is_refused_with_one_line(folder, tmp_path, new_cut):
    proc, pause = start_paused(["cut", THEORY, "-o", folder, "--format", "svg"], "locked", tmp_path)
    wait_for(proc, pause, "locked")
    before = {k: v for k, v in snapshot(folder).items() if k != atomic.LOCK}
    second = leaffab("build", PROTOTYPE, "-o", folder, env={"LEAFFAB_LOCK_WAIT": "0"})
    _, err = second.communicate(timeout=300)
    assert second.returncode == 2
    assert len(err.strip().splitlines()) == 1
    assert f"leaffab: error: {folder}: another leaffab run is writing into this folder (process {proc.pid}" in err
    assert {k: v for k, v in snapshot(folder).items() if k != atomic.LOCK} == before
    (pause / "locked.go").touch()
    assert proc.wait(timeout=300) == 0
    assert snapshot(folder) == new_cut


def test_two_runs_into_one_folder_at_once_publish_one_after_the_other(folder, tmp_path, new_cut):
    first, pause = start_paused(["build", PROTOTYPE, "-o", folder], "locked", tmp_path)
    wait_for(first, pause, "locked")
    second = leaffab("cut", THEORY, "-o", folder, "--format", "svg")  # waits for the lock
    time.sleep(1.0)
    assert second.poll() is None
    (pause / "locked.go").touch()
    assert first.wait(timeout=300) == 0
    _, err = second.communicate(timeout=300)
    assert second.returncode == 0, err
    # The later run's set, whole, and a record that agrees with the files.
    assert snapshot(folder) == new_cut
    record = json.loads((folder / atomic.RECORD).read_text())["files"]
    assert set(record) == {p.name for p in folder.iterdir() if not p.name.startswith(".")}


# --- signals at every moment ---------------------------------------------------------------------

def test_any_number_of_signals_while_publishing_leave_the_new_set_and_no_staging(folder, tmp_path, new_cut):
    code, err = run_stopped(["cut", THEORY, "-o", folder, "--format", "svg"], "publishing", signal.SIGINT, tmp_path,
                            release=True, signals=4)
    assert code == 130
    assert err.strip().splitlines() == [NEW_SET.format("SIGINT", folder)]
    assert snapshot(folder) == new_cut


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signals_during_the_cleanup_of_an_interrupted_run_leave_the_old_set_and_no_staging(folder, tmp_path, sig):
    before = snapshot(folder)
    code, err = run_stopped(["cut", THEORY, "-o", folder, "--format", "svg"], "staging", sig, tmp_path,
                            then="cleanup", then_signals=3)
    assert code == 128 + sig
    assert err.strip().splitlines() == [OLD_SET.format(signal.Signals(sig).name)]
    assert snapshot(folder) == before


def test_sigkill_then_a_cut_with_fewer_formats_leaves_only_the_second_set(folder, tmp_path, run_cli):
    run_stopped(["cut", THEORY, "-o", folder, "--format", "svg,pdf"], "publishing", signal.SIGKILL, tmp_path)
    code, out, err = run_cli("cut", THEORY, "-o", folder, "--format", "dxf")
    assert code == 0, err
    fresh = tmp_path / "fresh"
    assert run_cli("cut", THEORY, "-o", fresh, "--format", "dxf")[0] == 0
    assert snapshot(folder) == snapshot(fresh)


def test_an_edited_output_is_kept_and_named_when_the_build_writes_it_again(folder, run_cli):
    (folder / "assembly.md").write_text("my notes at the laser\n")
    code, _, err = run_cli("cut", THEORY, "-o", folder, "--format", "svg")
    assert code == 0, err
    assert (folder / "assembly.edited.md").read_text() == "my notes at the laser\n"
    assert "kept assembly.md (edited since leaffab wrote it) as assembly.edited.md" in err
    assert (folder / "assembly.md").read_text().startswith("#")  # this build's steps
    code, _, err = run_cli("cut", THEORY, "-o", folder, "--format", "svg")  # unchanged now: replaced quietly
    assert code == 0 and "kept assembly.md" not in err
    assert (folder / "assembly.edited.md").read_text() == "my notes at the laser\n"
