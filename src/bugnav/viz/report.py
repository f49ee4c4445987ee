"""The benchmark report's charts (matplotlib, object-oriented API on the Agg canvas: no pyplot, no
global backend switch), and :func:`write_report`, the report with them.

Per suite: ``<suite>_ratios.png`` (a box plot of the ratio to optimal per planner), for a suite of
several sources ``<suite>_groups_ratio.png`` / ``_groups_time.png``, and for a suite of at most
``max_scene_bars`` scenes ``<suite>_length.png`` and ``<suite>_time.png``: bars of path length and time
per planner per scene, in the style of the M-Bug paper's Figs. 20-21.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from bugnav.bench.report import MAX_SCENE_BARS, ReportFiles
from bugnav.bench.report import write_report as write_report_text
from bugnav.bench.results import display_text
from bugnav.bench.stats import SuiteSummary, finite, sim_time

__all__ = ["write_report", "suite_charts", "ratio_boxplot", "scene_bars", "group_bars"]


def write_report(results: str | os.PathLike[str], out_dir: str | os.PathLike[str], *, charts: bool = True,
                 max_scene_bars: int = MAX_SCENE_BARS) -> ReportFiles:
    """The benchmark report of ``results`` in ``out_dir``: Markdown tables and (``charts``) PNG charts."""
    return write_report_text(results, out_dir, charts=suite_charts if charts else None,
                             max_scene_bars=max_scene_bars)


def suite_charts(s: SuiteSummary, out: Path, base: str, max_scene_bars: int) -> dict[str, str]:
    """Draw a suite's charts into ``out``: {kind: file name} of those drawn."""
    names: dict[str, str] = {}
    if ratio_boxplot(s, out / f"{base}_ratios.png"):
        names["ratios"] = f"{base}_ratios.png"
    if len(s.groups) > 1:
        for kind in ("ratio", "time"):
            if group_bars(s, out / f"{base}_groups_{kind}.png", kind):
                names[f"groups_{kind}"] = f"{base}_groups_{kind}.png"
    if len(s.scenes) <= max_scene_bars:
        for kind in ("length", "time"):
            if scene_bars(s, out / f"{base}_{kind}.png", kind):
                names[kind] = f"{base}_{kind}.png"
    return names


def _chart_text(text: Any) -> str:
    """Text from the results file on a chart: control characters escaped
    (:func:`~bugnav.bench.results.display_text`, the one helper of every renderer), ``$`` escaped so it
    is not read as mathtext (an unbalanced ``$`` made the chart, and so the report, fail), and a
    leading ``_`` kept visible (matplotlib leaves such labels out of a legend)."""
    t = display_text(text).replace("$", "\\$")
    return " " + t if t.startswith("_") else t


def _figure(width: float, height: float) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=100)
    FigureCanvasAgg(fig)
    return fig


def ratio_boxplot(s: SuiteSummary, path: Path) -> bool:
    """Box plot of path length / optimal per planner label (reached runs). False if nothing to plot."""
    rows = [p for p in s.planners.values() if p.ratios]
    if not rows:
        return False
    fig = _figure(max(6.0, 0.9 * len(rows) + 2), 4.5)
    ax = fig.add_subplot(1, 1, 1)
    ax.boxplot([p.ratios for p in rows], showfliers=True, whis=(5, 95))
    ax.set_xticks(range(1, len(rows) + 1), [_chart_text(p.label) for p in rows], rotation=30, ha="right")
    lo = min(min(p.ratios) for p in rows)
    hi = max(max(p.ratios) for p in rows)
    if lo > 0 and hi / lo > 20:
        ax.set_yscale("log")
    ax.axhline(1.0, color="0.5", lw=0.8, ls="--")
    ax.set_ylabel("path length / optimal")
    ax.set_title(f"{_chart_text(s.name)}: ratio to optimal (reached runs; whiskers 5-95%)")
    fig.tight_layout()
    fig.savefig(path)
    return True


