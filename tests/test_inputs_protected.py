"""Every input protected, for every command that writes: each command registered in
``leaffab.cli.COMMANDS`` is found by its options, and each of its outputs is aimed at the design's
own inputs (the design file and the test data its ``[calibration]`` names). Every such run is
refused with one line and leaves the input as it was. A new command is covered without listing it
here; only a value for a new required option has to be added to ``REQUIRED``."""

from __future__ import annotations

import argparse
import hashlib
import re
import shutil
from pathlib import Path

import pytest

from leaffab import cli
from leaffab.commands.common import OUTPUT_OPTIONS
from leaffab.resources import template_path

PROTOTYPE = template_path("paper-prototype")
CSV = PROTOTYPE.parent.parent / "calibration" / "pet-crease-cyclic-100.csv"

REQUIRED = {"width": "25", "height": "0.3", "target_height": "0.3", "control": "1,2", "flap_length": "20",
            "initial_angle": "100", "object_mass": "22.3", "object_radius": "35", "drop_height": "600"}
"""Values of required options that are not files (a new command with a new one adds it here)."""

FAST = {"simulate": ["--max-steps", "3"], "xi-map": ["--step", "30"], "landscape": ["--points", "101"],
        "calibrate": ["--flap-length", "20", "--initial-angle", "100"], "sweep": ["--workers", "1"],
        "design-for": ["--workers", "1", "--top", "1", "--samples", "1", "--fix", "pattern.n_cell=5",
                       "--fix", "pattern.L1_mm=70", "--fix", "pattern.L2_mm=30", "--fix", "pattern.outer_length_mm=70",
                       "--fix", 'pet.creases=["boundary"]', "--fix", "pet.cut_length_mm=1", "--fix", "pet.gap_mm=8"]}
"""Options that keep a command's work small (or that it needs although argparse cannot say so)."""

DROPS = "height_mm,outcome\n300,no_trigger\n400,grasp\n500,grasp\n"
"""The drops of the commands that take a drop-test file (``drops fit``), beside d.toml."""

CHOICE = {"psi": "10"}
"""A member of a required group of options that is not a file (``shape --psi``)."""


def subcommands() -> dict[str, argparse.ArgumentParser]:
    """Every command by its words, a command's own subcommands too (``drops fit``)."""
    def walk(parser, prefix):
        for a in parser._actions:
            if isinstance(a, argparse._SubParsersAction):
                for name, p in a.choices.items():
                    yield f"{prefix}{name}", p
                    yield from walk(p, f"{prefix}{name} ")

    return dict(walk(cli.build_parser(), ""))


def output_actions(p: argparse.ArgumentParser):
    return [a for a in p._actions if a.dest in OUTPUT_OPTIONS and a.dest != "help"]


def is_folder(action) -> bool:
    return "DIR" in (action.metavar or "")


def suffix_of(action) -> str:
    """A file ending the option accepts, from its metavar or help (``FILE.obj``, ``(.png, ...)``)."""
    m = re.search(r"\.([a-z][a-z0-9]*)\b", f"{action.metavar or ''} {action.help or ''}".lower())
    return "." + m.group(1) if m else ".out"


