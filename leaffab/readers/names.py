"""The one table of column names: which column is displacement, force, time, cycle, angle, moment.

To teach leaffab a new machine or language, add its names here (lower case, as written after the unit
is removed). Names and entries are compared after Unicode NFKC normalisation and case folding, so
half-width katakana (``ｽﾄﾛｰｸ``) equal their full-width form (``ストローク``), full-width Latin letters
their ASCII form, and ``STRASSE`` equals ``Straße``. Per role, names are listed in order of preference: when two columns of a file match the
same role, the one whose name comes first wins; two columns with equally good names are reported as
ambiguous rather than resolved silently. Each name matches a column's whole name ("exact") or a run
of whole words in it; names in CJK scripts match anywhere in the name (those scripts have no spaces);
``SUFFIXES`` match the end of a German compound word (``Traversenweg``, ``Prüfkraft``).

Vendors' default channel names included: Instron Bluehill (Time, Extension, Load, Total Cycle Count,
Cycle Elapsed Time), Instron WaveMatrix (Axial Displacement, Axial Force, Rotary Displacement, Torque,
Total Cycles, Elapsed Cycles), ZwickRoell testXpert (Prüfzeit, Standardkraft, Standardweg), MTS
TestSuite/TestWorks (Running Time, Crosshead, Load, Axial Displacement, Cycle Count), MTS 793
(Zeit, Kraft, Weg, Zykluszahl), Shimadzu Trapezium (時間, 試験力, ストローク), CellScale UniVert
(Time, Size, Displacement, Force, Cycle with labels such as ``3-Stretch``), HBM catman (Zeit, Kraft, Weg,
channels such as ``Ch 1 Weg``), Biomomentum Mach-1 (Position (z), Fz), Mecmesin (Load, Distance),
MTS 793 German (Maschine: the machine's position), MTS TestSuite Italian (Conteggio cicli).
"""

from __future__ import annotations

import re
import unicodedata

# role -> names in order of preference (grouped by language only for the reader's benefit)
NAMES: dict[str, tuple[str, ...]] = {
    "time": (
        "time", "total time", "elapsed time", "test time", "running time", "step time", "cycle elapsed time",
        "zeit", "prüfzeit", "versuchszeit", "testzeit", "gesamtzeit", "messzeit",  # de
        "temps", "temps écoulé", "durée",  # fr
        "tiempo", "tiempo total",  # es
        "tempo", "tempo totale",  # it
        "czas", "czas całkowity", "czas testu",  # pl
        "时间", "试验时间",  # zh
        "時間", "経過時間", "試験時間",  # ja
    ),
    "moment": (
        "moment", "torque", "crease moment", "bending moment",
        "drehmoment", "biegemoment", "torsionsmoment",  # de
        "couple",  # fr
        "par", "par torsor", "momento",  # es, it
        "coppia",  # it
        "moment obrotowy", "moment skręcający",  # pl
        "扭矩", "力矩", "转矩",  # zh
        "トルク", "モーメント",  # ja
    ),
    "cycle": (
        "total cycle count", "cycle count", "total cycles", "cycle", "cycles", "elapsed cycles", "cycle number",
        "segment count",
        "zykluszahl", "zyklenzahl", "zyklus", "zyklen", "zyklusnummer", "schwingspiele", "schwingspiel",
        "segmentzähler",  # de
        "nombre de cycles", "numéro de cycle",  # fr
        "ciclo", "ciclos", "número de ciclo",  # es
        "cicli", "numero di cicli", "conteggio cicli", "conteggio dei cicli",  # it
        "liczba cykli", "numer cyklu", "cykl", "cykle", "cykli",  # pl
        "循环计数", "循环次数", "循环",  # zh
        "サイクル数", "繰返し数", "繰り返し数", "サイクル",  # ja
    ),
    "angle": (
        "fold angle", "angle", "rotary displacement", "rotary position", "rotary angle", "rotation",
        "angular displacement", "torsion angle",
        "winkel", "drehwinkel", "verdrehwinkel", "torsionswinkel", "faltwinkel",  # de
        "angle de rotation",  # fr
        "ángulo", "angulo", "rotación", "giro",  # es
        "angolo", "rotazione",  # it
        "kąt", "kąt obrotu", "obrót",  # pl
        "角度", "转角", "扭转角", "角位移",  # zh
        "回転角", "ねじれ角",  # ja
    ),
    "force": (
        "load", "force", "axial force", "standard force", "compressive load", "load cell", "fz", "normal force",
        "kraft", "standardkraft", "prüfkraft", "axialkraft", "last", "belastung",  # de
        "charge", "effort",  # fr
        "fuerza", "carga",  # es
        "forza", "carico",  # it
        "siła", "obciążenie",  # pl
        "载荷", "荷载", "试验力", "负荷", "负载", "力",  # zh
        "荷重", "試験力",  # ja
    ),
    "displacement": (
        "extension", "displacement", "axial displacement", "crosshead", "crosshead displacement", "stroke",
        "deflection", "compressive extension", "compression", "travel", "position", "axial position", "size",
        "elongation", "distance", "z position", "machine position",
        "weg", "standardweg", "traversenweg", "kolbenweg", "maschinenweg", "verschiebung", "traverse", "maschine",  # de
        "déplacement", "deplacement", "course", "allongement",  # fr
        "desplazamiento", "posición", "extensión", "carrera",  # es
        "spostamento", "posizione", "corsa", "allungamento",  # it
        "przemieszczenie", "wydłużenie", "przesunięcie", "pozycja", "droga",  # pl
        "位移", "横梁位移", "行程", "伸长", "变形",  # zh
        "変位", "ストローク", "伸び", "位置",  # ja
    ),
}

