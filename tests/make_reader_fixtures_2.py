"""Second set of test exports: one per pattern that machines not seen before write (docs/model.md §7),
each SYNTHETIC, from a forward model with a known kappa_per_width and rest angle.

Each writer's docstring says which machine's layout it mimics and which pattern it carries: the
table a reader must find (a specimen table or a key-value preamble first, a ``Sample N`` row between
the units and the numbers), units written after a comma or a space or in unusual spellings (gf, kgf,
lbf, ozf, in lb, min), names that need Unicode normalisation (half-width katakana), cycles that a
global range misses (growing amplitude, partial unloading, one-row glitches, end-of-test zero rows),
an unconnected channel, side-by-side specimens and a tensile test. The triangle-wave tests come from
``calibration/generate_example.py``; the other motions from :func:`forward`, numpy only, no leaffab
code. Run ``python tests/make_reader_fixtures_2.py OUT`` to write them all into a folder.
"""

from __future__ import annotations

import importlib.util
import io
import math
import sys
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("generate_example", ROOT / "calibration" / "generate_example.py")
gen = sys.modules.setdefault("generate_example", importlib.util.module_from_spec(_spec))
_spec.loader.exec_module(gen)

BASE = gen.Truth(n_cycles=4, points_per_cycle=200, tau_cycles=0.5, seed=41)
GF_N, KGF_N, LBF_N, OZF_N = 9.80665e-3, 9.80665, 4.4482216152605, 4.4482216152605 / 16
INLBF_NMM = LBF_N * 25.4


@dataclass(frozen=True)
class Fixture:
    path: Path
    kappa_per_width: float
    rest_deg: float
    cycles: int  # complete cycles the reader must count
    kwargs: dict  # calibrate_file arguments besides the fixture (width, flap, initial angle)
    mimics: str
    angle_moment: bool = False
    width_mm: float = 25.0
    flap_length_mm: float = 20.0
    initial_angle_deg: float = 100.0


def _f(values, digits, decimal="."):
    out = [f"{v:.{digits}f}" for v in values]
    return [s.replace(".", decimal) for s in out] if decimal != "." else out


def _lines(path: Path, lines: list[str], encoding: str = "utf-8", newline: str = "\r\n", tail: bytes = b"") -> Path:
    path.write_bytes((newline.join(lines) + newline).encode(encoding) + tail)
    return path


def _fx(path, t, cycles, mimics, **kw) -> Fixture:
    return Fixture(path, t.kappa_per_width_final, t.rest_final_deg, cycles, kw.pop("kwargs", {}), mimics, **kw)


def forward(d_mm: np.ndarray, *, kappa_per_width: float, rest_deg: float, width_mm: float = 25.0, a_mm: float = 20.0,
            rho0_deg: float = 100.0, noise_N: float = 0.004, seed: int = 0, rate_mm_per_s: float = 0.5) -> dict:
    """A settled crease in the rigid fixture of docs/model.md §7 driven along any path ``d_mm``:
    loading ``M = k (rest - rho)`` below the rest angle (0 above it), unloading 0.7 times the
    loading moment at the same angle (hysteresis), force ``F = 2 M / (a cos(rho/2))`` plus noise."""
    rng = np.random.default_rng(seed)
    k = kappa_per_width * width_mm
    rho = 2 * np.arcsin(math.sin(math.radians(rho0_deg) / 2) - d_mm / a_mm)
    m = k * np.clip(math.radians(rest_deg) - rho, 0.0, None)
    falling = np.concatenate(([False], np.diff(d_mm) < 0))
    m = np.where(falling, 0.7 * m, m)
    f = 2 * m / (a_mm * np.cos(rho / 2)) + rng.normal(0.0, noise_N, d_mm.size)
    t = np.concatenate(([0.0], np.cumsum(np.abs(np.diff(d_mm))))) / rate_mm_per_s
    return {"time_s": t, "extension_mm": d_mm + rng.normal(0.0, 0.0005, d_mm.size), "load_N": f}


