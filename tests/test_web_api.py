"""`leaffab serve`'s endpoints through Starlette's TestClient: the schema the form is
built from, views, field errors, downloads, uploads, limits and isolation."""

from __future__ import annotations

import copy
import importlib.resources
import io
import json
import subprocess
import sys
import zipfile
from concurrent.futures import ThreadPoolExecutor

import pytest

pytest.importorskip("starlette")
pytest.importorskip("httpx")

import warnings  # noqa: E402

with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # Starlette suggests httpx2; httpx still works
    from starlette.testclient import TestClient  # noqa: E402

from leaffab.design import design_from_dict, load_design  # noqa: E402
from leaffab.design.schema import REQUIRED, SECTIONS, SECTIONS_BY_NAME  # noqa: E402
from leaffab.resources import bundled_dir, template_path  # noqa: E402
from leaffab.web.app import create_app  # noqa: E402
from leaffab.web.fielderrors import field_error  # noqa: E402
from leaffab.web.store import safe_name  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(), base_url="http://127.0.0.1") as c:
        yield c


@pytest.fixture(scope="module")
def initial(client):
    return client.get("/api/initial").json()


def without_calibration(doc: dict) -> dict:
    doc = copy.deepcopy(doc)
    doc["design"].pop("calibration", None)
    doc["data_id"] = None
    return doc


def test_schema_endpoint_lists_every_design_key_with_unit_default_and_range(client):
    # the form edits every section but [[laser]] (the page has a row editor for [[layers]] only; a
    # design keeps its own laser settings, and the LightBurn files take the defaults otherwise)
    got = client.get("/api/schema").json()["sections"]
    form = [s for s in SECTIONS if s.web]
    assert [s.name for s in SECTIONS if not s.web] == ["laser"]
    assert [s["name"] for s in got] == [s.name for s in form]
    for s, g in zip(form, got):
        assert [k["name"] for k in g["keys"]] == [k.name for k in s.keys]
        for k, gk in zip(s.keys, g["keys"]):
            assert gk["unit"] == k.unit and gk["minimum"] == k.minimum and gk["maximum"] == k.maximum
            assert gk["required"] == (k.default is REQUIRED)
            if k.default is not REQUIRED and k.default is not None:
                assert gk["default"] == (list(k.default) if isinstance(k.default, tuple) else k.default)


def test_initial_design_is_the_prototype_with_its_bundled_test_data(initial):
    d = initial["design"]
    assert d["pattern"] == {"n_cell": 5, "L1_mm": 70.0, "L2_mm": 30.0, "outer_length_mm": 70.0}
    assert d["calibration"]["data"] == "pet-crease-cyclic-100.csv" == initial["data_name"]
    assert initial["data_id"]


@pytest.mark.parametrize("n", [3, 5, 8])
def test_views_count_five_creases_per_cell(client, initial, n):
    # Each cell has an inner and an outer main crease, two sub creases and one boundary crease.
    doc = without_calibration(initial)
    doc["design"]["pattern"]["n_cell"] = n
    r = client.post("/api/views", json=doc)
    assert r.status_code == 200
    v = r.json()
    assert v["pattern"]["creases"] == 5 * n
    svg = v["pattern"]["svg"]
    assert svg.count("<line") == 5 * n + v["pattern"]["border"]
    folded = client.post("/api/folded", json=doc).json()
    assert len(folded["faces"]) == 4 * n and len(folded["frames"][0]) == 1 + 7 * n


def test_views_give_the_prototype_trigger_height_of_predict(client, initial):
    from leaffab.prediction.calibrated import load_calibration
    from leaffab.prediction.threshold import predict

    design = load_design(template_path("paper-prototype"))
    expected = predict(design, load_calibration(design.calibration.data, design)).threshold_height_m
    v = client.post("/api/views", json=initial).json()
    assert v["prediction"]["threshold_height_m"] == pytest.approx(expected, rel=1e-12)
    assert v["landscape"]["bistable"] and len(v["landscape"]["psi_deg"]) == len(v["landscape"]["energy_J"])


@pytest.mark.parametrize(
    "section, key, value, endpoint",
    [("pattern", "n_cell", 2, "/api/views"), ("pattern", "L1_mm", -1, "/api/views"),
     ("ball", "mass_g", "heavy", "/api/views"), ("fabrication", "kerf_mm", 3.0, "/api/layers")],
)
def test_a_refused_value_is_reported_at_its_field(client, initial, section, key, value, endpoint):
    doc = without_calibration(initial)
    doc["design"][section][key] = value
    r = client.post(endpoint, json=doc)
    assert r.status_code == 200 and "errors" in r.json()
    (err,) = r.json()["errors"]
    assert (err["section"], err["key"]) == (section, key)
    assert key in err["message"]


