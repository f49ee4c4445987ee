"""Figures of the M-Bug experiment (:mod:`bugnav.bench.experiments.mbug`): one panel per planner per
environment (small multiples, the run pictures' conventions of :mod:`bugnav.viz.plot`), and bar charts
of distance and time per planner per environment (like the paper's Figs. 20 and 21).

Drawn from the plain data of an :class:`~bugnav.bench.experiments.mbug.Experiment` on the Agg canvas (no
pyplot). The first run of each cell (the first seed) is the one drawn.
"""

from __future__ import annotations

import os
import textwrap
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bugnav.bench.experiments.mbug import LABELS, Experiment
from bugnav.bench.experiments.mbug_paper import paper_env
from bugnav.sim.result import Result
from bugnav.viz.plot import planner_color, plot_runs_grid, save

OPT_POINT_COLOR = "#111111"
OPT_DISK_COLOR = "#000000"


def _figure(figsize: tuple[float, float], dpi: int, ncols: int = 1):
    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(1, ncols, k + 1) for k in range(ncols)]
    return fig, axes


def _color(planner: str, k: int) -> str:
    return planner_color(planner, k)


def _as_result(rec, scene) -> Result:
    """A run record of the experiment as the :class:`~bugnav.sim.result.Result` the run pictures draw."""
    return Result(planner=rec.planner, scene=scene.name, outcome=rec.outcome, path=list(rec.path),
                  path_length=rec.path_length, hit_points=list(rec.hit_points),
                  leave_points=list(rec.leave_points), D=scene.D, bound=None, universal_lower_bound=None,
                  wall_time=rec.wall_time, reason=rec.reason, extra={"sim_time": rec.sim_time})


def plot_environment(exp: Experiment, env: str, out: str | os.PathLike | None = None,
                     figsize: tuple[float, float] | None = None, dpi: int = 100):
    """One environment as small multiples: one panel per planner (its first seed's run), every panel
    the same view and scale, titled with the planner, the outcome and the length (and why a run that
    did not reach T ended), each with the point optimum (thin black) and the disk optimum (dotted) -
    :func:`bugnav.viz.plot.plot_runs_grid`, the run pictures' conventions (an unreached run ends with
    an X; labels never overlap; one legend under the panels). Returns the Figure."""
    info = next(e for e in exp.envs if e.index == env)
    results = [_as_result(exp.cell(p, env).runs[0], info.scene) for p in exp.planners]
    overlays = []
    if info.optimal_point_path:
        overlays.append((info.optimal_point_path, {"color": OPT_POINT_COLOR, "linewidth": 0.7,
                                                   "label": f"optimum (point): {info.optimal_point:.2f} m"}))
    if info.optimal_disk_path:
        overlays.append((info.optimal_disk_path, {
            "color": OPT_DISK_COLOR, "linewidth": 1.1, "linestyle": (0, (1, 1.5)),
            "label": f"optimum (disk r={info.disk_radius:g} m): {info.optimal_disk:.2f} m"}))
    desc = str(info.scene.meta.get("description", "")) if info.scene.meta else ""
    short = textwrap.wrap(desc.split(":", 1)[-1].strip(), width=60, max_lines=3, placeholder=" ...")
    title = "\n".join([f"Environment {env} ({info.scene.name}), seed {exp.cell(exp.planners[0], env).runs[0].seed}",
                        *short])
    return plot_runs_grid(info.scene, results, out=out, title=title, figsize=figsize, dpi=dpi,
                          overlays=overlays)