def scene_bars(s: SuiteSummary, path: Path, kind: str) -> bool:
    """Grouped bars per scene, one bar per planner: path length (with the optimum) or time (the
    simulated time to the goal when every planner of the suite drives the vehicle, else wall time)."""
    labels = list(s.planners)
    simulated = bool(labels) and all(p.robot == "vehicle" for p in s.planners.values())
    series: list[tuple[str, list[float]]] = []
    for lab in labels:
        vals = []
        for sc in s.scenes:
            rec = s.per_scene.get(sc, {}).get(lab)
            if rec is None:
                vals.append(math.nan)
            elif kind == "length":
                v = finite(rec.get("path_length"))
                vals.append(v if v is not None and rec.get("outcome") == "reached" else math.nan)
            elif simulated:
                v = sim_time(rec)
                vals.append(v if v is not None and rec.get("outcome") == "reached" else math.nan)
            else:
                v = finite(rec.get("wall_time"))
                vals.append(1000.0 * v if v is not None else math.nan)
        series.append((lab, vals))
    if kind == "length":
        opt = []
        for sc in s.scenes:
            vals = [finite(r.get("optimal_length")) for r in s.per_scene.get(sc, {}).values()]
            opt.append(next((v for v in vals if v is not None), math.nan))
        series.insert(0, ("optimal", opt))
    if kind == "length":
        what, ylabel = "distance to reach the goal (bars absent: not reached)", "path length"
    elif simulated:
        what, ylabel = "time to reach the goal", "simulated time (s)"
    else:
        what, ylabel = "time per run", "time per run (ms)"
    return _grouped_bars(s.scenes, series, ylabel, f"{_chart_text(s.name)}: {what} per scene", path)


def group_bars(s: SuiteSummary, path: Path, kind: str) -> bool:
    """Grouped bars per source, one bar per planner: mean ratio to optimal or mean time per run."""
    series = []
    for lab in s.planners:
        vals = []
        for g in s.groups:
            p = s.by_group[g].get(lab)
            v = None if p is None else (p.ratio_mean if kind == "ratio" else p.time_mean_ms)
            vals.append(math.nan if v is None else v)
        series.append((lab, vals))
    ylabel = "mean path length / optimal" if kind == "ratio" else "mean time per run (ms)"
    what = "mean ratio to optimal" if kind == "ratio" else "mean time per run"
    return _grouped_bars(list(s.groups), series, ylabel, f"{_chart_text(s.name)}: {what} per source", path)


def _grouped_bars(categories: Sequence[str], series: Sequence[tuple[str, Sequence[float]]], ylabel: str,
                  title: str, path: Path) -> bool:
    """Bars in groups (one group per category, one bar per series, as in the M-Bug paper's Figs.
    20-21). NaN values draw no bar. False if there is nothing to draw."""
    keep = [k for k in range(len(categories)) if any(not math.isnan(vs[k]) for _, vs in series)]
    if not keep:
        return False
    categories = [categories[k] for k in keep]
    series = [(lab, [vs[k] for k in keep]) for lab, vs in series]
    n = len(series)
    width = 0.8 / n
    fig = _figure(min(16.0, max(6.0, 0.22 * n * len(categories) + 2)), 4.8)
    ax = fig.add_subplot(1, 1, 1)
    vals_all = [v for _, vs in series for v in vs if not math.isnan(v) and v > 0]
    if vals_all and max(vals_all) / min(vals_all) > 50:
        ax.set_yscale("log")
    for i, (lab, vals) in enumerate(series):
        xs = [k + (i - (n - 1) / 2) * width for k in range(len(categories))]
        kw = {"color": "0.35"} if lab == "optimal" else {}
        ax.bar(xs, [0.0 if math.isnan(v) else v for v in vals], width=width, label=_chart_text(lab), **kw)
    if ax.get_yscale() == "log":
        ax.set_ylim(bottom=0.8 * min(vals_all))
    ax.set_xticks(range(len(categories)), [_chart_text(c) for c in categories], rotation=35, ha="right",
                  fontsize=8)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=min(5, n), loc="best")
    fig.tight_layout()
    fig.savefig(path)
    return True
