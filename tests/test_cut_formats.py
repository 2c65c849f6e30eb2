"""`leaffab cut --format pdf,lbrn2 --dxf-version R12`: laser files for the programs
labs use, each read back by an independent reader (pypdf for PDF, xml.etree against the LightBurn
project structure, ezdxf for R12) and compared with the R2010 DXF of the same layer."""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET

import ezdxf
import numpy as np
import pytest
from pypdf import PdfReader
from pypdf.generic import ContentStream

from _cut_readback import cut_folder, read_dxf
from leaffab.resources import template_path

LAYERS = ["paper_bottom", "vhb", "nylon", "adta", "paper_top", "pet"]
PT_MM = 25.4 / 72
PAGE_MARGIN_MM = 5.0
COLOURS = {"CUT": (1, 0, 0), "FRAME": (0, 0, 1), "ENGRAVE": (0, 0, 0), "LINER": (0, 1, 0), "KISS": (1, 128 / 255, 0)}


@pytest.fixture(scope="module")
def new(tmp_path_factory):
    return cut_folder(tmp_path_factory, template_path("paper-prototype"), "--format", "pdf,lbrn2,dxf",
                      "--dxf-version", "R12")


@pytest.fixture(scope="module")
def ref(prototype_cut_folder):
    return prototype_cut_folder  # read only: one cut of the prototype for the session


@pytest.fixture(scope="module")
def manifest(ref):
    return json.loads((ref / "manifest.json").read_text())


def _square_side(points):
    """Side of an axis-aligned square given as 4 or 5 (closed) points, else None."""
    pts = list(dict.fromkeys((round(x, 6), round(y, 6)) for x, y in points))
    if len(pts) != 4:
        return None
    xs, ys = sorted({p[0] for p in pts}), sorted({p[1] for p in pts})
    if len(xs) != 2 or len(ys) != 2:
        return None
    w, h = xs[1] - xs[0], ys[1] - ys[0]
    return w if abs(w - h) < 1e-6 else None


def _dxf_bounds(layer_entities):
    xs = [x for p in layer_entities for x in p[0::2]]
    ys = [y for p in layer_entities for y in p[1::2]]
    return min(xs), min(ys), max(xs), max(ys)


# ---------------------------------------------------------------- PDF


def _pdf_paths(path):
    """(stroke RGB, line width pt, [points]) of every stroked subpath of the one page, plus the
    operators seen."""
    reader = PdfReader(path, strict=True)  # a broken xref or object table fails here
    assert len(reader.pages) == 1
    page = reader.pages[0]
    ops = ContentStream(page.get_contents(), reader).operations
    rgb, width, cur, subpaths, out, seen = None, None, [], [], [], set()
    for operands, op in ops:
        seen.add(op)
        if op == b"RG":
            rgb = tuple(float(v) for v in operands)
        elif op == b"G":
            rgb = (float(operands[0]),) * 3
        elif op == b"w":
            width = float(operands[0])
        elif op == b"m":
            cur = [(float(operands[0]), float(operands[1]))]
            subpaths.append(cur)
        elif op == b"l":
            cur.append((float(operands[0]), float(operands[1])))
        elif op == b"c":
            cur.append((float(operands[4]), float(operands[5])))
        elif op in (b"S", b"s"):
            out.extend((rgb, width, sp) for sp in subpaths)
            subpaths = []
        elif op in (b"f", b"F", b"B", b"b", b"n"):
            subpaths = []
    return reader, page, out, seen