def _ramp(a: float, b: float, n: int) -> np.ndarray:
    return np.linspace(a, b, n + 1)[1:]


# --- 1. the wrong table or header --------------------------------------------------------------------

def bluehill_xlsx_results_first(d: Path) -> Fixture:
    """Instron Bluehill .xlsx: a 'Results' sheet first, a two-specimen results table (specimen, width,
    maximum load, extension at maximum load), then the 'Raw Data' sheet. The reader must rank the
    raw data above the two-row table."""
    import openpyxl

    t = replace(BASE, kappa_per_width_final=0.71, rest_final_deg=72.5, seed=42)
    s = gen.simulate(t)
    wb = openpyxl.Workbook()
    res = wb.active
    res.title = "Results"
    res.append(["Specimen #", "Width (mm)", "Maximum Load (N)", "Extension at Maximum Load (mm)"])
    res.append([1, 25.0, 1.81, 7.99])
    res.append([2, 25.0, 1.77, 8.00])
    raw = wb.create_sheet("Raw Data")
    raw.append(["Time (s)", "Extension (mm)", "Load (N)", "Cycle Count"])
    for row in zip(s["time_s"], s["extension_mm"], s["load_N"], s["cycle"]):
        raw.append([float(v) for v in row[:3]] + [int(row[3])])
    buf = io.BytesIO()
    wb.save(buf)
    path = d / "bluehill_results.xlsx"
    path.write_bytes(buf.getvalue())
    return _fx(path, t, t.n_cycles, "Instron Bluehill .xlsx, results sheet before the raw data")


def bluehill_csv_specimen_table(d: Path) -> Fixture:
    """Instron Bluehill CSV: a specimen table (two specimens and their mean) as block 1, the raw data
    as block 2; block 1 has numbers in every row but no displacement-force curve."""
    t = replace(BASE, kappa_per_width_final=0.66, rest_final_deg=73.5, seed=43)
    s = gen.simulate(t)
    lines = ['"Results Table 1"', '"Specimen #","Width","Thickness","Maximum Load"', '"","(mm)","(mm)","(N)"',
             '"1","25.00","0.25","1.81"', '"2","25.00","0.25","1.77"', '"Mean","25.00","0.25","1.79"', "",
             '"Raw Data"', '"Time","Extension","Load"', '"(s)","(mm)","(N)"']
    lines += [",".join(r) for r in zip(_f(s["time_s"], 3), _f(s["extension_mm"], 4), _f(s["load_N"], 5))]
    return _fx(_lines(d / "bluehill_specimen_table.csv", lines), t, t.n_cycles,
               "Instron Bluehill CSV, specimen table then raw data")


def trapezium_sample_rows(d: Path) -> Fixture:
    """Shimadzu Trapezium CSV (Shift-JIS): names and units once at the top, then a ``Sample 1`` row just
    above the numbers and a ``Sample 2`` row above the second specimen's numbers; names in half-width
    katakana (ｽﾄﾛｰｸ, which only NFKC makes ストローク) and kgf. ``--specimen 2`` reads the second."""
    t1 = replace(BASE, kappa_per_width_final=0.62, rest_final_deg=74.0, seed=44)
    t2 = replace(BASE, kappa_per_width_final=0.78, rest_final_deg=70.0, seed=45)
    lines = ["ﾃｽﾄ名,折り目", "時間,ｽﾄﾛｰｸ,試験力", "sec,mm,kgf"]
    for k, t in enumerate((t1, t2)):
        s = gen.simulate(t)
        lines.append(f"Sample {k + 1}")
        lines += [",".join(r) for r in zip(_f(s["time_s"], 3), _f(s["extension_mm"], 4), _f(s["load_N"] / KGF_N, 7))]
    return _fx(_lines(d / "trapezium_samples.csv", lines, "cp932"), t2, t2.n_cycles,
               "Shimadzu Trapezium CSV, Sample N rows, half-width katakana, kgf", kwargs={"specimen": 2})


