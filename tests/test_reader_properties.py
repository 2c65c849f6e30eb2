"""Properties of the reader over layouts it was not tuned to: any name of the name table, in any
delimiter, decimal mark, unit style and encoding, above metadata lines, is read back as its role with
its values scaled to leaffab's units."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from leaffab.readers import read_data
from leaffab.readers.names import NAMES

UNITS = {"displacement": [("mm", 1.0), ("m", 1e3), ("in", 25.4)], "force": [("N", 1.0), ("kN", 1e3)],
         "time": [("s", 1.0), ("ms", 1e-3)], "angle": [("deg", np.pi / 180), ("rad", 1.0)],
         "moment": [("N mm", 1.0), ("N m", 1e3)], "cycle": [("", 1.0)]}


@st.composite
def layouts(draw):
    roles = draw(st.lists(st.sampled_from(sorted(UNITS)), min_size=2, max_size=6, unique=True))
    names = {r: draw(st.sampled_from(NAMES[r])) for r in roles}
    units = {r: draw(st.sampled_from(UNITS[r])) for r in roles}
    delim, dec = draw(st.sampled_from([(",", "."), (";", ","), (";", "."), ("\t", "."), ("\t", ",")]))
    style = draw(st.sampled_from(["brackets", "row", "square"]))
    encoding = draw(st.sampled_from(["utf-8", "utf-8-sig", "utf-16", "cp1250", "cp1252", "gbk", "shift_jis"]))
    preamble = draw(st.lists(st.sampled_from(["Test report", "Operator: A. N. Other", "Speed" + delim + "5" + delim + "mm/min",
                                               ""]), max_size=3))
    order = draw(st.permutations(roles))
    seed = draw(st.integers(0, 2**16))
    return names, units, delim, dec, style, encoding, preamble, order, seed


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(layouts())
def test_any_name_of_the_table_in_any_dialect_reads_back_as_its_role(layout):
    names, units, delim, dec, style, encoding, preamble, order, seed = layout
    rng = np.random.default_rng(seed)
    values = {r: rng.uniform(-50, 50, 40) for r in order}
    if style == "row":
        header = [names[r] for r in order]
        lines = preamble + [delim.join(header), delim.join(units[r][0] for r in order)]
    else:
        o, c = ("(", ")") if style == "brackets" else ("[", "]")
        lines = preamble + [delim.join(f"{names[r]} {o}{units[r][0]}{c}" if units[r][0] else names[r] for r in order)]
    for i in range(40):
        lines.append(delim.join(f"{values[r][i]:.4f}".replace(".", dec) for r in order))
    text = "\n".join(lines) + "\n"
    try:
        raw = text.encode(encoding)
    except UnicodeEncodeError:
        raw = text.encode("utf-8")
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "t.csv"
        path.write_bytes(raw)
        reading = read_data(path)
    for r in order:
        assert r in reading.roles, (names, reading.column_list())
        assert reading.roles[r].name.strip().lower() == names[r].lower() or style == "row"
        got = reading.values(r)
        assert got == pytest.approx(np.round(values[r], 4) * units[r][1], rel=1e-9, abs=1e-9)
