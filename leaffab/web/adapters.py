"""Thin adapters from the page's requests to today's library APIs.

Each function takes a validated :class:`~leaffab.design.Design` (or the page's design document)
and returns plain JSON-ready data or bytes; nothing here knows about HTTP. When a library API
moves, only this module follows it.

The page's design document is the design file as a TOML table would parse (``{"pattern": {"n_cell":
5, ...}, "creases": {"main": {...}}, "layers": [...]}``) plus ``data_id``: the store key of the
test data that ``[calibration].data`` names. The server never opens a path that came from the page.
"""

from __future__ import annotations

import io
import math
import os
import subprocess
import sys
import tempfile
import tomllib
import zipfile
from dataclasses import replace
from pathlib import Path

from leaffab.errors import LeaffabError
from leaffab.web.store import DataFile, Store, safe_name

LANDSCAPE_POINTS = 401
"""Samples of E(psi) sent to the page; the extrema themselves are located to 1e-6 of the spacing."""

FOLD_FRAMES = 61
"""Folded shapes sent per design, evenly in psi over the uniform path; the slider picks one."""

BUILD_TIMEOUT_S = 120
"""Longest a build ZIP may take (a build at the work limits takes about 30 s on a small laptop)."""


def design_from_document(doc: dict, store: Store, *, need_data: bool = True):
    """(Design, DataFile or None) of the page's design document; LeaffabError naming the key.

    ``need_data`` False (the design TOML download): a ``[calibration]`` whose test data were not
    uploaded keeps its file name, which is written but never opened."""
    from leaffab.design import design_from_dict

    if not isinstance(doc, dict) or not isinstance(doc.get("design"), dict):
        raise LeaffabError("expected a JSON object with a 'design' table")
    data = dict(doc["design"])
    dyn = data.get("dynamics")
    if isinstance(dyn, dict) and dyn.get("drops_fit") is not None:
        raise LeaffabError("[dynamics] drops_fit: the page cannot use a drops fit (the server opens no file named "
                           "by the page); leave it empty and pass the fit to leaffab build --drops-fit")
    entry = None
    cal = data.get("calibration")
    if isinstance(cal, dict):
        entry = store.get(doc.get("data_id"))
        name = cal.get("data")
        if entry is None and not need_data and isinstance(name, str):
            data["calibration"] = {**cal, "data": safe_name(name)}
            design = design_from_dict(data)
            return replace(design, calibration=replace(design.calibration, data=Path(safe_name(name)))), None
        if entry is None or name != entry.name:
            raise LeaffabError("[calibration] data: upload the test data file here (the server opens no file "
                               "named by the page)")
        # A name, not a path: resolved against nothing the client controls, and never opened.
        data["calibration"] = {**cal, "data": entry.name}
    design = design_from_dict(data)
    if design.calibration is not None:
        design = replace(design, calibration=replace(design.calibration, data=Path(entry.name)))
    return design, entry


def calibration_key(design, entry: DataFile) -> tuple:
    """What a calibration of the data file ``entry`` depends on: its bytes (sha256) and name and the
    design's ``[calibration]`` fixture and column choices; the key of the server's calibration store."""
    c = design.calibration
    return (entry.sha256, entry.name, c.width_mm, c.flap_length_mm, c.initial_angle_deg, c.displacement_col,
            c.force_col, c.cycle_col, c.angle_col, c.moment_col)


def calibrate_file(design, path: str, label: str):
    """The design's ``[calibration]`` fitted to the test data at ``path`` (run in a worker process:
    :mod:`leaffab.web.worker`); errors name the upload by its ``label``, never the temporary path."""
    from leaffab.calibration import calibrate_design

    try:
        return calibrate_design(replace(design, calibration=replace(design.calibration, data=Path(path))))
    except LeaffabError as exc:
        raise LeaffabError(f"[calibration] data: {str(exc).replace(str(path), label)}") from None


async def calibration_result(design, entry: DataFile, store: Store):
    """The design's ``[calibration]`` fitted to the uploaded data (cached by content and fixture),
    computed in a worker process with its own memory limit; the temporary copy the reader opens is
    removed here, whatever happens to the worker."""
    from leaffab.web.worker import run_isolated

    key = calibration_key(design, entry)
    result = store.calibration(key)
    if result is None:
        with tempfile.TemporaryDirectory(prefix="leaffab-serve-") as tmp:
            path = Path(tmp) / entry.name
            path.write_bytes(entry.content)
            result = await run_isolated(calibrate_file, design, str(path), entry.name,
                                        what="[calibration] data: reading the uploaded test data")
        store.keep_calibration(key, result)
    return result