# German compounds: a word ending in one of these (and longer than it) names the role
SUFFIXES: dict[str, tuple[str, ...]] = {
    "time": ("zeit",), "moment": ("moment",), "cycle": ("zyklus", "zyklen"), "angle": ("winkel",),
    "force": ("kraft",), "displacement": ("weg",),
}

# When a column matches several roles equally well, the first role here wins ("Cycle Elapsed Time"
# is a time, "Rotary Displacement" an angle, "Compression Load" a force).
ROLE_ORDER = ("time", "moment", "cycle", "angle", "force", "displacement")

_CJK = re.compile(r"[\u3040-\u30ff\u3400-\u9fff\uf900-\ufaff]")


def normalise_name(name: str) -> str:
    """Case-folded words of a column name in NFKC form, without bracketed parts:
    ``"Total Cycle Count(Rotary Waveform)"`` -> ``"total cycle count"``, ``"ｽﾄﾛｰｸ"`` -> ``"ストローク"``."""
    plain = re.sub(r"[(\[][^()\[\]]*[)\]]", " ", unicodedata.normalize("NFKC", name))
    return " ".join(re.findall(r"\w+", plain.casefold().replace("_", " ")))


def _normalised_table() -> dict[str, tuple[str, ...]]:
    return {role: tuple(dict.fromkeys(normalise_name(e) for e in entries)) for role, entries in NAMES.items()}


_TABLE = _normalised_table()


def _match_kind(norm: str, entry: str) -> int | None:
    """0 exact, 1 words (or CJK substring), 2 German compound suffix; None when no match."""
    if norm == entry:
        return 0
    if _CJK.search(entry):
        return 1 if entry in norm else None
    if f" {entry} " in f" {norm} ":
        return 1
    return None


def match(name: str) -> tuple[str, tuple[int, int]] | None:
    """The role a column name names and how well: ``(role, (kind, preference))``, lower is better."""
    norm = normalise_name(name)
    if not norm:
        return None
    best: tuple[tuple[int, int, int], str] | None = None
    for order, role in enumerate(ROLE_ORDER):
        for pref, entry in enumerate(_TABLE[role]):
            kind = _match_kind(norm, entry)
            if kind is not None:
                key = (kind, order, pref)
                if best is None or key < best[0]:
                    best = (key, role)
        for suffix in SUFFIXES[role]:
            if any(w.endswith(suffix) and len(w) > len(suffix) for w in norm.split()):
                key = (2, order, 0)
                if best is None or key < best[0]:
                    best = (key, role)
    if best is None:
        return None
    (kind, _order, pref), role = best
    return role, (kind, pref)