def test_a_layer_error_names_its_row(client, initial):
    doc = without_calibration(initial)
    doc["design"]["layers"][2]["thickness_mm"] = 0
    (err,) = client.post("/api/views", json=doc).json()["errors"]
    assert (err["section"], err["index"], err["key"]) == ("layers", 2, "thickness_mm")


def test_a_path_from_the_page_is_never_opened(client, initial, tmp_path):
    secret = tmp_path / "secret.csv"
    secret.write_text("angle_deg,moment_Nmm\n1,2\n")
    doc = copy.deepcopy(initial)
    doc["design"]["calibration"]["data"] = str(secret)
    (err,) = client.post("/api/views", json=doc).json()["errors"]
    assert (err["section"], err["key"]) == ("calibration", "data") and "upload" in err["message"]
    doc["data_id"] = "0" * 64
    doc["design"]["calibration"]["data"] = "pet-crease-cyclic-100.csv"
    (err,) = client.post("/api/views", json=doc).json()["errors"]
    assert err["key"] == "data"


def test_uploaded_test_data_calibrate_the_design(client, initial):
    csv = (bundled_dir("calibration") / "pet-crease-cyclic-100.csv").read_bytes()
    up = client.post("/api/upload/data?name=..%2F..%2Fmy%20test.csv", content=csv).json()
    assert up["data_name"] == "my_test.csv"
    doc = copy.deepcopy(initial)
    doc["data_id"], doc["design"]["calibration"]["data"] = up["data_id"], up["data_name"]
    v = client.post("/api/views", json=doc).json()
    assert v["calibration"]["kappa_per_width"]["value"] == pytest.approx(0.76, abs=0.01)
    assert v["calibration"]["source"]["file"] == "my_test.csv"


def test_uploaded_garbage_data_is_an_error_at_the_data_field(client, initial):
    up = client.post("/api/upload/data?name=x.csv", content=b"not,a\ntest,file\n").json()
    doc = copy.deepcopy(initial)
    doc["data_id"], doc["design"]["calibration"]["data"] = up["data_id"], up["data_name"]
    (err,) = client.post("/api/views", json=doc).json()["errors"]
    assert (err["section"], err["key"]) == ("calibration", "data")
    assert "leaffab-serve-" not in err["message"]


def test_design_upload_round_trips_through_the_download(client):
    text = template_path("paper-prototype").read_bytes()
    up = client.post("/api/upload/design?name=proto.toml", content=text).json()
    assert up["data_name"] == "pet-crease-cyclic-100.csv"
    doc = without_calibration(up)
    toml = client.post("/api/design.toml", json=doc)
    assert toml.headers["content-disposition"] == 'attachment; filename="paper-prototype.toml"'
    import tomllib

    assert design_from_dict(tomllib.loads(toml.text)) == design_from_dict(doc["design"])


def test_a_design_saved_with_a_byte_order_mark_uploads_as_it_loads_from_disk(client):
    # Windows editors write UTF-8 with a BOM; leaffab's loader takes it, so the page must too
    text = b"\xef\xbb\xbf" + template_path("theory-identical-kappa").read_bytes()
    up = client.post("/api/upload/design?name=theory.toml", content=text).json()
    assert "errors" not in up and up["design"]["pattern"]["n_cell"] == 5


def test_a_broken_design_upload_is_refused_with_the_loader_message(client):
    r = client.post("/api/upload/design?name=x.toml", content=b"[pattern]\nn_cell = 1\nL1_mm = 1\nL2_mm = 1\n")
    (err,) = r.json()["errors"]
    assert r.status_code == 200 and "errors" in r.json() and (err["section"], err["key"]) == ("pattern", "n_cell")
    r = client.post("/api/upload/design?name=x.toml", content=b"\xff\xfe")
    assert r.status_code == 200 and "errors" in r.json() and "not a TOML file" in r.json()["errors"][0]["message"]


def _zip_and_cli_build(client, doc, tmp_path, data: bool):
    z = client.post("/api/build.zip", json=doc)
    assert z.status_code == 200
    if not data:
        assert client.post("/api/build.zip", json=doc).content == z.content  # deterministic
    (tmp_path / "paper-prototype.toml").write_bytes(client.post("/api/design.toml", json=doc).content)
    if data:
        (tmp_path / "pet-crease-cyclic-100.csv").write_bytes(
            (bundled_dir("calibration") / "pet-crease-cyclic-100.csv").read_bytes())
    subprocess.run([sys.executable, "-m", "leaffab", "build", "paper-prototype.toml", "-o", "cli"], cwd=tmp_path,
                   check=True, capture_output=True)
    with zipfile.ZipFile(io.BytesIO(z.content)) as zf:
        got = {name: zf.read(name) for name in zf.namelist()}
    want = {p.name: p.read_bytes() for p in (tmp_path / "cli").iterdir()}
    assert sorted(got) == sorted(want)
    return got, want


