"""Progress of the commands that take more than about a second, read back from the lines
``--progress-json`` writes (the format the web page's build ZIP relays), and silence off a
terminal. The bars on a terminal are checked on a pty in test_report_build."""

import pytest

from leaffab.progress import parse_json_line
from leaffab.resources import bundled_dir, template_path

PROTOTYPE = template_path("paper-prototype")


def _progress(err: str) -> list[dict]:
    docs = [parse_json_line(line) for line in err.splitlines()]
    others = [line for line, d in zip(err.splitlines(), docs) if d is None]
    assert all(line.startswith("leaffab: note: ") for line in others), others
    return [d for d in docs if d is not None]


def _stages(docs: list[dict]) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {}
    for d in docs:
        out.setdefault(d["stage"], []).append(d)
    return out


def _counts_rise_to_their_total(calls: list[dict]) -> None:
    done = [c["done"] for c in calls]
    assert done == sorted(done) and done[0] == 0, done
    totals = {c["total"] for c in calls}
    assert len(totals) == 1, totals
    total = totals.pop()
    assert total is None or done[-1] == total, (done, total)


@pytest.mark.parametrize("argv, counted, uncounted", [
    (("tune", PROTOTYPE, "--target-height", "280"), "tune: gap ranges", None),
    (("xi-map", template_path("theory-identical-kappa"), "--step", "5"), "xi-map: rest-angle rows", None),
    (("calibrate", bundled_dir("calibration") / "pet-crease-cyclic-100.csv", "--width", "25", "--flap-length", "20",
      "--initial-angle", "100", "-o", "{tmp}/cal.json"), "calibrate: files read and fitted", None),
    (("cut", PROTOTYPE, "-o", "{tmp}/cut"), None, "cut: the laminate as cut"),
], ids=["tune", "xi-map", "calibrate", "cut"])
def test_progress_json_counts_each_stage_up_to_its_total(run_cli, tmp_path, argv, counted, uncounted):
    argv = [str(a).replace("{tmp}", str(tmp_path)) for a in argv]
    code, out, err = run_cli("--progress-json", *argv)
    assert code == 0, err
    stages = _stages(_progress(err))
    for calls in stages.values():
        if calls[0]["done"] is not None:
            _counts_rise_to_their_total(calls)
    if counted:
        assert counted in stages and stages[counted][-1]["total"] > 0, sorted(stages)
    if uncounted:
        assert stages[uncounted][0]["done"] is None, sorted(stages)
    # the same run off a terminal (the test's captured stderr) shows no progress at all
    code, out2, err2 = run_cli(*argv)
    assert code == 0 and parse_json_line(err2.splitlines()[0] if err2 else "") is None
    assert "progress" not in err2 and "\r" not in err2


def test_the_capture_window_counts_its_drops_at_least_those_of_its_reported_sweep(run_cli):
    pytest.importorskip("scipy")
    import json

    code, out, err = run_cli("--progress-json", "window", PROTOTYPE, "--json")
    assert code == 0, err
    drops = _stages(_progress(err))["window: drops simulated"]
    _counts_rise_to_their_total(drops)  # the number is known only at the end: total stays None
    assert drops[-1]["total"] is None
    doc = json.loads(out)
    # every drop of the reported sweep was simulated, and the bisections after it add more
    assert drops[-1]["done"] > len(doc["sweep"]) >= 2