@pytest.mark.parametrize("layer", LAYERS)
def test_pdf_is_one_vector_page_at_true_scale_with_hairlines_in_layer_colours(new, ref, manifest, layer):
    reader, page, paths, ops = _pdf_paths(new / f"{layer}.pdf")
    # page = the drawing's extent (the frame plus half a kerf on every side) and a 5 mm margin round it, so
    # the frame line is not on the page edge
    x0, y0, x1, y1 = manifest["frame_mm"]
    k = manifest["kerf_mm"]
    m = PAGE_MARGIN_MM
    box = [float(v) for v in page.mediabox]
    assert box[0] == 0 and box[1] == 0
    assert box[2] * PT_MM == pytest.approx(x1 - x0 + k + 2 * m, abs=1e-3)
    assert box[3] * PT_MM == pytest.approx(y1 - y0 + k + 2 * m, abs=1e-3)
    stroked = [(x * PT_MM, y * PT_MM) for _, _, sp in paths for x, y in sp]
    assert min(min(x, y) for x, y in stroked) == pytest.approx(m, abs=1e-3)  # the frame, a margin in
    assert max(x for x, _ in stroked) == pytest.approx(box[2] * PT_MM - m, abs=1e-3)
    assert b"cm" not in ops and b"Tj" not in ops and b"TJ" not in ops and b"Do" not in ops  # no scaling, text, images
    assert all(w == pytest.approx(0.025 / PT_MM, rel=1e-6) for _, w, _ in paths)  # 0.025 mm hairlines
    _, polys, lines, circles, _ = read_dxf(ref / f"{layer}.dxf")
    # one colour per DXF layer that has entities: the layer's true colour in the R2010 DXF
    doc = ezdxf.readfile(ref / f"{layer}.dxf")
    used = {e.dxf.layer for e in doc.modelspace()}
    want = {tuple(c / 255 for c in ly.rgb) for ly in doc.layers if ly.dxf.name in used}
    def rounded(rgb):
        return tuple(round(c, 3) for c in rgb)

    assert {rounded(rgb) for rgb, _, _ in paths} == {rounded(rgb) for rgb in want}
    main = "KISS" if layer in ("vhb", "adta") else "CUT"  # the adhesives are kiss cut
    assert rounded(COLOURS[main]) in {rounded(rgb) for rgb in want} and COLOURS["ENGRAVE"] in want
    # every polyline and line of the main layer of the DXF is one subpath of its colour
    red = [sp for rgb, _, sp in paths if all(abs(a - b) < 2e-3 for a, b in zip(rgb, COLOURS[main]))]
    assert len(red) == len(polys[main]) + sum(1 for name, _ in lines if name == main)
    # with every vertex (no path simplification): a closed subpath repeats its first point
    counts = sorted(len(sp) - (len(sp) > 2 and sp[0] == sp[-1]) for sp in red)
    want_counts = sorted([len(p.exterior.coords) - 1 for p in polys[main]] +
                         [len(ln.coords) for name, ln in lines if name == main])
    assert counts == want_counts
    # and they sit where the DXF has them, shifted so the page starts a margin before the drawing's corner
    ox, oy = x0 - k / 2 - m, y0 - k / 2 - m
    dxf_cut = [c for p in polys[main] for c in p.bounds] or [c for name, ln in lines if name == main for c in ln.bounds]
    pdf_x = [x * PT_MM + ox for sp in red for x, _ in sp]
    pdf_y = [y * PT_MM + oy for sp in red for _, y in sp]
    assert min(pdf_x) == pytest.approx(min(dxf_cut[0::4]), abs=1e-4)
    assert max(pdf_y) == pytest.approx(max(dxf_cut[3::4]), abs=1e-4)
    sides = [_square_side([(x * PT_MM, y * PT_MM) for x, y in sp]) for rgb, _, sp in paths if rgb == COLOURS["ENGRAVE"]]
    assert [s for s in sides if s is not None] == [pytest.approx(10.0, abs=1e-5)]
    assert "/CreationDate" not in reader.metadata and "/ModDate" not in reader.metadata


def _longest_runs(mask: np.ndarray) -> np.ndarray:
    """Longest run of True along axis 0 of a 2-D mask, per column."""
    best = np.zeros(mask.shape[1], dtype=int)
    run = np.zeros(mask.shape[1], dtype=int)
    for row in mask:
        run = np.where(row, run + 1, 0)
        best = np.maximum(best, run)
    return best


@pytest.mark.parametrize("layer", ["pet", "adta"])
def test_pdf_rendered_by_poppler_shows_the_scale_square_10_mm_wide(new, tmp_path, layer):
    from PIL import Image

    exe = shutil.which("pdftoppm")
    if exe is None:
        pytest.skip("pdftoppm (Debian poppler-utils, installed by .ci/run) is missing; the pypdf test above "
                    "still checks the page geometry")
    px_per_mm = 5  # 127 dpi
    subprocess.run([exe, "-r", "127", "-aa", "no", "-aaVector", "no", "-png", "-singlefile", str(new / f"{layer}.pdf"),
                    str(tmp_path / "page")], check=True)
    rgb = np.asarray(Image.open(tmp_path / "page.png").convert("RGB")).astype(int)
    black = rgb.max(axis=2) < 80
    # the square's sides are the only black strokes longer than a glyph (3.5 mm = 17 px)
    cols = np.flatnonzero(_longest_runs(black) >= 40)
    rows = np.flatnonzero(_longest_runs(black.T) >= 40)
    assert len(cols) == 2 and len(rows) == 2, (cols, rows)
    assert (cols[1] - cols[0]) / px_per_mm == pytest.approx(10.0, abs=0.25)
    assert (rows[1] - rows[0]) / px_per_mm == pytest.approx(10.0, abs=0.25)
    red = (rgb[..., 0] > 180) & (rgb[..., 1] < 80) & (rgb[..., 2] < 80)
    orange = (rgb[..., 0] > 180) & (abs(rgb[..., 1] - 128) < 40) & (rgb[..., 2] < 80)
    assert (orange if layer == "adta" else red).any()  # the cut layer is drawn, red CUT or orange KISS
    # the whole sheet frame is on the page, a margin in from its edges: a full-length blue line near each edge
    blue = (rgb[..., 2] > 180) & (rgb[..., 0] < 80) & (rgb[..., 1] < 80)
    h, w = blue.shape
    margin_px = int(PAGE_MARGIN_MM * px_per_mm)
    full_rows = np.flatnonzero(blue.sum(axis=1) > 0.9 * (w - 2 * margin_px))
    full_cols = np.flatnonzero(blue.sum(axis=0) > 0.9 * (h - 2 * margin_px))
    assert full_rows.min() >= margin_px - 2 and full_rows.max() <= h - margin_px + 1, full_rows
    assert full_cols.min() >= margin_px - 2 and full_cols.max() <= w - margin_px + 1, full_cols
    assert len(full_rows) >= 2 and len(full_cols) >= 2