def test_build_zip_is_byte_identical_to_leaffab_build_of_the_downloaded_design(client, initial, tmp_path):
    doc = without_calibration(initial)
    doc["design"]["pattern"]["n_cell"] = 6
    got, want = _zip_and_cli_build(client, doc, tmp_path, data=False)
    assert got == want
    assert json.loads(got["manifest.json"]) and "pet.dxf" in got  # a real build, not an empty folder


def test_build_zip_with_test_data_is_byte_identical_to_leaffab_build_too(client, initial, tmp_path):
    # The report embeds the design with its test-data path relative to the design file, so a build
    # with [calibration] does not depend on the folder it ran in either.
    got, want = _zip_and_cli_build(client, copy.deepcopy(initial), tmp_path, data=True)
    assert "calibration.json" in got
    assert got == want
    assert b"data = &quot;pet-crease-cyclic-100.csv&quot;" in got["report.html"]


def test_request_bodies_over_the_limit_are_refused(client):
    assert client.post("/api/upload/data?name=a.csv", content=b"x" * (17 * 1024 * 1024)).status_code == 413


def test_a_chunked_body_without_a_length_is_cut_off_at_the_limit(client):
    chunks = (b"x" * (1024 * 1024) for _ in range(17))
    r = client.post("/api/upload/data?name=a.csv", content=chunks)
    assert r.status_code == 413


def test_requests_for_another_host_name_are_refused(client):
    assert client.get("/", headers={"host": "attacker.example"}).status_code == 400


def test_two_tabs_editing_at_once_get_their_own_designs(client, initial):
    def views(n):
        doc = without_calibration(initial)
        doc["design"]["pattern"]["n_cell"] = n
        return n, client.post("/api/views", json=doc).json()["pattern"]["creases"]

    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(views, [3, 9, 4, 11, 6, 12, 7, 10]))
    assert all(count == 5 * n for n, count in results)


@pytest.mark.parametrize("label, expected", [("../../etc/passwd", "passwd"), ("C:\\x\\..\\t.csv", "t.csv"),
                                             (".bashrc", "bashrc"), ("", "data.csv"), ("a b;c.csv", "a_b_c.csv")])
def test_client_file_names_become_plain_names(label, expected):
    assert safe_name(label) == expected


def test_field_errors_follow_the_loader_message_forms():
    assert field_error("<design>: [pattern]: missing required key 'L2_mm'").key == "L2_mm"
    assert field_error("<design>: [creases.boundary] rest_angle_deg: must be <= 180 deg, got 200").section == \
        "creases.boundary"
    e = field_error("<design>: [creases.sub]: give exactly one of 'kappa' (N*mm/rad) and 'kappa_per_width'")
    assert (e.section, e.key) == ("creases.sub", "kappa")
    assert field_error("something else").section is None


def test_static_files_ship_in_the_installed_package():
    static = importlib.resources.files("leaffab.web") / "static"
    for name in ("index.html", "app.js", "style.css"):
        assert (static / name).is_file(), name
    html = (static / "index.html").read_text()
    assert "http://" not in html and "https://" not in html  # nothing loaded from elsewhere


def test_serve_says_how_to_install_the_web_extra_when_it_is_missing(monkeypatch, capsys):
    from leaffab.cli import main

    monkeypatch.setitem(sys.modules, "uvicorn", None)
    assert main(["serve"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("leaffab: error: ") and "pip install 'leaffab[web]'" in err and "uvicorn" in err


def _range_cases():
    for s in (s for s in SECTIONS if not s.array):  # [[layers]]: test_a_layer_error_names_its_row
        for k in s.keys:
            if k.kind in ("int", "float", "float_pair") and k.minimum is not None:
                below = k.minimum if k.minimum_exclusive else k.minimum - 1
                yield pytest.param(s.name, k.name, below, id=f"{s.name}.{k.name}<min")
            if k.kind in ("int", "float") and k.maximum is not None:
                above = k.maximum if k.maximum_exclusive else k.maximum + 1
                yield pytest.param(s.name, k.name, above, id=f"{s.name}.{k.name}>max")


@pytest.mark.parametrize("section, key, value", list(_range_cases()))
def test_every_out_of_range_value_is_reported_at_its_own_field(client, initial, section, key, value):
    doc = copy.deepcopy(initial)
    node = doc["design"]
    for part in section.split("."):
        node = node.setdefault(part, {})
    kind = next(k.kind for k in SECTIONS_BY_NAME[section].keys if k.name == key)
    if section.startswith("creases.") and key.startswith("kappa"):
        node.pop("kappa", None), node.pop("kappa_per_width", None)  # exactly one of the two
    node[key] = [value, 100.0] if kind == "float_pair" else (int(value) if kind == "int" else value)
    r = client.post("/api/views", json=doc).json()
    (err,) = r["errors"]
    assert (err["section"], err["key"]) == (section, key), err
