"""The benchmark report's text: Markdown tables from a results file.

``write_report(results, out_dir, charts=...)`` writes ``index.md`` and, per suite, ``<suite>.md`` with a
table per planner label (definitions in :mod:`bugnav.bench.stats`). Charts are drawn by the caller's
``charts`` function (``charts(summary, out_dir, base, max_scene_bars) -> {kind: file name}``): this
layer draws nothing; :func:`bugnav.viz.report.write_report` passes the matplotlib charts of
:mod:`bugnav.viz.report`.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bugnav.bench.results import display_text, read_results
from bugnav.bench.stats import PlannerSummary, SuiteSummary, finite, sim_time, summarize

MAX_SCENE_BARS = 24


@dataclass
class ReportFiles:
    index: Path
    suites: dict[str, Path] = field(default_factory=dict)  # suite -> its Markdown file
    charts: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


# ----------------------------------------------------------------------------------------- format


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100.0 * x:.1f}%"


def _num(x: float | None, digits: int = 3) -> str:
    return "–" if x is None else f"{x:.{digits}f}"


def _md_escape(text: Any) -> str:
    """Text from the results file in a Markdown table: control characters escaped (one helper for every
    renderer: :func:`~bugnav.bench.results.display_text`), ``|`` escaped so it cannot split a row."""
    return display_text(text).replace("|", "\\|")


def slug(name: str) -> str:
    s = re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_.")
    return (s or "suite")[:80]


Column = tuple[str, Callable[[PlannerSummary], str]]

COLUMNS: list[Column] = [
    ("runs", lambda p: str(p.runs)),
    ("success", lambda p: _pct(p.success_rate)),
    ("unreachable acc.", lambda p: _pct(p.unreachable_accuracy)),
    ("wrong verdicts", lambda p: str(p.wrong_verdicts)),
    ("failed", lambda p: str(p.failed)),
    ("capped", lambda p: str(p.capped)),
    ("errors", lambda p: str(p.errors)),
    ("ratio mean", lambda p: _num(p.ratio_mean)),
    ("ratio median", lambda p: _num(p.ratio_median)),
    ("ratio p95", lambda p: _num(p.ratio_p95)),
    ("bound ratio mean", lambda p: _num(p.bound_ratio_mean)),
    ("bound ratio max", lambda p: _num(p.bound_ratio_max)),
    ("bound violations", lambda p: str(p.bound_violations)),
    ("time/run (ms)", lambda p: _num(p.time_mean_ms, 2)),
]
VEHICLE_COLUMNS: list[Column] = [
    ("collided", lambda p: str(p.collided)),
    ("timeout", lambda p: str(p.timeout)),
    ("sim time (s)", lambda p: _num(p.sim_time_mean, 2)),
]
# pivot tables by source: (title, cell)
PIVOTS: list[tuple[str, Callable[[PlannerSummary], str]]] = [
    ("Correct verdicts (reached on reachable, unreachable on unreachable scenes)",
     lambda p: _pct(p.correct_rate)),
    ("Mean ratio to optimal (reached runs)", lambda p: _num(p.ratio_mean)),
    ("Mean time per run (ms)", lambda p: _num(p.time_mean_ms, 2)),
]


def _table(rows: Sequence[PlannerSummary], columns: Sequence[Column], first: Sequence[str] = ("planner",),
           lead: Callable[[PlannerSummary], list[str]] | None = None) -> list[str]:
    heads = [*first] + [c[0] for c in columns]
    rule = "|" + "|".join(["---"] * len(first) + ["---:"] * len(columns)) + "|"
    lines = ["| " + " | ".join(heads) + " |", rule]
    for p in rows:
        cells = (lead(p) if lead else [f"`{_md_escape(p.label)}`"]) + [f(p) for _, f in columns]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def suite_markdown(s: SuiteSummary, charts: Mapping[str, str], max_scene_bars: int = MAX_SCENE_BARS) -> str:
    """The Markdown page of one suite; ``charts`` maps a chart kind to its file name."""
    n_reach = sum(1 for v in s.reachable.values() if v is True)
    n_unreach = sum(1 for v in s.reachable.values() if v is False)
    n_unknown = len(s.reachable) - n_reach - n_unreach
    out = [f"# Suite `{_md_escape(s.name)}`", ""]
    truth = f"{len(s.scenes)} scenes ({n_reach} reachable, {n_unreach} unreachable"
    truth += f", {n_unknown} without ground truth)" if n_unknown else ")"
    out += [truth + f"; {sum(p.runs for p in s.planners.values())} runs.", ""]
    if len(s.groups) > 1:
        out.append("Scenes by source: " + ", ".join(f"`{_md_escape(g)}` {n}" for g, n in s.groups.items()) + ".")
        out.append("")
    columns = list(COLUMNS)
    if any(p.robot == "vehicle" for p in s.planners.values()):
        columns[7:7] = VEHICLE_COLUMNS
    out += ["## Planners", ""]
    out += _table(list(s.planners.values()), columns)
    out += ["", "success = reached / runs on reachable scenes; unreachable acc. = concluded unreachable / "
            "runs on unreachable scenes; ratio = path length / optimal (reached runs); bound ratio = path "
            "length / the planner's bound; time = mean wall time per run. See docs/benchmarks.md.", ""]
    if "ratios" in charts:
        out += [f"![ratio to optimal per planner]({charts['ratios']})", ""]
    if len(s.groups) > 1:
        out += ["## By source", ""]
        labels = list(s.planners)
        for title, cell in PIVOTS:
            out += [f"{title}:", ""]
            out.append("| source | scenes | " + " | ".join(f"`{_md_escape(x)}`" for x in labels) + " |")
            out.append("|---|---:|" + "|".join(["---:"] * len(labels)) + "|")
            for g, rows in s.by_group.items():
                cells = " | ".join(cell(rows[x]) if x in rows else "–" for x in labels)
                out.append(f"| `{_md_escape(g)}` | {s.groups[g]} | {cells} |")
            out.append("")
        for kind, title in (("groups_ratio", "mean ratio per source"), ("groups_time", "time per source")):
            if kind in charts:
                out += [f"![{title}]({charts[kind]})", ""]
    if len(s.scenes) <= max_scene_bars:
        out += _per_scene(s)
        for kind, title in (("length", "path length per scene"), ("time", "time per scene")):
            if kind in charts:
                out += [f"![{title}]({charts[kind]})", ""]
    return "\n".join(out).rstrip() + "\n"


def _cell(rec: Mapping[str, Any] | None) -> str:
    if rec is None:
        return "–"
    length = finite(rec.get("path_length"))
    t = finite(rec.get("wall_time"))
    text = _num(length) if length is not None else "–"
    if rec.get("outcome") != "reached":
        text += f" ({_md_escape(rec.get('outcome'))})"
    st = sim_time(rec)
    if rec.get("robot") == "vehicle" and st is not None:
        text += f" / {st:.1f} s sim"
    elif t is not None:
        text += f" / {1000.0 * t:.1f} ms"
    return text


def _per_scene(s: SuiteSummary) -> list[str]:
    labels = list(s.planners)
    out = ["## Per scene", "", "Path length (outcome when not reached) / wall time (point planners) or "
           "simulated time (vehicle planners).", ""]
    out.append("| scene | optimal | " + " | ".join(f"`{_md_escape(x)}`" for x in labels) + " |")
    out.append("|---|---:|" + "|".join(["---:"] * len(labels)) + "|")
    for sc in s.scenes:
        recs = s.per_scene.get(sc, {})
        opt = next((finite(r.get("optimal_length")) for r in recs.values()
                    if finite(r.get("optimal_length")) is not None), None)
        opt_text = _num(opt) if opt is not None else ("unreachable" if s.reachable.get(sc) is False else "–")
        cells = " | ".join(_cell(recs.get(x)) for x in labels)
        out.append(f"| {_md_escape(sc)} | {opt_text} | {cells} |")
    out.append("")
    return out


# ----------------------------------------------------------------------------------------- driver


#: draws a suite's charts into a folder: (summary, out_dir, file-name base, max_scene_bars) -> {kind: file}
ChartWriter = Callable[[SuiteSummary, Path, str, int], Mapping[str, str]]


def write_report(results: str | os.PathLike[str], out_dir: str | os.PathLike[str], *,
                 charts: ChartWriter | None = None, max_scene_bars: int = MAX_SCENE_BARS) -> ReportFiles:
    """Read ``results`` and write the report into ``out_dir`` (created), with the charts ``charts``
    draws (none if None). Malformed lines are skipped and listed in the index."""
    rf = read_results(results)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = ReportFiles(index=out / "index.md", notes=[display_text(n) for n in rf.notes(Path(results).name)])
    suites = summarize(rf.records)
    used: set[str] = {"index"}  # the report's own page: a suite called `index` becomes index-2.md
    rows = []
    for name, s in suites.items():
        base = slug(name)
        k = 2
        while base.lower() in used:  # lower: one page per name on a case-insensitive file system too
            base = f"{slug(name)}-{k}"
            k += 1
        used.add(base.lower())
        chart_names = dict(charts(s, out, base, max_scene_bars)) if charts is not None else {}
        files.charts += [out / c for c in chart_names.values()]
        md = out / f"{base}.md"
        md.write_text(suite_markdown(s, chart_names, max_scene_bars), encoding="utf-8")
        files.suites[name] = md
        runs = sum(p.runs for p in s.planners.values())
        rows.append(f"| [`{_md_escape(name)}`]({base}.md) | {len(s.scenes)} | {len(s.planners)} | {runs} |")
    index = ["# Benchmark report", "", f"From `{_md_escape(Path(results).name)}`: {len(rf.records)} runs in "
             f"{len(suites)} suite(s).", ""]
    if files.notes:
        index += [f"- {n}" for n in files.notes] + [""]
    index += ["| suite | scenes | planners | runs |", "|---|---:|---:|---:|", *rows, ""]
    files.index.write_text("\n".join(index), encoding="utf-8")
    return files
