"""Which column of a table is the displacement, force, time, cycle count, angle and moment.

In order: the user's ``--ROLE-col NAME`` (``none`` switches a role off); then the names of
:mod:`leaffab.readers.names`, for columns whose unit fits the role (a column named like the angle
but written in volts is not the angle); a candidate that measured nothing (empty, or one value in
every row, such as an unconnected channel filled with -1000000) is ignored with a note; last, a role
no name matched is inferred from the units: the only varying column in a force unit is the force,
the only one in a length unit the displacement, the only monotonic one in a time unit the time.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from leaffab.errors import LeaffabError
from leaffab.readers import names, units
from leaffab.readers.table import Block, Column

ROLES = ("displacement", "force", "time", "cycle", "angle", "moment")
QUANTITY = {"time": "time", "displacement": "length", "force": "force", "cycle": "count", "angle": "angle",
            "moment": "moment"}
NO_COLUMN = "none"
INFERRED_ROLES = ("force", "displacement", "time", "angle", "moment")


@dataclass(frozen=True)
class Assignment:
    """The roles found, how each was found (``flag``, ``name`` or ``inferred``), the columns left
    out and why, and notes for the user."""

    roles: dict[str, Column] = field(hash=False)
    sources: dict[str, str] = field(hash=False)
    ignored: dict[int, str] = field(hash=False)
    notes: tuple[str, ...] = ()


def switched_off(wanted: dict[str, str | None]) -> set[str]:
    """Roles the user turned off with ``--ROLE-col none``."""
    return {r for r, v in wanted.items() if v is not None and v.strip().casefold() == NO_COLUMN}


def find_named(path, block: Block, wanted: str, flag: str) -> Column:
    """The column the user named (its header, its name without unit, or the same after
    normalisation); an error listing the columns when there is none."""
    w = wanted.strip().casefold()
    for col in block.columns:
        if col.header.casefold() == w or col.name.casefold() == w:
            return col
    wn = names.normalise_name(wanted)
    for col in block.columns:
        if wn and names.normalise_name(col.header) == wn:
            return col
    listed = ", ".join(repr(c.header) for c in block.columns)
    raise LeaffabError(f"{path}: no column named {wanted!r} ({flag}); the columns are {listed}")


def measured_nothing(block: Block, col: Column) -> str | None:
    """Why a numeric column measured nothing (``is empty``, ``is zero in every row``, ``is constant
    (v in every row)``), or None when its values vary."""
    arr = block.values.get(col.index)
    if arr is None:
        return None
    finite = arr[np.isfinite(arr)]
    if finite.size == 0:
        return "is empty (no number in any row)"
    lo, hi = float(finite.min()), float(finite.max())
    if hi - lo <= 1e-12 * max(abs(lo), abs(hi)):
        return "is zero in every row" if hi == 0 else f"is constant ({finite[0]:.6g} in every row)"
    return None


def _check_unit(path, col: Column, role: str, flag: str) -> None:
    if not units.fits(QUANTITY[role], col.unit):
        q = units.quantity_of(col.unit)
        what = "a unit of another quantity" if q == "other" else f"a {q} unit"
        raise LeaffabError(f"{path}: column '{col.header}'{flag} is in {col.unit}, {what}, but the {role} "
                           f"needs a {QUANTITY[role]} unit ({units.DISPLAY[QUANTITY[role]]})")


def assign_roles(path, block: Block, wanted: dict[str, str | None], *, strict: bool = True) -> Assignment:
    """Give columns of ``block`` their roles (see the module docstring).

    With ``strict`` two columns that fit one role equally well are an error; otherwise (``leaffab
    inspect``) the role is left open with a note.
    """
    off = switched_off(wanted)
    chosen: dict[str, Column] = {}
    sources: dict[str, str] = {}
    ignored: dict[int, str] = {}
    notes: list[str] = []
    by_user: dict[int, str] = {}
    for role, name in wanted.items():
        if not name or role in off:
            continue
        col = find_named(path, block, name, f"--{role}-col")
        if col.index in by_user:
            other = by_user[col.index]
            raise LeaffabError(f"{path}: column '{col.header}' is named for two roles: {other} (--{other}-col) "
                               f"and {role} (--{role}-col)")
        if col.kind == "text":
            raise LeaffabError(f"{path}: column '{col.header}' (--{role}-col) holds text, not numbers")
        by_user[col.index] = role
        chosen[role] = col
        sources[role] = "flag"
    for role, col in chosen.items():
        _check_unit(path, col, role, f" (--{role}-col)")
    candidates: dict[str, list[tuple[tuple[int, int], Column]]] = {}
    for col in block.columns:
        if col.index in by_user or col.kind == "text":
            continue
        hit = names.match(col.name)
        if hit is None:
            continue
        role, rank = hit
        if role in off or role in chosen or (col.kind == "labels" and role != "cycle"):
            continue
        if not units.fits(QUANTITY[role], col.unit):
            notes.append(f"column '{col.header}' is named like the {role} but is in {col.unit}, not a "
                         f"{QUANTITY[role]} unit; it was not used as the {role}")
            continue
        why = measured_nothing(block, col)
        if why is not None:
            ignored[col.index] = why
            tail = ("; cycles are counted from the reversals" if role == "cycle" else "")
            notes.append(f"column '{col.header}' {why}: it was ignored as the {role}{tail}")
            continue
        candidates.setdefault(role, []).append((rank, col))
    for role in ROLES:
        if role in chosen or role not in candidates:
            continue
        ranked = sorted(candidates[role], key=lambda rc: (rc[0], rc[1].index))
        best = [c for r, c in ranked if r == ranked[0][0] and c.index not in {x.index for x in chosen.values()}]
        if not best:
            continue
        if len(best) > 1 and role not in ("time", "cycle"):
            listed = " and ".join(f"'{c.header}'" for c in best)
            msg = f"two columns could be the {role}: {listed}; choose one with --{role}-col"
            if strict:
                raise LeaffabError(f"{path}: {msg}")
            notes.append(msg)
            continue
        chosen[role] = best[0]
        sources[role] = "name"
    _infer(block, chosen, sources, ignored, off, notes)
    return Assignment(chosen, sources, ignored, tuple(notes))


def _infer(block: Block, chosen, sources, ignored, off, notes: list[str]) -> None:
    """Roles no name matched, from the units: exactly one varying column of the role's quantity
    (and, for the time, non-decreasing)."""
    used = {c.index for c in chosen.values()}
    for role in INFERRED_ROLES:
        if role in chosen or role in off:
            continue
        fit = []
        for col in block.columns:
            if col.index in used or col.index in ignored or col.kind != "number" or not col.unit.strip():
                continue
            if units.quantity_of(col.unit) != QUANTITY[role] or measured_nothing(block, col) is not None:
                continue
            if role == "time":
                arr = block.values[col.index]
                arr = arr[np.isfinite(arr)]
                if arr.size < 2 or np.any(np.diff(arr) < 0):
                    continue
            fit.append(col)
        if len(fit) == 1:
            col = fit[0]
            chosen[role] = col
            sources[role] = "inferred"
            used.add(col.index)
            notes.append(f"column '{col.header}' was inferred to be the {role} from its unit {col.unit} (no column "
                         f"is named like the {role}; name it with --{role}-col if this is wrong)")
        elif len(fit) > 1 and role in ("force", "displacement", "angle", "moment"):
            listed = ", ".join(f"'{c.header}'" for c in fit)
            notes.append(f"no column is named like the {role}, and {listed} are all in {QUANTITY[role]} units; "
                         f"name the {role} with --{role}-col")