def digest(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


@pytest.fixture
def user(tmp_path):
    """The user's folder: d.toml, whose [calibration] data is data.csv beside it."""
    shutil.copy(CSV, tmp_path / "data.csv")
    text = PROTOTYPE.read_text().replace('data = "../calibration/pet-crease-cyclic-100.csv"', 'data = "data.csv"')
    (tmp_path / "d.toml").write_text(text)
    (tmp_path / "drops.csv").write_text(DROPS)
    return tmp_path


def command_line(name: str, p: argparse.ArgumentParser, design: Path, data: Path, aim: dict[str, str],
                 scratch: Path) -> list[str]:
    args = name.split()
    for a in p._actions:
        if a.option_strings or isinstance(a, argparse._SubParsersAction):
            continue
        if a.dest == "design":
            args.append(str(design))
        elif a.dest == "data":
            args.append(str(data))
        elif a.dest == "drops_file":
            args.append(aim.get("drops_file", str(design.parent / "drops.csv")))
        elif a.dest == "output" and name == "init":
            args.append(aim.get("output", str(scratch / "new.toml")))
        elif a.dest == "spec":  # a sweep of one row of the design; a SPEC run needs its results file
            scratch.mkdir(parents=True, exist_ok=True)
            spec = scratch / "spec.toml"
            spec.write_text(f'base = "{design}"\n[grid]\n"pattern.n_cell" = [5]\n')
            args.append(str(spec))
            if "output" not in aim:
                args += ["-o", str(scratch / "results.csv")]
        elif a.dest not in ("help", "command"):
            raise AssertionError(f"{name}: positional {a.dest!r} has no value here")
    required = [a for a in p._actions if a.option_strings and a.required]
    for group in p._mutually_exclusive_groups:
        if group.required:
            required.append(next(a for a in group._group_actions if a.dest in REQUIRED or a.dest in CHOICE))
    if any(a.dest == "stack" for a in p._actions):  # design-for: the design is the stack it searches from
        args += ["--stack", str(design)]
    for a in output_actions(p):
        if a.dest in aim:
            args += [a.option_strings[-1], aim[a.dest]]
        elif a.required:
            args += [a.option_strings[-1], str(scratch / ("out" if is_folder(a) else "out" + suffix_of(a)))]
    for a in required:
        if a.dest in OUTPUT_OPTIONS:
            continue
        value = REQUIRED.get(a.dest, CHOICE.get(a.dest))
        assert value is not None, f"leaffab {name}: add a value for the required option {a.option_strings[-1]}"
        args += [a.option_strings[-1], value]
    return args + FAST.get(name, [])


def file_cases():
    for name, p in subcommands().items():
        for a in output_actions(p):
            if not is_folder(a) and not (name == "init" and a.dest == "output"):
                takes_design = any(b.dest == "design" for b in p._actions)
                targets = ("design", "data") if takes_design else ("data",)
                if any(b.dest == "drops_file" for b in p._actions):
                    targets += ("drops",)
                for target in targets:
                    yield pytest.param(name, a.dest, target, id=f"{name}-{a.dest}-onto-{target}")


def test_every_writing_command_is_found():
    found = {name for name, p in subcommands().items() if output_actions(p)}
    # The commands that wrote files when this test was written; others are found the same way.
    assert {"init", "build", "pattern", "landscape", "xi-map", "simulate", "shape", "calibrate", "drop", "tune",
            "report", "cut", "coupon", "drops fit"} <= found


@pytest.mark.parametrize("name, dest, target", list(file_cases()))
def test_no_output_file_of_any_command_overwrites_the_designs_inputs(run_cli, user, name, dest, target):
    p = subcommands()[name]
    (action,) = [a for a in output_actions(p) if a.dest == dest]
    victim = user / {"design": "d.toml", "data": "data.csv", "drops": "drops.csv"}[target]
    before = digest(victim)
    suffix = suffix_of(action)
    for _ in range(3):  # a command that wants another file ending says which; aim with that one
        link = user / ("aimed" + suffix)  # the name an output needs, the file an input is
        link.symlink_to(victim.name)
        args = command_line(name, p, user / "d.toml", user / "data.csv", {dest: str(link)}, user / "scratch")
        code, _, err = run_cli(*args)
        wanted = re.search(r"expected a file ending in (\.\w+)", err)
        if not wanted:
            break
        suffix = wanted.group(1)
    lines = err.strip().splitlines()
    assert code == 2, (args, err)
    assert len(lines) == 1 and "refusing to overwrite an input file" in lines[0], (args, err)
    assert digest(victim) == before


def folder_cases():
    for name, p in subcommands().items():
        for a in output_actions(p):
            if is_folder(a):
                yield pytest.param(name, a.dest, id=f"{name}-{a.dest}",
                                   marks=[pytest.mark.slow] if name == "build" else [])


@pytest.mark.parametrize("name, dest", list(folder_cases()))
def test_no_output_folder_of_any_command_overwrites_the_designs_data_lying_in_it(run_cli, user, tmp_path, name, dest):
    # What the command writes, learnt from a run into an empty folder; then the design's data is
    # given the name of one of those files, in the folder the command writes.
    p = subcommands()[name]
    probe = tmp_path / "probe"
    code, _, err = run_cli(*command_line(name, p, user / "d.toml", user / "data.csv", {dest: str(probe)}, tmp_path))
    assert code == 0, err
    written = sorted(q.name for q in probe.iterdir() if not q.name.startswith("."))
    out = user / "out"
    out.mkdir()
    for victim_name in (written[0], written[-1]):
        victim = out / victim_name
        shutil.copy(CSV, victim)
        text = PROTOTYPE.read_text().replace('data = "../calibration/pet-crease-cyclic-100.csv"',
                                             f'data = "out/{victim_name}"')
        (user / "d2.toml").write_text(text)
        before = digest(victim)
        code, _, err = run_cli(*command_line(name, p, user / "d2.toml", victim, {dest: str(out)}, tmp_path))
        lines = err.strip().splitlines()
        assert code == 2 and len(lines) == 1 and "refusing to overwrite an input file" in lines[0], err
        assert digest(victim) == before
        victim.unlink()
