"""``bugnav view`` and ``bugnav.viz.html``: one self-contained HTML file per scene; the viewers and the
index.html of ``bugnav demo`` and ``bugnav report``. (What the page does in a browser: test_browser.py.)"""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest
from typer.testing import CliRunner

import bugnav
import bugnav.viz
from bugnav.cli import app
from bugnav.scenes.library import load_builtin
from bugnav.viz.viewer import run_data, viewer_data

SQUARE = bugnav.Scene(start=(0, 0), goal=(10, 0), obstacles=[[(4, -1), (6, -1), (6, 3), (4, 3)]], name="square")


@pytest.fixture
def runner():
    return CliRunner()


def page_data(text: str) -> dict:
    m = re.search(r'<script id="bn-data" type="application/json">(.*?)</script>', text, re.S)
    assert m, "no data block"
    return json.loads(m.group(1))


def assert_self_contained(text: str) -> None:
    """No external script, style, image or font: the page opens offline."""
    assert "<script src" not in text and "<link" not in text
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text)
    assert not re.search(r"url\(\s*['\"]?(https?:)?//", text)
    assert "@import" not in text and "cdn" not in text.lower()
    assert "fetch(" not in text and "XMLHttpRequest" not in text


def test_html_is_one_self_contained_page_with_every_run():
    runs = [bugnav.run(SQUARE, "bug2", direction=d) for d in ("left", "right")] + [bugnav.run(SQUARE, "bug1")]
    text = bugnav.viz.html(runs, SQUARE)
    assert text.startswith("<!DOCTYPE html>")
    assert_self_contained(text)
    data = page_data(text)
    assert data["scene"]["start"] == [0.0, 0.0] and data["scene"]["goal"] == [10.0, 0.0]
    assert [r["label"] for r in data["runs"]] == ["bug2 (left)", "bug2 (right)", "bug1 (left)"]
    for r, res in zip(data["runs"], runs, strict=True):
        assert r["length"] == res.path_length  # full precision, not a rounded display value
        assert r["path"] == [list(p) for p in res.path]
        assert r["bound"] == res.bound and r["outcome"] == res.outcome
        assert r["bound_text"] == bugnav.planners().get(res.planner).bound_text
    length, path = bugnav.shortest_path(SQUARE)
    assert data["optimum"]["length"] == length and data["optimum"]["path"] == [list(p) for p in path]
    assert all(r["optimal"] == length for r in data["runs"])


def test_events_carry_the_papers_names_and_their_moment():
    r = bugnav.run(SQUARE, "bug1")
    d = run_data(r)
    names = [e["name"] for e in d["events"]]
    assert names[0] == "H_1" and "L_1 = Q_m" in names and "Q_m (1)" in names
    qm = next(e for e in d["events"] if e["kind"] == "qm")
    leave = next(e for e in d["events"] if e["kind"] == "leave")
    assert (qm["x"], qm["y"]) == (leave["x"], leave["y"]) == tuple(r.leave_points[0])
    assert 0 < qm["t"] < leave["t"] <= r.path_length  # Q_m is met on the loop before L_i is taken
    bug2 = run_data(bugnav.run(SQUARE, "bug2"))
    assert [e["name"] for e in bug2["events"]] == ["H_1", "L_1"]
    assert bug2["events"][0]["t"] == pytest.approx(4.0) and bug2["events"][1]["t"] == pytest.approx(12.0)


def test_range_planners_show_their_sensor():
    d = run_data(bugnav.run(SQUARE, "tangentbug", max_range=2.5))
    assert d["sensor"]["kind"] == "range" and d["sensor"]["R"] == 2.5
    assert run_data(bugnav.run(SQUARE, "tangentbug"))["sensor"]["R"] is None  # infinite range
    assert run_data(bugnav.run(SQUARE, "bug2"))["sensor"] is None  # tactile


def test_a_300_s_vehicle_run_is_under_2_mb():
    """The page stores the path, headings, times and a budget of LIDAR scans, not frames."""
    from bugnav import run as run_vehicle  # the one entry point drives the vehicle planners too

    sc = load_builtin("spiral")  # Bug2 (right) on the vehicle needs about 700 s there (518 m)
    r = run_vehicle(sc, "bug2-vehicle", direction="right", time_limit=300, record_poses=True,
                    record_scans=True)
    assert r.extra["sim_time"] >= 299.9 and len(r.path) > 2900
    text = bugnav.viz.html([r], sc)
    size = len(text.encode("utf-8"))
    assert size < 2_000_000, size
    d = page_data(text)["runs"][0]
    assert d["robot"] == "vehicle" and d["t"][-1] == pytest.approx(r.extra["sim_time"])
    assert len(d["t"]) == len(d["path"]) == len(r.path)
    lid = d["sensor"]
    assert lid["kind"] == "lidar" and len(lid["angles"]) == 360 and len(lid["headings"]) == len(r.path)
    assert len(lid["ranges"]) * 360 <= 150_000 + 360 and lid["index"] == sorted(lid["index"])
    assert d["robot_radius"] == r.extra["robot"]["radius"]


def test_viewer_data_without_optimum():
    data = viewer_data(SQUARE, [bugnav.run(SQUARE, "bug2")], optimal=False)
    assert data["optimum"] is None and data["runs"][0]["optimal"] is None


def test_html_of_a_builtin_result_finds_its_scene():
    r = bugnav.run("u_trap", "bug2")
    assert page_data(bugnav.viz.html(r))["scene"]["name"] == "u_trap"


