"""Only regular files are read: a FIFO, a device, a folder or a symbolic link loop given as any
input (test data, design, calibration, drop file, a design's ``[calibration] data``) is refused
up front in one line naming the file and what it is, and never waited on; files over the size
limit of their kind are refused before they are read; a closed standard output is refused before
any work; a signal at any moment of start-up is one line, never a traceback."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from leaffab.resources import template_path

PROTOTYPE = template_path("paper-prototype")
THEORY = template_path("theory-identical-kappa")
CSV = PROTOTYPE.parent.parent / "calibration" / "pet-crease-cyclic-100.csv"


def leaffab(*args, timeout=120, **kw):
    return subprocess.run([sys.executable, "-m", "leaffab", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, stdin=subprocess.DEVNULL, **kw)


def one_line(r, *mentions):
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1 and lines[0].startswith("leaffab: error: ") and "internal error" not in lines[0], r.stderr
    for m in mentions:
        assert m in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def fifo(tmp_path):
    p = tmp_path / "pipe"
    os.mkfifo(p)
    return p


def design_with_data(tmp_path, data: str) -> Path:
    d = tmp_path / "d.toml"
    d.write_text(PROTOTYPE.read_text().replace('data = "../calibration/pet-crease-cyclic-100.csv"', f'data = "{data}"'))
    return d


FIFO_CASES = {
    "inspect-data": lambda t: ("inspect", t / "x.csv"),
    "calibrate-data": lambda t: ("calibrate", t / "x.csv", "--width", "25", "--flap-length", "20",
                                 "--initial-angle", "100"),
    "landscape-design": lambda t: ("landscape", t / "x.toml"),
    "build-design": lambda t: ("build", t / "x.toml", "-o", t / "out"),
    "predict-calibration": lambda t: ("predict", THEORY, "--calibration", t / "x.json"),
    "report-drops": lambda t: ("report", THEORY, "--drops", t / "x.csv", "-o", t / "r.html"),
    "serve-design": lambda t: ("serve", t / "x.toml", "--port", "0"),
}


@pytest.mark.parametrize("case", list(FIFO_CASES))
def test_a_fifo_given_as_any_input_is_refused_at_once_naming_it(tmp_path, fifo, case):
    for link in ("x.csv", "x.toml", "x.json"):
        (tmp_path / link).symlink_to(fifo)  # the file ending a command asks for; a FIFO behind it
    one_line(leaffab(*FIFO_CASES[case](tmp_path)), "is a FIFO (named pipe), not a regular file")
    assert not (tmp_path / "out").exists() and not (tmp_path / "r.html").exists()


@pytest.mark.parametrize("data, what", [("pipe", "is a FIFO (named pipe)"), ("/dev/zero", "is a character device"),
                                        ("folder", "is a folder"), ("loop.csv", "leads back to itself (a loop)"),
                                        ("missing.csv", "does not exist")])
def test_a_designs_calibration_data_that_is_no_regular_file_is_named_for_what_it_is(tmp_path, fifo, data, what):
    (tmp_path / "folder").mkdir()
    (tmp_path / "loop.csv").symlink_to("loop.csv")
    d = design_with_data(tmp_path, data)
    line = one_line(leaffab("predict", d), what, "[calibration] data")
    assert str(d) in line


def test_a_symbolic_link_loop_as_the_design_is_one_line(tmp_path):
    (tmp_path / "a.toml").symlink_to("b.toml")
    (tmp_path / "b.toml").symlink_to("a.toml")
    one_line(leaffab("landscape", tmp_path / "a.toml"), "a.toml", "leads back to itself")


def test_a_device_as_test_data_is_refused_not_read(tmp_path):
    (tmp_path / "zero.csv").symlink_to("/dev/zero")
    one_line(leaffab("inspect", tmp_path / "zero.csv"), "is a character device")


@pytest.mark.parametrize("what, make, size", [("design file", "d.toml", 2 * 1024 * 1024),
                                              ("data file", "big.csv", 2 * 1024 ** 3)])
def test_a_file_over_the_size_limit_is_refused_before_it_is_read(tmp_path, what, make, size):
    p = tmp_path / make
    with open(p, "wb") as fh:  # sparse: no disk is used, but the size is real
        fh.truncate(size)
    args = ("landscape", p) if make.endswith(".toml") else ("inspect", p)
    one_line(leaffab(*args), str(p), f"the {what} is", "more than the limit")


def test_a_closed_standard_output_is_refused_before_any_work(tmp_path):
    out = tmp_path / "out"
    r = subprocess.run(f'exec "{sys.executable}" -m leaffab build "{THEORY}" -o "{out}" >&-', shell=True,
                       capture_output=False, stderr=subprocess.PIPE, text=True, timeout=120)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == ["leaffab: error: standard output is closed; give leaffab one "
                                             "(>/dev/null discards what it prints)"]
    assert not out.exists()


@pytest.mark.slow
@pytest.mark.parametrize("sig, count", [(signal.SIGINT, 1), (signal.SIGTERM, 1), (signal.SIGINT, 3)])
def test_a_signal_at_any_moment_of_start_up_is_one_line_and_no_traceback(tmp_path, sig, count):
    # From leaffab's first line on (the interpreter's own start-up before it is Python's, not
    # leaffab's): signals at delays spread over the first 0.3 s, and at the very start.
    delays = [0.0, 0.001, 0.002, 0.003, 0.005, 0.007, 0.01, 0.015, 0.02, 0.03, 0.04, 0.055, 0.07, 0.085, 0.1,
              0.125, 0.15, 0.175, 0.2, 0.25, 0.3]
    for i, delay in enumerate(delays):
        started = tmp_path / f"started-{i}"
        out = tmp_path / f"p{i}.fold"
        proc = subprocess.Popen([sys.executable, "-m", "leaffab", "pattern", str(THEORY), "-o", str(out)],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                env={**os.environ, "LEAFFAB_TEST_STARTED": str(started)})
        deadline = time.monotonic() + 60
        while not started.exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.0005)
        time.sleep(delay)
        for _ in range(count):
            proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
        assert "Traceback" not in err and "Error" not in err, (delay, err)
        lines = err.strip().splitlines()
        if proc.returncode == 0:  # finished before the signal
            assert lines == [] and out.is_file(), (delay, err)
            continue
        # A SIGINT that passed through an extension module's start-up code makes Python end the
        # process by SIGINT itself, after leaffab's line (the POSIX way; the shell says 130 either way).
        assert proc.returncode in ((128 + sig, -sig) if sig == signal.SIGINT else (128 + sig,)), (delay, err)
        assert len(lines) == 1 and lines[0].startswith(f"leaffab: interrupted ({signal.Signals(sig).name})"), err
        assert out.is_file() == ("after this run's outputs were published" in lines[0]), (delay, err)
        assert not [q for q in tmp_path.iterdir() if q.name.startswith(".leaffab")], (delay, err)


_SWALLOWED = """
import sys, time, weakref
from leaffab import atomic, cli
import leaffab.commands.pattern as command

