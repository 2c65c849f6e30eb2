"""The sweep specification, SPEC.toml (docs/model.md §11; the README's ``sweep`` section):

    base = "my.toml"                 # the design every row starts from, relative to SPEC
    [grid]                           # every combination of these values
    "pattern.n_cell" = [4, 5, 6]
    "pet.gap_mm" = [8.0, 11.5]
    [lhs]                            # or, instead of [grid]: a seeded Latin hypercube
    samples = 200
    seed = 1
    "pattern.L1_mm" = [40.0, 150.0]

Rows come in a fixed order: the grid as ``itertools.product`` over its keys in the file's order
(the last key varies fastest), the hypercube in the sampler's order.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from leaffab.errors import LeaffabError
from leaffab.sweep.keys import DesignKey, check_value, design_key

TOP_KEYS = ("base", "grid", "lhs")
LHS_KEYS = ("samples", "seed")
MAX_ROWS = 200_000
"""Most rows one SPEC may ask for: at about 1 s of CPU per design that is two days on two cores;
a grid product beyond it is almost always a typo (one list too long), and the row list itself
then stays below a few hundred MB."""


@dataclass(frozen=True)
class Spec:
    """A read SPEC: the base design (its TOML table and file), the swept keys and the rows."""

    path: Path
    base_path: Path
    base_data: dict
    mode: str  # "grid" or "lhs"
    keys: tuple[DesignKey, ...]
    rows: tuple[tuple[Any, ...], ...]
    samples: int | None = None
    seed: int | None = None

    @property
    def columns(self) -> tuple[str, ...]:
        return tuple(k.name for k in self.keys)

    def overrides(self, i: int) -> dict[str, Any]:
        return dict(zip(self.columns, self.rows[i]))


def _int(value, where: str, *, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise LeaffabError(f"{where}: expected an integer >= {minimum}, got {value!r}")
    return value


def read_spec(path: str | Path) -> Spec:
    """Read and check ``path``; every problem is one line naming the file and the key."""
    from leaffab.design.loader import load_design, parse_toml
    from leaffab.inputfiles import read_input

    p = Path(path)
    data = parse_toml(read_input(p, what="sweep specification"), where=str(p))
    for name in data:
        if name not in TOP_KEYS:
            raise LeaffabError(f"{p}: unknown key {name!r} (a SPEC has: base, [grid] or [lhs])")
    base = data.get("base")
    if not isinstance(base, str) or not base.strip():
        raise LeaffabError(f"{p}: base: expected the design file every row starts from (a path relative to SPEC)")
    base_path = Path(base) if Path(base).is_absolute() else p.parent / base
    load_design(base_path)  # a base that does not load fails here, naming its file
    base_data = parse_toml(read_input(base_path, what="design file"), where=str(base_path))
    has_grid, has_lhs = "grid" in data, "lhs" in data
    if has_grid == has_lhs:
        raise LeaffabError(f"{p}: give either [grid] (every combination) or [lhs] (a Latin hypercube)"
                           + (", not both" if has_grid else ""))
    if has_grid:
        keys, rows = _grid(data["grid"], f"{p}: [grid]")
        return Spec(p, base_path, base_data, "grid", keys, rows)
    keys, rows, samples, seed = _lhs(data["lhs"], f"{p}: [lhs]")
    return Spec(p, base_path, base_data, "lhs", keys, rows, samples, seed)


def _grid(table: Any, where: str):
    if not isinstance(table, dict):
        raise LeaffabError(f"{where}: expected a table of design keys and lists of values")
    if not table:
        raise LeaffabError(f"{where}: is empty: name at least one design key and its values")
    keys, axes = [], []
    for name, values in table.items():
        dkey = design_key(name, where=where)
        if not isinstance(values, list):
            raise LeaffabError(f"{where} {name!r}: expected a list of values, got {values!r}")
        if not values:
            raise LeaffabError(f"{where} {name!r}: the list of values is empty, so the grid has no row")
        checked = [check_value(dkey, v, where=where) for v in values]
        if len({repr(v) for v in checked}) != len(checked):
            raise LeaffabError(f"{where} {name!r}: lists a value twice: {values!r}")
        keys.append(dkey)
        axes.append(checked)
    count = math.prod(len(a) for a in axes)
    if count > MAX_ROWS:
        raise LeaffabError(f"{where}: {' x '.join(str(len(a)) for a in axes)} = {count} rows, more than the limit "
                           f"of {MAX_ROWS}")
    return tuple(keys), tuple(itertools.product(*axes))


def _lhs(table: Any, where: str):
    from leaffab.sweep.sampling import latin_hypercube

    if not isinstance(table, dict):
        raise LeaffabError(f"{where}: expected a table: samples, seed and design keys with [low, high]")
    if "samples" not in table:
        raise LeaffabError(f"{where}: missing 'samples' (how many designs to draw)")
    samples = _int(table["samples"], f"{where} samples", minimum=1)
    if samples > MAX_ROWS:
        raise LeaffabError(f"{where} samples: {samples} rows, more than the limit of {MAX_ROWS}")
    seed = _int(table.get("seed", 0), f"{where} seed", minimum=0)
    keys, bounds = [], []
    for name, value in table.items():
        if name in LHS_KEYS:
            continue
        dkey = design_key(name, where=where)
        if not dkey.numeric:
            raise LeaffabError(f"{where} {name!r}: a Latin hypercube draws numbers; this key is a {dkey.key.kind} "
                               "(list its values in a [grid] instead)")
        if not isinstance(value, list) or len(value) != 2:
            raise LeaffabError(f"{where} {name!r}: expected [low, high], got {value!r}")
        lo, hi = (check_value(dkey, v, where=where) for v in value)
        if not lo <= hi:
            raise LeaffabError(f"{where} {name!r}: low {lo:g} is above high {hi:g}")
        keys.append(dkey)
        bounds.append((lo, hi))
    if not keys:
        raise LeaffabError(f"{where}: names no design key to sample; add one as \"section.key\" = [low, high]")
    rows = latin_hypercube([k.key.kind for k in keys], bounds, samples=samples, seed=seed)
    return tuple(keys), rows, samples, seed