def mecmesin_preamble(d: Path) -> Fixture:
    """Mecmesin Emperor export: an ``Operator information`` key-value preamble whose limit rows hold two
    numbers each (a table of its own), ``End``, then ``Data acquisition`` with names, a units row
    (kgf, mm) and the data; names Load and Distance."""
    t = replace(BASE, kappa_per_width_final=0.69, rest_final_deg=71.0, seed=46)
    s = gen.simulate(t)
    lines = ["Operator information", "Operator,A. N. Other", "Lower limit,0,0", "Upper limit,5,10", "Speed,30,0",
             "Cycles,4,0", "End", "", "Data acquisition", "Time,Load,Distance", "s,kgf,mm"]
    lines += [",".join(r) for r in zip(_f(s["time_s"], 3), _f(s["load_N"] / KGF_N, 7), _f(s["extension_mm"], 4))]
    return _fx(_lines(d / "mecmesin_preamble.csv", lines), t, t.n_cycles,
               "Mecmesin Emperor CSV, key-value preamble with numbers, kgf")


def deben_nul_padding(d: Path) -> Fixture:
    """Deben Microtest .txt: tab-separated, units after a space in the names (``Elongation mm``, ``Force
    N``, ``Time s``), and 48 NUL bytes of padding after the last line (a fixed-size logger buffer)."""
    t = replace(BASE, kappa_per_width_final=0.73, rest_final_deg=72.0, seed=47)
    s = gen.simulate(t)
    lines = ["Deben Microtest", "Time s\tElongation mm\tForce N"]
    lines += ["\t".join(r) for r in zip(_f(s["time_s"], 3), _f(s["extension_mm"], 4), _f(s["load_N"], 5))]
    return _fx(_lines(d / "deben.txt", lines, tail=b"\x00" * 48), t, t.n_cycles,
               "Deben Microtest .txt, units after a space, 48 NUL padding bytes")


# --- 2. units -----------------------------------------------------------------------------------------

def mach1_comma_units(d: Path) -> Fixture:
    """Biomomentum Mach-1 .txt: tab-separated, the unit after a comma in each name (``Time, s``,
    ``Position (z), mm``, ``Fz, gf``: grams-force, 102 times the newtons), <INFO>/<DATA> markers."""
    t = replace(BASE, kappa_per_width_final=0.67, rest_final_deg=73.0, seed=48)
    s = gen.simulate(t)
    lines = ["<Mach-1 File>", "<INFO>", "Date:\t2025-01-01", "<END INFO>", "<DATA>", "Time, s\tPosition (z), mm\tFz, gf"]
    lines += ["\t".join(r) for r in zip(_f(s["time_s"], 3), _f(s["extension_mm"], 4), _f(s["load_N"] / GF_N, 4))]
    lines.append("<END DATA>")
    return _fx(_lines(d / "mach1.txt", lines), t, t.n_cycles, "Biomomentum Mach-1, units after a comma, gf")


def torsion_inlb(d: Path) -> Fixture:
    """A torsion frame's CSV: fold angle in degrees, torque in in·lb (inch-pound-force), time in
    minutes; no cycle column."""
    t = replace(BASE, kappa_per_width_final=0.74, rest_final_deg=71.5, seed=49)
    s = gen.simulate(t)
    lines = ["Time (min),Angle (deg),Torque (in·lb)"]
    lines += [",".join(r) for r in zip(_f(s["time_s"] / 60, 6), _f(np.degrees(s["angle_rad"]), 5),
                                         _f(s["moment_Nmm"] / INLBF_NMM, 8))]
    return _fx(_lines(d / "torsion.csv", lines), t, t.n_cycles, "torsion frame CSV, in·lb and minutes",
               angle_moment=True)


# --- 4. cycles ----------------------------------------------------------------------------------------