def check_upload(content: bytes, label: str) -> None:
    """The readers' limits and checks (:mod:`leaffab.readers.guard`) on uploaded test data, run in a
    worker process when the file arrives, so a hostile file is refused at once, at its field."""
    from leaffab.readers import guard

    try:
        guard.check(label, content)
    except LeaffabError as exc:
        raise LeaffabError(f"[calibration] data: {exc}") from None


def pattern_view(pattern, title: str) -> dict:
    """The crease pattern SVG (the same drawing ``leaffab pattern`` and ``build`` write) and its
    crease counts by assignment."""
    from leaffab.pattern.svg import crease_pattern_drawing
    from leaffab.writers.svg import render_svg

    asg = list(pattern.edges_assignment)
    return {
        "svg": render_svg(crease_pattern_drawing(pattern, title=title)).decode(),
        "creases": asg.count("M") + asg.count("V"),
        "mountain": asg.count("M"),
        "valley": asg.count("V"),
        "border": asg.count("B"),
    }


def landscape_view(design, as_built) -> dict:
    """E(psi) along the uniform path (docs/model.md §5) and its extrema, on the laminate as cut
    (``as_built``, whose notes say when leaffab cannot cut the design)."""
    from leaffab.asbuilt import landscape

    ls = landscape(design, points=LANDSCAPE_POINTS, as_built=as_built)
    doc = ls.as_json()
    return {
        "psi_deg": doc["path"]["psi_deg"],
        "energy_J": doc["path"]["energy_J"],
        "minima": doc["minima"],
        "peak": doc["peak"],
        "delta_E_g_J": ls.delta_E_g_J,
        "delta_E_r_J": ls.delta_E_r_J,
        "xi": ls.xi,
        "stable_states": ls.stable_states,
        "bistable": ls.bistable,
        "notes": list(as_built.notes),
    }


def prediction_view(design, calibration=None, *, as_built=None) -> dict:
    """The drop-trigger height (:func:`leaffab.prediction.threshold.predict`), or why there is none."""
    from leaffab.prediction.threshold import NotBistableError, predict

    try:
        return {"ok": True, **predict(design, calibration, as_built=as_built).to_json_dict()}
    except NotBistableError as exc:
        return {"ok": False, "note": str(exc).split(": ", 1)[-1]}


def folded_view(pattern, frames: int = FOLD_FRAMES) -> dict:
    """Panels and the 3-D vertex positions (mm) at ``frames`` values of psi over the uniform path
    (docs/model.md §2 and §3), in :func:`~leaffab.kinematics.folded.display_frame`."""
    import numpy as np

    from leaffab.kinematics import uniform
    from leaffab.kinematics.folded import display_frame, folded_vertices

    n, alpha = pattern.n_cell, pattern.alpha_rad
    lo, hi = uniform.branch_limits(alpha)
    # Stay a hair inside the branch ends, where panels meet and the closure is singular.
    psis = np.linspace(lo, hi, frames) * (1 - 1e-9)
    out = []
    for psi in psis:
        rm = np.full(n, float(uniform.rho_main(psi, alpha)))
        rb = np.full(n, float(uniform.rho_boundary(psi)))
        coords = display_frame(folded_vertices(pattern, rm, rb), pattern)
        out.append(np.round(coords, 4).tolist())
    return {
        "faces": [list(map(int, f)) for f in pattern.faces],
        "faces_cell": list(map(int, pattern.faces_cell)),
        "psi_deg": [math.degrees(p) for p in psis],
        "frames": out,
    }


def quick_views(design, entry: DataFile | None, store: Store, result=None) -> dict:
    """What the page redraws first on each change: pattern, landscape, trigger height (the folded
    shape and the laser layers follow in their own requests). ``result`` is the calibration of the
    uploaded data (:func:`calibration_result`), when the design has a ``[calibration]``."""
    from leaffab.asbuilt import solve
    from leaffab.pattern import pattern_for

    pattern = pattern_for(design)
    ab = solve(design, pattern=pattern)
    values = cal = None
    used = design
    if design.calibration is not None:
        from leaffab.prediction.calibrated import apply_calibration, from_cal_json

        values = from_cal_json(result.to_json_dict(), where=entry.name)
        cal = {k: v for k, v in result.to_json_dict().items() if k != "cycles"}
        # The landscape of the PET creases as calibrated, as predict and the report use it: the
        # page shows one dE_g, in the landscape and in the trigger height alike.
        used = apply_calibration(design, values)
    return {
        "name": design.name,
        "n_cell": design.pattern.n_cell,
        "pattern": pattern_view(pattern, f"{design.name} crease pattern"),
        "landscape": landscape_view(used, ab),
        "prediction": prediction_view(design, values, as_built=ab),
        "calibration": cal,
    }


