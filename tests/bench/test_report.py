"""bugnav.bench.report: the Markdown report's tables, computed by hand."""

from __future__ import annotations

import json

from bugnav.viz.report import write_report
from tests.bench.report_records import _rec, synthetic_records


def test_report_tables_hand_computed(tmp_path):
    p = tmp_path / "r.jsonl"
    p.write_text("\n".join(json.dumps(r) for r in synthetic_records()) + "\n" + "garbage\n")
    files = write_report(p, tmp_path / "rep")
    md = files.suites["syn"].read_text()
    row = {line.split(" | ")[0].strip("| `"): line for line in md.splitlines() if line.startswith("| `")}
    # a: runs 5, success 4/4, unreachable acc 1/1, 0 wrong, 0 failed; ratio mean 5.7/4 = 1.425,
    # median (1.2+1.5)/2 = 1.35, p95 1.5 + 0.85*(2.0-1.5) = 1.925; bound ratios 10/40, 12/40, 15/40,
    # 20/40, 30/20 -> mean (0.25+0.3+0.375+0.5+1.5)/5 = 0.585, max 1.5 (1 violation); time 3 ms
    assert row["a"] == ("| `a` | 5 | 100.0% | 100.0% | 0 | 0 | 0 | 0 | 1.425 | 1.350 | 1.925 | 0.585 | 1.500 "
                        "| 1 | 3.00 |")
    # b: success 2/4 = 50%, unreachable acc 0/1, 1 wrong verdict, 2 failed, 1 capped; ratios 1.1, 3.0:
    # mean 2.05, median 2.05, p95 1.1 + 0.95*1.9 = 2.905; bound ratios 11/20, 30/25 (u has no bound)
    # -> mean 0.875, max 1.2, 1 violation; time (2+4+6+8+10)/5 = 6 ms
    assert row["b"] == ("| `b` | 5 | 50.0% | 0.0% | 1 | 2 | 1 | 0 | 2.050 | 2.050 | 2.905 | 0.875 | 1.200 "
                        "| 1 | 6.00 |")
    assert "5 scenes (4 reachable, 1 unreachable); 10 runs." in md
    # by source, g2 = s3, s4, u: a right on all 3, b on none; mean ratio a (1.5+2)/2, b none reached;
    # times a (3+4+5)/3 ms, b (6+8+10)/3 ms
    g2 = [line for line in md.splitlines() if line.startswith("| `g2` |")]
    assert g2 == ["| `g2` | 3 | 100.0% | 0.0% |", "| `g2` | 3 | 1.750 | – |", "| `g2` | 3 | 4.00 | 8.00 |"]
    assert "| s4 | 10.000 | 20.000 / 4.0 ms | 99.000 (failed) / 8.0 ms |" in md  # per scene
    assert "| u | unreachable | 30.000 (unreachable) / 5.0 ms | 5.000 / 10.0 ms |" in md
    index = files.index.read_text()
    assert "10 runs in 1 suite(s)" in index and "r.jsonl: skipped 1 malformed line(s): 11 " in index
    assert "[`syn`](syn.md) | 5 | 2 | 10 |" in index
    import imageio.v3 as iio

    names = sorted(c.name for c in files.charts)
    assert names == ["syn_groups_ratio.png", "syn_groups_time.png", "syn_length.png", "syn_ratios.png",
                     "syn_time.png"]
    for c in files.charts:
        img = iio.imread(c)
        assert img.ndim == 3 and img.shape[0] >= 300 and img.shape[1] >= 500
        assert img[..., :3].std() > 5  # not blank
    assert "![ratio to optimal per planner](syn_ratios.png)" in md


def test_report_vehicle_columns_use_simulated_time(tmp_path):
    recs = []
    for i, (outcome, st) in enumerate([("reached", 12.0), ("reached", 18.0), ("collided", 3.0)]):
        r = _rec(f"e{i}", "mbug", outcome, 10.0 + i, 10.0, None, 0.2, idx=i)
        r.update(robot="vehicle", extra={"sim_time": st})
        recs.append(r)
    p = tmp_path / "r.jsonl"
    p.write_text("".join(json.dumps(r) + "\n" for r in recs))
    files = write_report(p, tmp_path / "rep")
    md = files.suites["syn"].read_text()
    # 2 of 3 reached, 1 collided; sim time over reached runs (12 + 18) / 2 = 15 s; ratios 1.0, 1.1
    assert ("| `mbug` | 3 | 66.7% | – | 0 | 0 | 0 | 0 | 1 | 0 | 15.00 | 1.050 | 1.050 | 1.095 | – | – | 0 "
            "| 200.00 |") in md
    assert "| e2 | 10.000 | 12.000 (collided) / 3.0 s sim |" in md


def test_control_characters_from_a_results_file_never_reach_the_report(tmp_path):
    """Suite, scene, planner label, group and outcome strings of a hostile results file: every
    Markdown table row keeps its cell count, no control character reaches any file of the report (a
    terminal escape, a line break, NUL), and a `$` in a name does not break the charts (mathtext)."""
    import re

    from bugnav.cli.web import report_viewers

    evil = "\x1b[31m\n|\r\x00\u2028\u202e$\\frac{$"
    shown = "\\x1b[31m\\n\\|\\r\\x00\\u2028\\u202e$\\frac{$"  # as the Markdown shows it
    recs = synthetic_records()
    for r in recs:
        r["suite"] = "syn" + evil
        r["scene"] = r["scene"] + evil
        r["label"] = r["label"] + evil
        r["group"] = r["group"] + evil
    recs[-1]["outcome"] = "weird" + evil
    p = tmp_path / "r.jsonl"
    p.write_text("".join(json.dumps(r) + "\n" for r in recs))
    files = write_report(p, tmp_path / "rep")
    report_viewers(p, tmp_path / "rep")  # the index.html of `bugnav report` (suites not rebuilt: listed)
    assert len(files.charts) == 5  # every chart drawn despite the '$'
    bad = re.compile("[\x00-\x1f\x7f-\x9f\u2028\u2029\u202e]")
    for f in (tmp_path / "rep").rglob("*"):
        if f.suffix in (".md", ".html"):
            text = f.read_text()
            lines = text.split("\n")
            assert not any(bad.search(line) for line in lines), f
    md = next(iter(files.suites.values())).read_text()
    assert f"# Suite `syn{shown}`" in md
    for table in re.findall(r"((?:^\|.*\|$\n?)+)", md, flags=re.M):
        rows = table.strip("\n").split("\n")
        cells = {len(re.split(r"(?<!\\)\|", row)) for row in rows}
        assert len(cells) == 1, rows  # no row split or merged by a name
    assert f"5.000 (weird{shown}) / 10.0 ms" in md
    assert "s1\\x1b[31m" in (tmp_path / "rep" / "index.html").read_text()