def mts793_growing_glitch(d: Path) -> Fixture:
    """MTS 793 German export: ``Zeit;Maschine;Kraft`` (Maschine: the machine's position) in s, mm, kN,
    ten cycles of growing amplitude (1.2 to 9 mm), a one-row glitch (the position reads 0 for a row)
    and five end-of-test rows of zeros; no cycle column."""
    amps = np.linspace(1.2, 9.0, 10)
    path = np.concatenate([np.concatenate((_ramp(0, a, 60), _ramp(a, 0, 60))) for a in amps])
    path = np.concatenate(([0.0], path))
    s = forward(path, kappa_per_width=0.72, rest_deg=71.0, seed=50)
    pos, load, time = 30.0 + s["extension_mm"], s["load_N"] / 1000, s["time_s"]
    pos[700] = 0.0  # a dropped sample
    lines = ["MTS 793 Station Manager", "Zeit;Maschine;Kraft", "s;mm;kN"]
    lines += [";".join(r) for r in zip(_f(time, 3, ","), _f(pos, 4, ","), _f(load, 8, ","))]
    lines += ["0;0;0"] * 5
    return Fixture(_lines(d / "mts793_growing.txt", lines, "cp1252"), 0.72, 71.0, 10, {},
                   "MTS 793 German, growing amplitude, a glitch, end-of-test zeros")


def partial_unloading(d: Path) -> Fixture:
    """An Instron-like CSV of a partial-unloading protocol: loaded to 9 mm, then unloaded only to 4.5 mm
    and reloaded, eight times, then unloaded fully; the load in ozf (ounce-force)."""
    seg = [_ramp(0, 9, 120)]
    for _ in range(8):
        seg += [_ramp(9, 4.5, 60), _ramp(4.5, 9, 60)]
    seg.append(_ramp(9, 0, 120))
    path = np.concatenate([[0.0]] + seg)
    s = forward(path, kappa_per_width=0.77, rest_deg=72.5, seed=51)
    lines = ['"Time","Extension","Load"', '"(s)","(mm)","(ozf)"']
    lines += [",".join(r) for r in zip(_f(s["time_s"], 3), _f(s["extension_mm"], 4), _f(s["load_N"] / OZF_N, 5))]
    return Fixture(_lines(d / "partial_unloading.csv", lines), 0.77, 72.5, 9, {},
                   "Instron CSV, partial unloading to half the peak, ozf")


def cycle_column_every_two(d: Path) -> Fixture:
    """A controller that counts one cycle per block of two (``Cycle Count`` 1, 1, 2, 2, ...: loaded to
    7.5 mm, back to 0.3 mm, loaded to 8 mm, back to 0): by that column a loading branch spans two real
    cycles; with ``--cycle-col none`` the reversals count the eight cycles."""
    path, count = [np.zeros(1)], [np.ones(1)]
    for block in range(4):
        part = np.concatenate((_ramp(0, 7.5, 100), _ramp(7.5, 0.3, 100), _ramp(0.3, 8, 100), _ramp(8, 0, 100)))
        path.append(part)
        count.append(np.full(part.size, block + 1.0))
    s = forward(np.concatenate(path), kappa_per_width=0.7, rest_deg=72.0, seed=52)
    lines = ["Time (s),Extension (mm),Load (N),Cycle Count"]
    lines += [",".join(r) for r in zip(_f(s["time_s"], 3), _f(s["extension_mm"], 4), _f(s["load_N"], 5),
                                         (str(int(c)) for c in np.concatenate(count)))]
    return Fixture(_lines(d / "every_two.csv", lines), 0.7, 72.0, 8, {"columns": {"cycle": "none"}},
                   "cycle counter that counts one cycle per block of two")


# --- 5. an unused channel -----------------------------------------------------------------------------