def test_pdf_and_lbrn2_and_r12_reruns_are_byte_identical(new, tmp_path_factory):
    again = cut_folder(tmp_path_factory, template_path("paper-prototype"), "--format", "pdf,lbrn2,dxf",
                       "--dxf-version", "R12")
    for layer in LAYERS:
        for ext in ("pdf", "lbrn2", "dxf"):
            assert (new / f"{layer}.{ext}").read_bytes() == (again / f"{layer}.{ext}").read_bytes(), (layer, ext)
    assert b"CreationDate" not in (new / "pet.pdf").read_bytes()


# ---------------------------------------------------------------- LightBurn


def _verts(text):
    return [(float(x), float(y)) for x, y in re.findall(r"V(-?[\d.e+-]+) (-?[\d.e+-]+)(?:c0x1c1x1)?", text)]


@pytest.mark.parametrize("layer", LAYERS)
def test_lbrn2_is_a_lightburn_project_with_one_cut_setting_per_dxf_layer_in_cut_order(new, ref, layer):
    root = ET.parse(new / f"{layer}.lbrn2").getroot()
    assert root.tag == "LightBurnProject" and root.get("FormatVersion") == "1"
    settings = root.findall("CutSetting")
    assert all(cs.get("type") == "Cut" for cs in settings)
    names = [cs.find("name").get("Value") for cs in settings]
    index = {cs.find("name").get("Value"): int(cs.find("index").get("Value")) for cs in settings}
    priority = [int(cs.find("priority").get("Value")) for cs in settings]
    doc = ezdxf.readfile(ref / f"{layer}.dxf")
    dxf_layers = [ly.dxf.name for ly in doc.layers if ly.dxf.name not in ("0", "Defpoints")]
    assert names == dxf_layers and priority == sorted(priority) and len(set(index.values())) == len(names)
    # LightBurn palette: 00 black, 01 blue, 02 red, 03 green, 04 yellow, 05 orange, 06 cyan, as the DXF layers' colours
    palette = {"CUT": 2, "FRAME": 1, "ENGRAVE": 0, "LINER": 3, "KISS": 5, "TEST": 6, "WINDOW": 4}
    assert {k: index[k] for k in names if k in palette} == {k: palette[k] for k in names if k in palette}
    by_index: dict[int, list] = {}
    for shape in root.findall("Shape"):
        by_index.setdefault(int(shape.get("CutIndex")), []).append(shape)
        if shape.get("Type") == "Path":
            verts = _verts(shape.find("VertList").text)
            prims = re.findall(r"L(\d+) (\d+)", shape.find("PrimList").text)
            assert prims and all(int(a) < len(verts) and int(b) < len(verts) for a, b in prims)
            assert shape.find("XForm").text == "1 0 0 1 0 0"
        else:
            assert shape.get("Type") == "Ellipse"
    assert set(by_index) <= set(index.values())
    ids = [s.get("VertID") for s in root.findall("Shape") if s.get("Type") == "Path"]
    assert len(ids) == len(set(ids))
    _, polys, lines, circles, _ = read_dxf(ref / f"{layer}.dxf")
    for main in ("CUT", "KISS", "LINER", "TEST"):
        if main in index:
            n_cut = len(polys[main]) + sum(1 for name, _ in lines if name == main)
            assert len(by_index[index[main]]) == n_cut, main
    # the pin holes are on their own REGISTRATION layer, not on FRAME with the sheet outline
    holes = [s for s in by_index[index["REGISTRATION"]] if s.get("Type") == "Ellipse"]
    assert not [s for s in by_index.get(index["FRAME"], []) if s.get("Type") == "Ellipse"]
    assert len(holes) == 3 and [name for name, _, _ in circles] == ["REGISTRATION"] * 3
    assert sorted(float(s.get("Rx")) for s in holes) == pytest.approx(sorted(r for _, _, r in circles), abs=1e-6)
    sides = [_square_side(_verts(s.find("VertList").text)) for s in by_index[index["ENGRAVE"]]
             if s.get("Type") == "Path"]
    assert [s for s in sides if s is not None] == [pytest.approx(10.0, abs=1e-5)]


