"""Whether a calibration rests on synthetic data (docs/model.md §9: every number that rests on it
says so).

True for a test file whose header (the metadata block before the data) says "synthetic", for the
bundled example file (by content hash, wherever it was copied), and for a CAL.json that says
``"synthetic": true`` or whose ``source`` is such a file (its recorded sha256 is the bundled file's,
or the file it names says so).
"""

from __future__ import annotations

import hashlib
import json
from functools import lru_cache
from pathlib import Path

HEAD_BYTES = 4096


@lru_cache(maxsize=1)
def _bundled_hashes() -> frozenset[str]:
    from leaffab.resources import bundled_dir

    try:
        folder = bundled_dir("calibration")
    except FileNotFoundError:
        return frozenset()
    out = set()
    for p in folder.glob("*.csv"):
        if _head_says_synthetic(p):
            out.add(hashlib.sha256(p.read_bytes()).hexdigest())
    return frozenset(out)


def _head_says_synthetic(path: Path) -> bool:
    try:
        with open(path, "rb") as fh:
            head = fh.read(HEAD_BYTES)
    except OSError:
        return False
    return b"synthetic" in head.lower()


def data_file_is_synthetic(path: str | Path) -> bool:
    """A test-data file: its header says so, or it is the bundled example."""
    p = Path(path)
    if _head_says_synthetic(p):
        return True
    try:
        return hashlib.sha256(p.read_bytes()).hexdigest() in _bundled_hashes()
    except OSError:
        return False


def cal_json_is_synthetic(obj: dict, *, folder: Path | None = None) -> bool:
    """A CAL.json object (``leaffab calibrate`` output)."""
    if obj.get("synthetic") is True:
        return True
    src = obj.get("source")
    if isinstance(src, list):  # a pooled calibration names every specimen's file
        return any(cal_json_is_synthetic({"source": one}, folder=folder) for one in src)
    if isinstance(src, dict):
        if src.get("sha256") in _bundled_hashes():
            return True
        name = src.get("file")
        if isinstance(name, str):
            p = Path(name)
            for cand in (p, (folder / p.name) if folder is not None else None):
                if cand is not None and cand.is_file() and data_file_is_synthetic(cand):
                    return True
    return False


def calibration_path_is_synthetic(path: str | Path) -> bool:
    """A ``--calibration`` argument: a CAL.json or a test-data file."""
    p = Path(path)
    if p.suffix.lower() == ".json":
        try:
            obj = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return False
        return isinstance(obj, dict) and cal_json_is_synthetic(obj, folder=p.parent)
    return data_file_is_synthetic(p)


def run_is_synthetic(args, design) -> bool:
    """Whether the calibration a command uses (``--calibration``, else the design's
    ``[calibration]`` data unless ``--no-calibration``) is synthetic."""
    if getattr(args, "calibration", None):
        return calibration_path_is_synthetic(args.calibration)
    if getattr(args, "no_calibration", False) or design.calibration is None:
        return False
    return data_file_is_synthetic(design.calibration.data)
