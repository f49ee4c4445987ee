"""bugnav.cli.bench: bench and report."""

from __future__ import annotations

from typer.testing import CliRunner

from tests.bench.fake_backend import FAKE_NAME
from tests.cli.invoke import _cli


def test_cli_bad_suite_spec_exits_2_with_one_line(tmp_path):
    from bugnav.cli import app

    runner = CliRunner()
    for spec in ("nope:x", "gen:", f"movingai:{tmp_path}/absent.map"):
        res = runner.invoke(app, ["bench", spec, "--out", str(tmp_path / "r.jsonl")])
        assert res.exit_code == 2, res.output
        assert res.stderr.count("\n") == 1 and res.stderr.startswith("error: suite ")
        assert "Traceback" not in res.output
    res = runner.invoke(app, ["report", str(tmp_path / "absent.jsonl"), "--out", str(tmp_path / "rep")])
    assert res.exit_code == 2 and res.stderr.startswith("error: ")


def test_cli_bench_and_report_roundtrip(tmp_path):
    from bugnav.cli import app

    mapfile = tmp_path / "m.map"
    mapfile.write_text("type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n")
    (tmp_path / "m.map.scen").write_text("version 1\n0\tm.map\t4\t3\t0\t0\t3\t2\t3.0\n"
                                         "0\tm.map\t4\t3\t0\t2\t3\t0\t3.0\n")
    out = tmp_path / "r.jsonl"
    args = ["bench", f"t=movingai:{mapfile}", "--planners", "bug2,walker", "--out", str(out), "--jobs", "1",
            "--backend", FAKE_NAME]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 2 and "unknown planner 'bug2'" in res.stderr
    args[3] = "walker,greedy"
    res = CliRunner().invoke(app, [*args, "--dry-run"])
    assert res.exit_code == 0 and "4 runs planned, 0 already in" in res.stdout and "2 scenes" in res.stdout
    res = CliRunner().invoke(app, [*args, "--no-progress"])
    assert res.exit_code == 0 and "4 runs planned: 0 already in" in res.stdout and "4 computed" in res.stdout
    res = CliRunner().invoke(app, ["report", str(out), "--out", str(tmp_path / "rep"), "--no-charts"])
    assert res.exit_code == 0, res.output
    assert "| `walker` | 2 | 100.0% |" in (tmp_path / "rep" / "t.md").read_text()


def test_bench_never_writes_into_a_file_that_is_not_a_results_file(tmp_path):
    scene = tmp_path / "s.yaml"
    text = "start: [0, 0]\ngoal: [1, 0]\n"
    scene.write_text(text)
    r = _cli("bench", "block", "--out", scene, "--planners", "bug2", "-j", "1", "--no-progress")
    assert r.exit_code == 2 and "not a bugnav results file" in r.output
    assert scene.read_text() == text  # untouched


def test_bench_then_report_with_real_planners_whose_parameters_hold_infinity(tmp_path):
    """DistBug and TangentBug record max_range = inf; the report reruns them from the record's params
    (a regression: a check of parameter types refused the 'inf' the results file keeps)."""
    from bugnav.io.scene_file import save_scene
    from bugnav.scenes.library import load_builtin

    scenes = tmp_path / "scenes"
    scenes.mkdir()
    for name in ("block", "u_trap"):
        save_scene(load_builtin(name), scenes / f"{name}.yaml")
    out = tmp_path / "r.jsonl"
    res = _cli("bench", f"two={scenes}", "-p", "distbug,tangentbug", "-o", out, "-j", "1", "--no-progress")
    assert res.exit_code == 0, res.output
    res = _cli("report", out, "-o", tmp_path / "rep", "--no-charts")
    assert res.exit_code == 0, res.output
    assert (tmp_path / "rep" / "index.html").is_file() and "4 runs planned" not in res.output


def test_report_refuses_a_file_whose_lines_lack_a_records_fields(tmp_path):
    """A line with only {"v": 1, "key": ...} is not a record: `bugnav report` names the file, the line
    and the missing field instead of building a suite from it, and `bench` will not append to it."""
    import json

    p = tmp_path / "r.jsonl"
    p.write_text(json.dumps({"v": 1, "key": "abc"}) + "\n")
    res = _cli("report", p, "-o", tmp_path / "rep", "--no-charts", "--no-viewers")
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert res.stderr == (f"error: {p}: no valid result line (line 1: missing field 'suite'): not a results file "
                          "written by bugnav bench\n")
    assert not (tmp_path / "rep").exists()
    res = _cli("bench", "block", "-p", "bug2", "-o", p, "-j", "1", "--no-progress")
    assert res.exit_code == 2 and "line 1: missing field 'suite'" in res.stderr
    assert p.read_text() == json.dumps({"v": 1, "key": "abc"}) + "\n"  # untouched