def _bars(ax, exp: Experiment, attr: str, ylabel: str, refs: dict[str, float | None], ref_label: str,
          paper: dict[str, tuple[float, ...]] | None = None) -> None:
    envs = [e.index for e in exp.envs]
    n = len(exp.planners)
    width = 0.8 / max(n, 1)
    x = np.arange(len(envs), dtype=float)
    vals: list[float] = []
    for c in exp.cells.values():
        v = getattr(c, attr)
        if v is not None:
            vals.append(v)
    ref_vals = [v for v in refs.values() if v is not None]
    base = max(ref_vals) if ref_vals else (max(vals) if vals else 1.0)
    top = min(max(vals, default=base), 2.2 * base) * 1.1  # very long detours are clipped, and labelled
    for k, p in enumerate(exp.planners):
        xs = x - 0.4 + width * (k + 0.5)
        for j, i in enumerate(envs):
            c = exp.cell(p, i)
            v = getattr(c, attr)
            if v is None:
                ax.text(xs[j], top * 0.02, f"{c.runs[0].outcome}", rotation=90, ha="center", va="bottom",
                        fontsize=7, color=_color(p, k))
                continue
            ax.bar(xs[j], min(v, top), width=width * 0.92, color=_color(p, k), zorder=3,
                   label=LABELS[p] if j == 0 else None)
            if v > top:
                ax.text(xs[j], top * 0.985, f"{v:.0f}", rotation=90, ha="center", va="top", fontsize=7,
                        color="white", zorder=4)
        if all(getattr(exp.cell(p, i), attr) is None for i in envs):  # keep the legend entry
            ax.bar([], [], color=_color(p, k), label=LABELS[p])
    for j, i in enumerate(envs):
        r = refs.get(i)
        if r is not None:
            ax.hlines(r, x[j] - 0.45, x[j] + 0.45, colors=OPT_POINT_COLOR, linewidth=1.2, zorder=5,
                      label=ref_label if j == 0 else None)
    if paper:
        for m, (p, vals_p) in enumerate(paper.items()):
            marker = "os^"[m % 3]
            # over the bar of the same planner when it is in the experiment, else mid-group
            xp = x - 0.4 + width * (exp.planners.index(p) + 0.5) if p in exp.planners else x
            ax.plot(xp, [vals_p[paper_env(i) - 1] for i in envs], linestyle="none", marker=marker, markersize=6,
                    markerfacecolor="white", markeredgecolor=_color(p, 0), zorder=6,
                    label=f"{LABELS[p]} (paper)")
    ax.set_xticks(x, [f"env {i}" for i in envs])
    ax.set_ylim(0, top)
    ax.set_ylabel(ylabel)
    ax.grid(True, axis="y", linewidth=0.3, alpha=0.6, zorder=0)


def plot_bars(exp: Experiment, what: str = "distance", out: str | os.PathLike | None = None,
              figsize: tuple[float, float] = (10.0, 5.0), dpi: int = 100):
    """Bar chart of ``what`` ("distance": path length; "time": simulated time to the goal) per planner
    per environment. The distance chart marks the disk optimum and the paper's values (hollow markers);
    the time chart marks the disk optimum driven at v_max. Bars taller than the axis are clipped and
    labelled with their value; an unreached cell shows its outcome."""
    from bugnav.bench.experiments.mbug_paper import PAPER_PATH_LENGTHS

    fig, (ax,) = _figure(figsize, dpi)
    if what == "distance":
        refs = {e.index: e.optimal_disk for e in exp.envs}
        paper = {p: PAPER_PATH_LENGTHS[p] for p in ("mbug", "bug2", "vfh") if p in PAPER_PATH_LENGTHS}
        _bars(ax, exp, "length", "path length (m)", refs, "optimum (disk lower bound)", paper)
        ax.set_title("Distance to reach the goal per planner per environment", fontsize=10)
    elif what == "time":
        v_max = float((exp.settings.get("robot") or {}).get("v_max", 0.75))
        refs = {e.index: (e.optimal_disk / v_max if e.optimal_disk is not None else None) for e in exp.envs}
        _bars(ax, exp, "time", "simulated time (s)", refs, f"disk optimum at v_max = {v_max:g} m/s")
        ax.set_title("Time to reach the goal per planner per environment", fontsize=10)
    else:
        raise ValueError(f"plot_bars: what must be 'distance' or 'time', not {what!r}")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=5, fontsize=8, framealpha=0.9)
    if out is not None:
        save(fig, out)
    return fig


def write_figures(exp: Experiment, out: str | os.PathLike, dpi: int = 100) -> list[Path]:
    """``env<i>.png`` per environment, ``distance.png`` and ``time.png`` in the folder ``out``."""
    folder = Path(out)
    written: list[Path] = []
    for e in exp.envs:
        p = folder / f"env{e.index}.png"
        plot_environment(exp, e.index, out=p, dpi=dpi)
        written.append(p)
    for what in ("distance", "time"):
        p = folder / f"{what}.png"
        plot_bars(exp, what, out=p, dpi=dpi)
        written.append(p)
    return written