real = command.run


def run(args):
    class Thing:
        pass

    thing = Thing()
    # the signal's handler runs inside a weakref callback (as in importlib's module-lock cleanup,
    # which every import runs), where Python cannot raise its exception
    ref = weakref.ref(thing, lambda _: atomic.on_signal({sig}))
    del thing
    if {more_work}:
        time.sleep(20)
        return real(args)
    return 0


command.run = run
raise SystemExit(cli.main(sys.argv[1:]))
"""


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize("more_work", [True, False], ids=["work-goes-on", "run-ends-at-once"])
def test_a_signal_python_swallows_in_a_weakref_callback_still_stops_the_run_in_one_line(tmp_path, sig, more_work):
    # Python prints "Exception ignored in ..." with a traceback for an exception raised in a weakref
    # callback, and goes on as if no signal had come; the run must stop all the same, before its
    # outputs are written (or at its end, when it ends first).
    out = tmp_path / "p.fold"
    r = subprocess.run([sys.executable, "-c", _SWALLOWED.format(sig=int(sig), more_work=more_work), "pattern",
                        str(THEORY), "-o", str(out)], capture_output=True, text=True, timeout=120,
                       stdin=subprocess.DEVNULL)
    name = signal.Signals(sig).name
    assert r.stderr.strip().splitlines() == [f"leaffab: interrupted ({name}); nothing was published, the files are "
                                             "as they were before this run"], r.stderr
    assert r.returncode == 128 + sig
    assert not out.exists()