def test_importing_the_viewer_does_not_import_matplotlib():
    code = "import sys, bugnav.viz, bugnav.web.app; sys.exit('matplotlib' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


# --- the command --------------------------------------------------------------------------------


def test_view_command_writes_one_file(runner, tmp_path):
    out = tmp_path / "run.html"
    res = runner.invoke(app, ["view", "u_trap", "-p", "bug1", "-p", "bug2", "-d", "left", "-d", "right",
                              "--out", str(out)])
    assert res.exit_code == 0, res.output
    text = out.read_text()
    assert_self_contained(text)
    data = page_data(text)
    assert [r["label"] for r in data["runs"]] == ["bug1 (left)", "bug1 (right)", "bug2 (left)", "bug2 (right)"]
    assert data["runs"][2]["length"] == bugnav.run("u_trap", "bug2", direction="left").path_length
    assert f"wrote {out}" in res.output


def test_view_command_runs_a_planner_without_direction_once(runner, tmp_path, monkeypatch):
    import bugnav.cli.web as web

    calls = []
    monkeypatch.setattr(web, "view_runs", lambda sc, names, dirs, seed: calls.append((names, dirs)) or [
        bugnav.run(sc, "bug2")])
    out = tmp_path / "x.html"
    assert runner.invoke(app, ["view", "block", "-p", "bug2", "--out", str(out)]).exit_code == 0
    assert calls == [(["bug2"], ["left"])]


@pytest.mark.parametrize("args, words", [
    (["view", "u_trap", "-p", "nope", "--out", "x.html"], ["unknown planner", "nope"]),
    (["view", "u_trap", "-p", "bug2", "-d", "up", "--out", "x.html"], ["--direction", "up"]),
    (["view", "u_trap", "-p", "bug2", "--out", "x.png"], ["x.png", ".html"]),
    (["view", "no_such_scene", "-p", "bug2", "--out", "x.html"], ["no_such_scene"]),
    (["view", "u_trap", "-p", "bug2", "--out", "afile/x.html"], ["afile is a file, not a folder"]),
])
def test_view_command_bad_input_is_one_line_exit_2(runner, tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("x")  # a file where --out needs a folder
    res = runner.invoke(app, args)
    assert res.exit_code == 2, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.output
    assert "Traceback" not in res.output
    for w in words:
        assert w in lines[0]


def test_view_command_on_a_bad_scene_file_names_it(runner, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("start: [0, 0]\ngoal: [10, 0]\nobstacles:\n  - [[4, -1], [6, 1], [6, -1], [4, 1]]\n")
    res = runner.invoke(app, ["view", str(bad), "-p", "bug2", "--out", str(tmp_path / "x.html")])
    assert res.exit_code == 2
    assert res.output.strip() == f"error: {bad}: obstacle 0: " + res.output.strip().split(": obstacle 0: ")[1]


# --- demo and report ------------------------------------------------------------------------------


def _links(index_text: str) -> list[str]:
    return re.findall(r'<a href="([^"]+)"', index_text)


def test_demo_writes_an_index_linking_every_scene_viewer(runner, tmp_path, monkeypatch):
    """The demo command writes index.html (its runs and PNGs are tested in test_cli_core.py; here the
    runs are bug2 on every built-in scene, without the PNGs)."""
    import bugnav.cli.core as core
    from bugnav.scenes.library import builtin_scenes

    scenes = builtin_scenes()

    def fake_demo_runs(out, planners=None, direction="left", plots=True, progress=None):
        return [(s.name, "bug2", bugnav.run(s, "bug2", direction=direction)) for s in scenes], []

    monkeypatch.setattr(core, "demo_runs", fake_demo_runs)
    out = tmp_path / "demo"
    res = runner.invoke(app, ["demo", "--out", str(out), "-p", "bug2"])
    assert res.exit_code == 0, res.output
    assert str(out / "index.html") in res.output
    links = _links((out / "index.html").read_text())
    assert len(links) == len(scenes)
    for href, sc in zip(links, scenes, strict=True):
        page = (out / href).read_text()
        assert_self_contained(page)
        data = page_data(page)
        assert data["scene"]["name"] == sc.name and [r["planner"] for r in data["runs"]] == ["bug2"]


def test_report_writes_an_index_linking_every_scene_viewer(runner, tmp_path):
    results = tmp_path / "r.jsonl"
    res = runner.invoke(app, ["bench", "gen:maze:seed=3:count=2+builtin", "--planners", "bug2,alg1", "-j", "1",
                              "--no-progress", "--out", str(results)])
    assert res.exit_code == 0, res.output
    out = tmp_path / "report"
    res = runner.invoke(app, ["report", str(results), "--out", str(out), "--no-charts"])
    assert res.exit_code == 0, res.output
    links = _links((out / "index.html").read_text())
    from bugnav.scenes.library import builtin_names

    assert len(links) == 2 + len(builtin_names())
    page = (out / links[0]).read_text()
    data = page_data(page)
    assert sorted(r["planner"] for r in data["runs"]) == ["alg1", "bug2"]
    # a run without a recorded path is run again: the same deterministic run
    rec = [json.loads(ln) for ln in results.read_text().splitlines()]
    first = next(r for r in rec if r["scene"] == data["scene"]["name"] and r["planner"] == "bug2")
    assert next(r for r in data["runs"] if r["planner"] == "bug2")["length"] == first["path_length"]