def folded_views(design) -> dict:
    from leaffab.pattern import pattern_for

    return folded_view(pattern_for(design))


def layer_views(design) -> dict:
    """Each laser layer as the SVG that ``leaffab cut``/``build`` write, bottom to top."""
    from leaffab.asbuilt import fabricate
    from leaffab.errors import naming_design_file
    from leaffab.fabrication.cutset import cut_outputs

    with naming_design_file(design):
        files = cut_outputs(design, fab=fabricate(design), formats=("svg",))
    return {"layers": [{"name": layer.name, "role": layer.role, "svg": files[f"{layer.name}.svg"].decode()}
                       for layer in design.layers]}


def design_file_name(design) -> str:
    return safe_name(design.name, "design") + ".toml"


def design_toml(design) -> str:
    """The design as edited, as a complete design file (:func:`leaffab.design.dump_design`);
    ``[calibration].data`` is the uploaded file's name, next to the design file."""
    from leaffab.design import dump_design

    return dump_design(design)


def build_zip(design, entry: DataFile | None, *, progress=None, on_process=None, budget: int | None = None) -> bytes:
    """A ZIP of exactly what ``leaffab build NAME.toml`` writes, run in a folder holding the
    downloaded NAME.toml (and the test data under its name), with that NAME.toml and test data
    beside the outputs: unzipped, the folder builds itself again (``leaffab build NAME.toml``).

    It runs that command in a temporary folder, because the build records the design file as it
    was named on the command line, with its SHA-256 (the report's provenance): only the real
    command, on the real file, gives the same bytes. The command runs with a memory limit
    (``RLIMIT_AS``, ``budget`` bytes) and a time limit (:data:`BUILD_TIMEOUT_S`), in a session of
    its own. Its ``--progress-json`` lines are passed on to ``progress`` (:mod:`leaffab.progress`),
    which may raise Cancelled: the build is then killed. ``on_process`` gets the child process as
    soon as it runs (a job's cancel, or a request that goes away, kills it). The ZIP is
    deterministic: sorted names, fixed timestamps and permissions.
    """
    import threading

    from leaffab.progress import parse_json_line
    from leaffab.web.worker import MEMORY_BUDGET_BYTES

    toml_name = design_file_name(design)
    limit = MEMORY_BUDGET_BYTES + 512 * 1024 * 1024 if budget is None else budget

    with tempfile.TemporaryDirectory(prefix="leaffab-serve-") as tmp:
        folder = Path(tmp)
        inputs = {toml_name: design_toml(design).encode("utf-8")}
        if entry is not None:
            inputs[entry.name] = entry.content
        for name, data in inputs.items():
            (folder / name).write_bytes(data)
        env = {k: v for k, v in os.environ.items() if k not in ("LEAFFAB_DEBUG", "LEAFFAB_TEST_PAUSE")}
        proc = subprocess.Popen([sys.executable, "-m", "leaffab", "--progress-json", "build", toml_name, "-o", "out"],
                                cwd=folder, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL,
                                env=env, text=True, encoding="utf-8", errors="replace", start_new_session=True)
        _limit_memory(proc.pid, limit)
        timer = threading.Timer(BUILD_TIMEOUT_S, proc.kill)
        timer.start()
        errors = []
        try:
            if on_process is not None:
                on_process(proc)
            for line in proc.stderr:
                event = parse_json_line(line.rstrip("\n"))
                if event is not None:
                    if progress is not None:
                        progress(event["stage"], event.get("done"), event.get("total"))
                elif line.startswith("leaffab: error: "):
                    errors.append(line.rstrip("\n")[len("leaffab: error: "):])
            code = proc.wait()
        finally:
            timer.cancel()
            if proc.poll() is None:
                proc.kill()
                proc.wait()
            proc.stderr.close()
        if code != 0:
            raise LeaffabError(errors[-1] if errors else (
                f"leaffab build stopped (exit status {code}; its memory limit is {limit // (1024 * 1024)} MB, "
                f"its time limit {BUILD_TIMEOUT_S} s)"))
        files = {p.name: p.read_bytes() for p in (folder / "out").iterdir()}
        clash = sorted(set(files) & set(inputs))
        if clash:
            raise LeaffabError(f"[calibration] data: the test data's name {clash[0]} is also a build output; "
                               "upload it under another name")
        return zip_files({**files, **inputs})


