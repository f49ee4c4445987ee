"""``bugnav serve``'s command-line checks (the app itself: tests/test_web.py)."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from bugnav.cli import app as cli_app
from tests.test_web import BOWTIE, SQUARE


def test_serve_command_checks_its_options(tmp_path):
    runner = CliRunner()
    res = runner.invoke(cli_app, ["serve", "--port", "0"])
    assert res.exit_code == 2 and "--port" in res.output
    res = runner.invoke(cli_app, ["serve", "--root", str(tmp_path / "none")])
    assert res.exit_code == 2 and "--root" in res.output
    outside = tmp_path / "x.yaml"
    outside.write_text(json.dumps(SQUARE))
    (tmp_path / "srv").mkdir()
    res = runner.invoke(cli_app, ["serve", str(outside), "--root", str(tmp_path / "srv")])
    assert res.exit_code == 2 and "outside the served folder" in res.output
    assert len(res.output.strip().splitlines()) == 1
    bad = tmp_path / "bad.yaml"
    bad.write_text(json.dumps(BOWTIE))
    res = runner.invoke(cli_app, ["serve", str(bad)])  # its folder is served; the scene is checked first
    assert res.exit_code == 2 and res.output.strip().startswith("error: bad.yaml: obstacle 1: self-intersecting")


def test_serve_on_a_port_in_use_is_one_line(tmp_path):
    import socket

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        res = CliRunner().invoke(cli_app, ["serve", "--port", str(port), "--root", str(tmp_path)])
    assert res.exit_code == 2
    assert res.output.strip() == f"error: --host 127.0.0.1 --port {port}: cannot listen there (Address already in use)"


def test_report_viewers_name_a_record_they_cannot_show_and_show_the_rest(tmp_path):
    """A hand-edited record (params not an object or not the planner's, a path of strings or NaN, an
    unknown planner) made `bugnav report` fail with a bare 'error: could not convert string to float'
    naming nothing; now each is a note naming the file, the run and the reason, and the good runs of
    the same scene are shown."""
    import html

    from tests.cli.invoke import _cli

    base = {"v": 1, "key": "k", "suite": "builtin", "scene": "block", "group": "builtin", "scene_index": 0,
            "planner": "bug2", "label": "bug2", "robot": "point", "complete": True,
            "params": {"direction": "left"}, "outcome": "reached", "path_length": 10.0, "wall_time": 0.001,
            "reachable": True, "optimal_length": 9.0, "ratio": 1.1, "bound": 20.0}
    bad = {"b1": {"params": "direction=left"}, "b2": {"params": {"direction": "up"}},
           "b3": {"path": [[0, "x"], [1, 1]]}, "b4": {"path": [["nan", 0], [1, 1]]}, "b5": {"planner": "nosuch"}}
    recs = [base] + [{**base, **v, "key": k, "label": k} for k, v in bad.items()]
    p = tmp_path / "r.jsonl"
    p.write_text("".join(json.dumps(r) + "\n" for r in recs))
    res = _cli("report", p, "-o", tmp_path / "rep", "--no-charts")
    assert res.exit_code == 0, res.output
    index = html.unescape((tmp_path / "rep" / "index.html").read_text())
    for label, why in (("b1", "'params' must be an object, got str"),
                       ("b2", "planner bug2: local direction must be 'left' or 'right', not 'up'"),
                       ("b3", "could not convert string to float: 'x'"),
                       ("b4", "Out of range float values are not JSON compliant"),
                       ("b5", "unknown planner 'nosuch'")):
        assert f"r.jsonl: builtin/block {label}: not shown ({why}" in index, label
    viewer = (tmp_path / "rep" / "viewers" / "block.html").read_text()
    assert '"label":"bug2' in viewer and '"b1' not in viewer  # the good run is there, the bad ones not