# ---------------------------------------------------------------- DXF R12


@pytest.mark.parametrize("layer", LAYERS)
def test_r12_dxf_has_no_text_and_the_same_geometry_as_r2010(new, ref, layer):
    doc = ezdxf.readfile(new / f"{layer}.dxf")
    assert doc.dxfversion == "AC1009" and doc.header["$ACADVER"] == "AC1009"
    auditor = doc.audit()
    assert not auditor.has_errors, [str(e.message) for e in auditor.errors]
    msp = doc.modelspace()
    types = {e.dxftype() for e in msp}
    assert not types & {"TEXT", "MTEXT", "ATTRIB", "INSERT", "LWPOLYLINE"}
    by_layer: dict[str, list] = {}
    open_paths: dict[str, list] = {}
    for e in msp:
        if e.dxftype() == "POLYLINE":
            pts = [(v.dxf.location.x, v.dxf.location.y) for v in e.vertices]
            (by_layer if e.is_closed else open_paths).setdefault(e.dxf.layer, []).append(pts)
    _, polys, lines, circles, texts = read_dxf(ref / f"{layer}.dxf")
    main = "KISS" if layer in ("vhb", "adta") else "CUT"
    assert len(by_layer.get(main, [])) == len(polys[main])
    area_r12 = sum(abs(_shoelace(p)) for p in by_layer.get(main, []))
    assert area_r12 == pytest.approx(sum(p.area for p in polys[main]), rel=1e-9)
    # open paths (band-end cuts, the liner film's band edges) keep their vertices and length
    r2010_open = sorted(round(ln.length, 6) for name, ln in lines if name == main and len(ln.coords) > 2)
    r12_open = sorted(round(sum(math.dist(a, b) for a, b in zip(p, p[1:])), 6) for p in open_paths.get(main, []))
    assert r12_open == r2010_open
    assert sum(1 for e in msp if e.dxftype() == "CIRCLE") == len(circles)
    sides = [_square_side(p) for p in by_layer["ENGRAVE"]]
    assert [s for s in sides if s is not None] == [pytest.approx(10.0, abs=1e-6)]
    # the labels became engraved outlines: many glyph contours, none where R2010 had TEXT alone
    glyphs = [p for p, s in zip(by_layer["ENGRAVE"], sides) if s is None]
    label = [t for name, t in texts if name == "ENGRAVE"]
    assert label and len(glyphs) >= sum(len(t.replace(" ", "")) for t in label) // 2
    assert doc.layers.get(main).dxf.color == (30 if main == "KISS" else 1) and doc.layers.get("FRAME").dxf.color == 5


def _shoelace(pts):
    return 0.5 * sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1]))


# ---------------------------------------------------------------- CLI


def test_unknown_format_names_every_accepted_one(tmp_path, run_cli):
    code, _, err = run_cli("cut", template_path("paper-prototype"), "-o", tmp_path / "o", "--format", "pdf,eps")
    assert code == 2 and err.count("\n") == 1 and all(f in err for f in ("dxf", "svg", "pdf", "lbrn2"))
    assert not (tmp_path / "o").exists()


def test_build_format_writes_the_chosen_formats_instead_of_dxf_and_svg(tmp_path, run_cli):
    # (without --format, build writes exactly dxf and svg: test_report_build checks its whole file set)
    code, _, err = run_cli("build", template_path("paper-prototype"), "-o", tmp_path / "b", "--format", "pdf,lbrn2",
                           "--fold-to", "full")
    assert code == 0, err
    names = {p.name for p in (tmp_path / "b").iterdir()}
    assert {f"{n}.{e}" for n in LAYERS for e in ("pdf", "lbrn2")} <= names
    assert not any(n.endswith(".dxf") for n in names)
    assert not {f"{n}.svg" for n in LAYERS} & names and "pattern.svg" in names
    assert json.loads((tmp_path / "b" / "pattern.fold").read_text())["leaffab:fold_to"]["state"] == "full"
    manifest = json.loads((tmp_path / "b" / "manifest.json").read_text())
    assert manifest["layers"][0]["files"] == [f"{LAYERS[0]}.pdf", f"{LAYERS[0]}.lbrn2"]