def _limit_memory(pid: int, limit: int) -> None:
    """Cap the child's address space (``RLIMIT_AS``) from the parent, as soon as it has started:
    its own memory, not the server's. (A ``preexec_fn`` would do it before exec, but may deadlock
    the child of a server with threads: the job threads.)"""
    import resource

    try:
        hard = resource.prlimit(pid, resource.RLIMIT_AS)[1]
        resource.prlimit(pid, resource.RLIMIT_AS, (limit if hard == resource.RLIM_INFINITY else min(limit, hard), hard))
    except (OSError, AttributeError):  # the child is gone already, or no prlimit on this system
        pass


def window_view(design, entry: DataFile | None, store: Store, *, result=None, progress=None) -> dict:
    """The capture window of ``design`` (``leaffab window`` without its band, docs/model.md §9) with
    the inputs ``leaffab build`` uses: ``result``, the uploaded test data's calibration
    (:func:`calibration_result`, when the design has a ``[calibration]``) and its loss factor,
    flagged synthetic when they are the bundled example
    (:func:`leaffab.dynamics.answer.inputs_from_design`, shown the upload's own bytes, never a path
    from the page)."""
    from leaffab.dynamics.answer import inputs_from_design, window_document
    from leaffab.prediction.threshold import NotBistableError

    values = None
    if design.calibration is not None:
        from leaffab.prediction.calibrated import from_cal_json

        values = from_cal_json(result.to_json_dict(), where=entry.name)
    with tempfile.TemporaryDirectory(prefix="leaffab-serve-") as tmp:
        seen = design
        if entry is not None:
            (Path(tmp) / entry.name).write_bytes(entry.content)
            seen = replace(design, calibration=replace(design.calibration, data=Path(tmp) / entry.name))
        inputs = inputs_from_design(seen, values, result)
    try:
        doc = window_document(design, inputs, band=False, progress=progress or (lambda *a: None))
    except NotBistableError as exc:
        return {"ok": False, "name": design.name, "note": str(exc).split(": ", 1)[-1]}
    return {"ok": True, "name": design.name, **{k: doc[k] for k in (
        "h_trigger_m", "h_escape_m", "escape_search_limit_m", "margin_height_m", "sweep", "h_star_m", "leaf_mass_g",
        "ball_mass_g", "loss_factor", "loss_factor_source", "restitution", "calibration_synthetic")}}


def zip_files(files: dict[str, bytes]) -> bytes:
    """``files`` (name -> bytes, flat) as a deterministic ZIP: sorted names, fixed timestamps."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name in sorted(files):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, files[name])
    return buf.getvalue()


def zip_folder(folder: Path) -> bytes:
    """The files of ``folder`` (flat) as a deterministic ZIP (:func:`zip_files`)."""
    return zip_files({p.name: p.read_bytes() for p in Path(folder).iterdir()})


def document_of_design(design) -> dict:
    """The page's design table for ``design``: every value written out, as ``dump_design`` does."""
    doc = tomllib.loads(design_toml(design))
    if "drops_fit" in doc.get("dynamics", {}):  # a file on this machine: the page cannot send it back
        del doc["dynamics"]["drops_fit"]
        if not doc["dynamics"]:
            del doc["dynamics"]
    if design.calibration is not None:
        doc["calibration"]["data"] = safe_name(Path(design.calibration.data).name)
    return doc


def parse_design_upload(content: bytes, label: str) -> dict:
    """An uploaded design file, validated, as the page's design table. Its ``[calibration].data``
    keeps only the file name: the page must upload that file too."""
    from leaffab.design import design_from_dict
    from leaffab.design.loader import parse_toml

    where = safe_name(label, "design.toml")
    data = parse_toml(content, where=where)
    cal = data.get("calibration")
    if isinstance(cal, dict) and isinstance(cal.get("data"), str):
        data["calibration"] = {**cal, "data": safe_name(cal["data"])}
    # source: the file's name gives the design its default name; only the name, never a folder.
    return document_of_design(design_from_dict(data, source=Path(where)))


def initial_state(path: Path | None, store: Store) -> dict:
    """The design the server was started with (the bundled prototype by default), with its test
    data read from the server's own disk: the operator named that file, not a page."""
    from leaffab.design import load_design
    from leaffab.inputfiles import read_input
    from leaffab.resources import template_path

    source = Path(path) if path is not None else template_path("paper-prototype")
    design = load_design(source)
    data_id = None
    if design.calibration is not None:
        entry = store.add(Path(design.calibration.data).name, read_input(Path(design.calibration.data),
                                                                          what="calibration data"))
        data_id = store.key(entry)
        design = replace(design, calibration=replace(design.calibration, data=Path(entry.name)))
    return {"design": document_of_design(design), "data_id": data_id, "data_name": None if data_id is None
            else design.calibration.data.name}