def mts_it_empty_angle(d: Path) -> Fixture:
    """MTS TestSuite in Italian: Tempo, Spostamento, Carico, Conteggio cicli, and an unconnected rotary
    channel ``Angolo`` in V filled with -1000000 (a force-displacement test)."""
    t = replace(BASE, kappa_per_width_final=0.63, rest_final_deg=74.5, seed=53)
    s = gen.simulate(t)
    lines = ['"Tempo","Spostamento","Carico","Angolo","Conteggio cicli"', '"s","mm","N","V",""']
    lines += [",".join(r) for r in zip(_f(s["time_s"], 3), _f(s["extension_mm"], 4), _f(s["load_N"], 5),
                                         ["-1000000"] * s["time_s"].size, (str(c) for c in s["cycle"]))]
    return _fx(_lines(d / "mts_it.csv", lines), t, t.n_cycles, "MTS TestSuite Italian, empty angle channel in V")


# --- 6. side-by-side specimens ------------------------------------------------------------------------

def catman_side_by_side(d: Path) -> Fixture:
    """HBM catman ASCII: two specimens side by side (``Probe 1``, ``Probe 2`` over their column groups),
    names (``Zeit``, ``Ch 1 Weg``, ``Ch 2 Kraft``) and units written once, over the first group; the
    second specimen's record is shorter (empty cells below). ``--specimen 2`` reads the second."""
    t1 = replace(BASE, kappa_per_width_final=0.6, rest_final_deg=75.0, seed=54)
    t2 = replace(BASE, kappa_per_width_final=0.8, rest_final_deg=70.5, seed=55, points_per_cycle=160)
    s1, s2 = gen.simulate(t1), gen.simulate(t2)
    lines = ["catman Datei", "Probe 1\t\t\tProbe 2\t\t", "Zeit\tCh 1 Weg\tCh 2 Kraft", "s\tmm\tN"]
    n1, n2 = s1["time_s"].size, s2["time_s"].size
    for i in range(n1):
        left = [f"{s1['time_s'][i]:.3f}", f"{s1['extension_mm'][i]:.4f}", f"{s1['load_N'][i]:.5f}"]
        right = ([f"{s2['time_s'][i]:.3f}", f"{s2['extension_mm'][i]:.4f}", f"{s2['load_N'][i]:.5f}"] if i < n2
                 else ["", "", ""])
        lines.append("\t".join(left + right).replace(".", ","))
    return _fx(_lines(d / "catman_side_by_side.txt", lines, "cp1252"), t2, t2.n_cycles,
               "HBM catman, two specimens side by side, names written once", kwargs={"specimen": 2})


# --- 7. a tensile test --------------------------------------------------------------------------------

def mecmesin_tensile(d: Path) -> Fixture:
    """Mecmesin tensile test (``Test type,Tension``): the crease is loaded as the extension grows, in lbf;
    the export ends with an end-of-test row of zeros."""
    t = replace(BASE, kappa_per_width_final=0.68, rest_final_deg=72.0, seed=56)
    s = gen.simulate(t)
    lines = ["Test type,Tension", "Time (s),Tensile extension (mm),Load (lbf)"]
    lines += [",".join(r) for r in zip(_f(s["time_s"], 3), _f(s["extension_mm"], 4), _f(s["load_N"] / LBF_N, 7))]
    lines.append("0,0,0")
    return _fx(_lines(d / "mecmesin_tensile.csv", lines), t, t.n_cycles, "Mecmesin tensile test, lbf, end-of-test row")


WRITERS = (bluehill_xlsx_results_first, bluehill_csv_specimen_table, trapezium_sample_rows, mecmesin_preamble,
           deben_nul_padding, mach1_comma_units, torsion_inlb, mts793_growing_glitch, partial_unloading,
           cycle_column_every_two, mts_it_empty_angle, catman_side_by_side, mecmesin_tensile)


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "reader-fixtures-2")
    out.mkdir(parents=True, exist_ok=True)
    for w in WRITERS:
        fx = w(out)
        print(f"{fx.path.name:28} {fx.mimics}: kappa_per_width {fx.kappa_per_width}, rest {fx.rest_deg} deg, "
              f"{fx.cycles} cycles")
