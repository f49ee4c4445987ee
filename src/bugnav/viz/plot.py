"""Static figures of scenes and runs (matplotlib, Agg backend).

Figures are built on the Agg canvas directly (never through pyplot, so no global figure state and
no GUI backend). Only the viz layer imports matplotlib; the core (``bugnav.sim``, ``bugnav.robots``,
``bugnav.planners``) never does. Figures are drawn from plain data: a :class:`~bugnav.world.scene.Scene`
and one or more :class:`~bugnav.sim.result.Result`.

What every figure does, so that it stays readable on any scene:

* **the view** is the free area around S and T (:func:`view_extent`): the connected components of
  free space that hold S and T, plus the path(s); the outside of an enclosing frame (an imported
  map's border) is not shown;
* **paths are thin**: a path's width is a fixed fraction of the scene's mean corridor width on the
  page (:func:`corridor_width`), between :data:`LINE_MIN` and :data:`LINE_MAX` points, so a maze's
  corridors stay visible under it, and a scaled or shifted copy of a scene gives the same picture;
* **more than** :data:`MAX_OVERLAID` **runs** are drawn as small multiples, one panel per run
  (:func:`plot_runs_grid`); up to that many share one map, each a little thinner than the one below;
* **labels never overlap** (:mod:`bugnav.viz.labels`): S and T are always labelled (with a white
  halo, above the paths); a hit point H_i or leave point L_i is labelled only where the label fits
  next to its marker without covering another label or marker, and the ones left out are named in
  a caption under the map ("not labelled (crowded): H2-H14 near H1");
* **the legend is outside the map**, under it.

>>> from bugnav.world.scene import Scene
>>> from bugnav.sim.result import Result
>>> sc = Scene((0, 0), (10, 0), [[(4, -1), (6, -1), (6, 1), (4, 1)]], name="block")
>>> r = Result("bug2", "block", "reached", [(0, 0), (4, 0), (4, 1), (6, 1), (6, 0), (10, 0)], 12.0,
...            [(4, 0)], [(6, 0)], 10.0, 14.0, 10.0, 0.0)
>>> fig = plot_run(sc, r)
>>> sorted(t.get_text() for t in fig.axes[0].texts)
['H1', 'L1', 'S', 'T']
"""

from __future__ import annotations

import math
import os
import textwrap
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from matplotlib import patheffects
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.layout_engine import ConstrainedLayoutEngine
from matplotlib.lines import Line2D
from matplotlib.patches import PathPatch
from matplotlib.path import Path as MplPath
from matplotlib.ticker import FixedLocator, MaxNLocator, NullFormatter

from bugnav.errors import BugnavError
from bugnav.geometry.polygons import signed_area
from bugnav.sim.result import Result
from bugnav.viz import labels as lab
from bugnav.world.scene import Scene

OBSTACLE_FACE = "#9aa5b1"
OBSTACLE_EDGE = "#3e4c59"
START_COLOR = "#1b9e3e"
GOAL_COLOR = "#d62728"
HIT_COLOR = "#c2185b"
LEAVE_COLOR = "#1565c0"
M_LINE_COLOR = "#555555"
# Planner colours: stable per planner name so that every figure of the demo agrees.
PLANNER_COLORS = {
    "bug1": "#1f77b4", "bug2": "#ff7f0e", "alg1": "#2ca02c", "alg2": "#9467bd",
    "distbug": "#8c564b", "tangentbug": "#e377c2", "kbug": "#17becf", "pointbug": "#bcbd22",
    "bug0": "#7f7f7f", "mbug": "#d62728", "vfh": "#393b79", "vfh+": "#637939", "vfhplus": "#637939",
    "vfhstar": "#e6550d",
}
_FALLBACK = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"]

#: at most this many runs share one map; more are drawn one panel per run
MAX_OVERLAID = 3
#: a path is this fraction of the mean corridor width wide (on the page), within [LINE_MIN, LINE_MAX] pt
LINE_FRACTION = 0.1
LINE_MIN = 0.4
LINE_MAX = 1.5
#: width of one small-multiple panel, inches
PANEL_WIDTH = 3.4
#: obstacle outlines in the static plots (points; paths run along them, so they are lighter)
OBSTACLE_LINE = 0.6
OBSTACLE_OUTLINE = "#5f6b78"
#: a label's white outline (points), so that it reads on obstacles and paths alike
HALO = 3.0

_SIZE = {"S": 8.0, "T": 13.0, "H": 7.0, "L": 7.0, "X": 9.0}  # marker sizes, points (full panel)


def planner_color(name: str, index: int = 0) -> str:
    """The colour used for planner ``name`` (a fixed colour for the built-in planners)."""
    return PLANNER_COLORS.get(name.lower(), _FALLBACK[index % len(_FALLBACK)])


def obstacle_path(obstacle: Any) -> MplPath:
    """A compound matplotlib Path for one obstacle: the shell counter-clockwise, each hole clockwise.

    Opposite orientations make the holes empty under the non-zero fill rule that Agg uses.
    """
    verts: list[tuple[float, float]] = []
    codes: list[int] = []
    for k, ring in enumerate(obstacle.rings):
        pts = [tuple(map(float, p)) for p in ring]
        if len(pts) < 3:
            continue
        ccw = signed_area(pts) > 0
        if ccw == (k > 0):  # shells CCW, holes CW
            pts = pts[::-1]
        verts.extend(pts)
        verts.append(pts[0])
        codes.extend([MplPath.MOVETO] + [MplPath.LINETO] * (len(pts) - 1) + [MplPath.CLOSEPOLY])
    return MplPath(np.asarray(verts, dtype=float).reshape(-1, 2), codes)


def obstacles_path(obstacles: Sequence[Any]) -> MplPath:
    """Every obstacle in one compound Path (each as :func:`obstacle_path`: the obstacles are disjoint,
    so the non-zero fill rule fills exactly their interiors)."""
    paths = [obstacle_path(o) for o in obstacles]
    return MplPath.make_compound_path(*paths) if paths else MplPath(np.zeros((0, 2)))


def scene_extent(scene: Scene, paths: Iterable[Sequence[Sequence[float]]] = (), pad: float = 0.06):
    """(xmin, xmax, ymin, ymax) covering the whole scene and the given paths, padded by ``pad`` x size.

    (The static plots show less: :func:`view_extent`.)"""
    pts = [scene.start, scene.goal, *[p for o in scene.obstacles for p in o.shell]]
    for path in paths:
        pts.extend(tuple(p[:2]) for p in path)
    return _padded(np.asarray(pts, dtype=float), pad)


def _padded(a: np.ndarray, pad: float):
    xmin, ymin = a.min(axis=0)
    xmax, ymax = a.max(axis=0)
    size = max(xmax - xmin, ymax - ymin, 1e-9)
    m = pad * size
    return float(xmin - m), float(xmax + m), float(ymin - m), float(ymax + m)


@dataclass(frozen=True)
class FreeArea:
    """The free space a run can use: the connected components of free space that hold S and T.

    ``bounds`` (xmin, xmax, ymin, ymax) covers them and S and T (a component outside every obstacle is
    cut to the box round the scene's vertices); ``corridor`` is their mean width, 2 x area / perimeter
    (a corridor of width w and length l >> w gives w); ``reachable`` is the ground truth (S and T in one
    component). ``obstacles`` is a shapely STRtree of the obstacles (for the label placement)."""

    bounds: tuple[float, float, float, float]
    corridor: float
    reachable: bool
    obstacles: Any = field(default=None, repr=False, compare=False)


def free_area(scene: Scene) -> FreeArea:
    """The :class:`FreeArea` of a scene, from the obstacles' rings, without overlaying them.

    Obstacles are disjoint (validated), so the component of free space that holds a point p is bounded
    by the smallest obstacle hole that contains p (or is the outside, if none does) minus the filled
    shells of the outermost obstacles inside that hole: a disc minus disjoint discs is connected. Two
    points are in one component iff they have the same smallest enclosing hole. Linear in the number of
    vertices (plus an STRtree query), so a map with 10^5 vertices costs well under a second."""
    import shapely
    from shapely.geometry import Polygon

    pts = np.asarray(scene.points(), dtype=float)
    (x0, y0), (x1, y1) = pts.min(axis=0), pts.max(axis=0)
    obs = scene.obstacles
    filled = np.array([Polygon(o.shell) for o in obs], dtype=object)
    first = np.asarray([o.shell[0] for o in obs], dtype=float).reshape(-1, 2)
    holes = [Polygon(h) for o in obs for h in o.holes]
    hole_geoms = np.array(holes, dtype=object)

    def enclosing(p) -> int | None:
        """Index of the smallest hole containing p, or None."""
        if not holes:
            return None
        inside = np.flatnonzero(shapely.contains_xy(hole_geoms, float(p[0]), float(p[1])))
        return None if not len(inside) else int(min(inside, key=lambda k: holes[k].area))

    def component(h: int | None):
        """(outer ring polygon, filled shells of the outermost obstacles inside it)."""
        outer = holes[h] if h is not None else shapely.box(x0, y0, x1, y1)
        if not len(obs):
            return outer, []
        inside = np.flatnonzero(shapely.contains_xy(outer, first[:, 0], first[:, 1]))
        if h is None:  # the outside: every obstacle (the box is their bounding box)
            inside = np.arange(len(obs))
        shells = filled[inside]
        tree = shapely.STRtree(shells)
        nested, _ = tree.query(shapely.points(first[inside]), predicate="within")  # inside another shell
        top = np.setdiff1d(np.arange(len(inside)), nested)
        return outer, list(shells[top])

    hs, ht = enclosing(scene.start), enclosing(scene.goal)
    reach = hs == ht
    area = length = 0.0
    bx0, by0, bx1, by1 = [], [], [], []
    for h in dict.fromkeys((hs, ht)):
        outer, shells = component(h)
        area += outer.area - sum(g.area for g in shells)
        length += outer.length + sum(g.length for g in shells)
        a, b, c, d = outer.bounds
        bx0.append(a), by0.append(b), bx1.append(c), by1.append(d)
    (sx, sy), (tx, ty) = scene.start, scene.goal
    bounds = (float(min(*bx0, sx, tx)), float(max(*bx1, sx, tx)), float(min(*by0, sy, ty)),
              float(max(*by1, sy, ty)))
    span = max(x1 - x0, y1 - y0, 1e-9)
    corridor = 2.0 * area / length if area > 0 and length > 0 else span
    tree = shapely.STRtree([Polygon(o.shell, list(o.holes)) for o in obs]) if obs else None
    return FreeArea(bounds, float(corridor), reach, tree)


def view_extent(scene: Scene, paths: Iterable[Sequence[Sequence[float]]] = (), pad: float = 0.06,
                free: FreeArea | None = None):
    """(xmin, xmax, ymin, ymax) the static plots show: the free area around S and T (an imported
    map's outside is left out) and the given paths, padded by ``pad`` x size."""
    free = free_area(scene) if free is None else free
    xmin, xmax, ymin, ymax = free.bounds
    pts = [(xmin, ymin), (xmax, ymax)]
    for path in paths:
        pts.extend(tuple(p[:2]) for p in path)
    return _padded(np.asarray(pts, dtype=float), pad)


def corridor_width(scene: Scene) -> float:
    """The scene's mean corridor width (scene units): 2 x area / perimeter of its :func:`free_area`."""
    return free_area(scene).corridor


def _halo():
    return [patheffects.withStroke(linewidth=HALO, foreground="white")]


def draw_scene(ax, scene: Scene, m_line: bool = True, labels: bool = True) -> None:
    """Obstacles (filled, holes empty), S and T (marked and labelled) and the M-line (dashed S-T).

    ``labels`` puts S and T at fixed offsets; the static plots place them themselves (``labels=False``)."""
    if scene.obstacles:  # one compound patch: a map of thousands of obstacles draws as fast as one
        # add_artist, not add_patch: the limits are set by the callers, and add_patch would walk every
        # segment of a big map to update them (seconds for 10^5 vertices)
        ax.add_artist(PathPatch(obstacles_path(scene.obstacles), facecolor=OBSTACLE_FACE,
                                edgecolor=OBSTACLE_EDGE, linewidth=1.0, zorder=1))
    (sx, sy), (tx, ty) = scene.start, scene.goal
    if m_line:
        ax.plot([sx, tx], [sy, ty], linestyle=(0, (5, 4)), color=M_LINE_COLOR, linewidth=0.9, zorder=2,
                label="M-line")
    ax.plot([sx], [sy], marker="o", markersize=_SIZE["S"], color=START_COLOR, markeredgecolor="black",
            zorder=6, linestyle="none", label="S (start)")
    ax.plot([tx], [ty], marker="*", markersize=_SIZE["T"], color=GOAL_COLOR, markeredgecolor="black",
            zorder=6, linestyle="none", label="T (goal)")
    if labels:
        ax.annotate("S", (sx, sy), xytext=(-9, -13), textcoords="offset points", fontsize=11,
                    fontweight="bold", color=START_COLOR, zorder=7, path_effects=_halo())
        ax.annotate("T", (tx, ty), xytext=(6, 5), textcoords="offset points", fontsize=11,
                    fontweight="bold", color=GOAL_COLOR, zorder=7, path_effects=_halo())


# The animations (bugnav.viz.animate) leave out an H_i (or L_i) label closer than this fraction of the
# scene's size to an earlier label of the same kind; the static plots place labels by their size on
# the page instead (bugnav.viz.labels).
LABEL_SPACING = 0.03


def spaced(points, min_dist: float) -> list[bool]:
    """For each point, in order: True if it is at least ``min_dist`` from every earlier kept point."""
    kept: list[tuple[float, float]] = []
    out = []
    for x, y in points:
        ok = all(math.hypot(x - a, y - b) >= min_dist for a, b in kept)
        if ok:
            kept.append((x, y))
        out.append(ok)
    return out


def label_spacing(scene: Scene, paths=()) -> float:
    xmin, xmax, ymin, ymax = scene_extent(scene, paths, pad=0.0)
    return LABEL_SPACING * max(xmax - xmin, ymax - ymin)


def _fmt(x: float | None, nd: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if x != 0 and (abs(x) >= 1e7 or abs(x) < 1e-3):
        return f"{x:.{nd}g}"
    return f"{x:.{nd}f}"


def run_label(result: Result) -> str:
    """'bug2 (left): reached, L=12.000' - the legend entry (or panel title) of a run."""
    d = f" ({result.direction})" if result.direction else ""
    return f"{result.planner}{d}: {result.outcome}, L={_fmt(result.path_length)}"


def run_title(scene: Scene, results: Sequence[Result]) -> str:
    if len(results) == 1:
        r = results[0]
        d = f" ({r.direction})" if r.direction else ""
        t = f"{scene.name}: {r.planner}{d} - {r.outcome}, length {_fmt(r.path_length)}"
        if r.bound is not None:
            t += f" (bound {_fmt(r.bound)})"
        if r.reason:
            t += "\n" + textwrap.shorten(r.reason, 110, placeholder=" ...")
        return t
    counts: dict[str, int] = {}
    for r in results:
        counts[r.outcome] = counts.get(r.outcome, 0) + 1
    summary = ", ".join(f"{k} x{v}" for k, v in counts.items())
    return f"{scene.name}: {len(results)} runs - {summary}"


def draw_path(ax, result: Result, color: str, label: str | None = None, linewidth: float = LINE_MAX,
              end_size: float = _SIZE["X"]):
    """The path as a line; a run that did not reach T ends with an X. Returns the line (or None)."""
    if not result.path:
        return None
    p = np.asarray([q[:2] for q in result.path], dtype=float)
    (line,) = ax.plot(p[:, 0], p[:, 1], color=color, linewidth=linewidth, zorder=4, label=label,
                      solid_joinstyle="round", solid_capstyle="round")
    if result.outcome != "reached":  # where the run ended
        ax.plot([p[-1, 0]], [p[-1, 1]], marker="X", markersize=end_size, color=color,
                markeredgecolor="black", linestyle="none", zorder=7, label="_end")
    return line


# --- one map: its scene, paths, markers and labels ---------------------------------------------------


@dataclass
class _Label:
    text: str
    xy: tuple[float, float]
    color: str
    fontsize: float
    gap: float  # points between the anchor and the label (clear of the marker)
    forced: bool
    key: Any  # ('S',) / ('T',) / (kind, index)


@dataclass
class _Map:
    """One map axes: what it draws and how its labels are placed (after each layout)."""

    ax: Any
    scene: Scene
    free: FreeArea
    scale: float = 1.0  # marker and label size factor (small multiples are smaller)
    lines: list[tuple[Any, float]] = field(default_factory=list)  # (line, width multiple)
    markers: list[tuple[tuple[float, float], float]] = field(default_factory=list)  # (xy, size pt)
    labels: list[_Label] = field(default_factory=list)
    placed: list[Any] = field(default_factory=list)  # the label artists of the last placement
    dropped: list[Any] = field(default_factory=list)  # keys of the labels left out
    caption: str = ""

    def add_marker(self, xy, size: float) -> None:
        self.markers.append(((float(xy[0]), float(xy[1])), size))

    def add_label(self, text: str, xy, color: str, fontsize: float, marker_size: float, forced: bool,
                  key: Any) -> None:
        self.labels.append(_Label(text, (float(xy[0]), float(xy[1])), color, fontsize * self.scale,
                                  marker_size / 2 + 1.5, forced, key))

    def line_width(self) -> float:
        """The base path width (points) for this map's current size on the page."""
        x0, x1 = self.ax.get_xlim()
        fig = self.ax.get_figure()
        pt_per_unit = self.ax.bbox.width / max(x1 - x0, 1e-300) * 72.0 / fig.dpi
        return float(np.clip(LINE_FRACTION * self.free.corridor * pt_per_unit, LINE_MIN, LINE_MAX))

    def place(self, renderer) -> None:
        """Scale the lines to the page and place the labels (the layout must be final)."""
        base = self.line_width()
        for line, k in self.lines:
            line.set_linewidth(base * k)
        for a in self.placed:
            a.remove()
        self.placed = []
        if not self.labels:
            self.dropped, self.caption = [], ""
            return
        ax, fig = self.ax, self.ax.get_figure()
        px = fig.dpi / 72.0
        to_px = ax.transData.transform
        bb = ax.bbox
        bounds = lab.Box(bb.x0 + 1, bb.y0 + 1, bb.x1 - 1, bb.y1 - 1)
        blocked = []
        for xy, size in self.markers:
            (cx, cy), h = to_px(xy), size * self.scale * px / 2
            blocked.append(lab.Box(cx - h, cy - h, cx + h, cy + h))
        arts, anchors, sizes, gaps = [], [], [], []
        for lb in self.labels:
            a = ax.annotate(lb.text, lb.xy, xytext=(0, 0), textcoords="offset points", fontsize=lb.fontsize,
                            fontweight="bold", color=lb.color, zorder=20, ha="left", va="bottom",
                            path_effects=_halo(), annotation_clip=False)
            a.set_in_layout(False)
            e = a.get_window_extent(renderer)
            halo = HALO / 2 * px
            arts.append(a)
            anchors.append(tuple(to_px(lb.xy)))
            sizes.append((e.width + 2 * halo, e.height + 2 * halo))
            gaps.append(lb.gap * self.scale * px)
        choice = lab.place(anchors, sizes, gaps, blocked, bounds, [lb.forced for lb in self.labels],
                           self._on_obstacle())
        ha = {1: "left", -1: "right", 0: "center"}
        va = {1: "bottom", -1: "top", 0: "center"}
        halo_pt = HALO / 2
        self.dropped = []
        kept: list[_Label] = []
        for a, lb, c in zip(arts, self.labels, choice, strict=True):
            if c is None:
                a.remove()
                self.dropped.append(lb.key)
                continue
            dx, dy = lab.CANDIDATES[c]
            g = lb.gap * self.scale + halo_pt  # the text inside its haloed box
            a.set_position((dx * g, dy * g))
            a.set_horizontalalignment(ha[dx])
            a.set_verticalalignment(va[dy])
            self.placed.append(a)
            kept.append(lb)
        self.caption = self._caption(kept)

    def _on_obstacle(self):
        """A label box is poor if more than a quarter of it lies on obstacles."""
        tree = self.free.obstacles
        if tree is None:
            return None
        import shapely

        inv = self.ax.transData.inverted()
        geoms = tree.geometries

        def poor(b: lab.Box) -> bool:
            (x0, y0), (x1, y1) = inv.transform([(b.x0, b.y0), (b.x1, b.y1)])
            box = shapely.box(min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1))
            hit = tree.query(box, predicate="intersects")
            covered = sum(shapely.intersection(geoms[k], box).area for k in hit)
            return covered > 0.25 * box.area

        return poor

    def _caption(self, kept: list[_Label]) -> str:
        if not self.dropped:
            return ""
        by_key = {lb.key: lb for lb in self.labels}
        nearest = {}
        for key in self.dropped:
            x, y = by_key[key].xy
            best = min(kept, key=lambda k: math.hypot(k.xy[0] - x, k.xy[1] - y))
            nearest[key] = best.key if len(best.key) == 2 else best.text
        return lab.crowded_caption(self.dropped, nearest)


def _finish(fig, maps: list[_Map], own_layout: bool) -> None:
    """Lay the figure out, then scale lines and place labels on the final layout.

    A caption of labels left out goes under its map (as the axes' x label, wrapped to the map's
    width), which changes the layout, which may change what fits. Each caption is padded to the most
    lines it has needed so far, so the layout only ever shrinks the map and the loop ends as soon as no
    caption needs a new line; then the layout is frozen, so that the saved picture is the one the
    labels were placed on."""
    canvas = fig.canvas if hasattr(fig.canvas, "get_renderer") else FigureCanvasAgg(fig)
    reserved = [0] * len(maps)
    for _ in range(8):
        canvas.draw()
        grown = False
        for k, m in enumerate(maps):
            m.place(canvas.get_renderer())
            lines = _wrap(m.caption, m.ax)
            if len(lines) > reserved[k]:
                reserved[k] = len(lines)
                grown = True
            m.ax.set_xlabel("\n".join(lines + [" "] * (reserved[k] - len(lines))), fontsize=CAPTION_SIZE,
                            color="#333333")
        if not grown or not own_layout:
            break
    if own_layout:
        if grown:  # not settled after all the rounds (not seen): lay out once more and place on that
            canvas.draw()
            for k, m in enumerate(maps):
                m.place(canvas.get_renderer())
                lines = _wrap(m.caption, m.ax)
                m.ax.set_xlabel("\n".join(lines + [" "] * (reserved[k] - len(lines))), fontsize=CAPTION_SIZE,
                                color="#333333")
        fig.set_layout_engine("none")  # what the labels were placed on is what is saved


#: the caption's font size (points)
CAPTION_SIZE = 8.0


def _wrap(caption: str, ax) -> list[str]:
    """The caption's lines, wrapped to the map's width (so that it never widens the layout)."""
    if not caption:
        return []
    px = CAPTION_SIZE * ax.get_figure().dpi / 72.0
    chars = max(30, int(ax.bbox.width / (0.62 * px)))
    return textwrap.wrap(caption, chars, break_on_hyphens=False)


def _new_figure(figsize: tuple[float, float], dpi: int):
    # no pyplot: no global figure state. The layout keeps 2.5 % clear at the top: matplotlib's own
    # margin lets a title's top cross the edge by a pixel or two (tests/viz/readable.py checks)
    engine = ConstrainedLayoutEngine(h_pad=0.06, w_pad=0.06, rect=(0, 0, 1, 0.975))
    fig = Figure(figsize=figsize, dpi=dpi, layout=engine)
    FigureCanvasAgg(fig)
    return fig


def _setup_map(ax, scene: Scene, extent, scale: float = 1.0, ticks: float = 9.0) -> _Map:
    draw_scene(ax, scene, labels=False)
    xmin, xmax, ymin, ymax = extent
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal", adjustable="box")
    ax.grid(True, linewidth=0.3, alpha=0.5)
    ax.tick_params(labelsize=ticks)
    for ln in ax.get_lines():
        if ln.get_label() in ("S (start)", "T (goal)"):
            ln.set_markersize(ln.get_markersize() * scale)
    for patch in ax.patches:  # obstacle outlines thinner than the paths that follow them
        patch.set_linewidth(OBSTACLE_LINE * scale)
        patch.set_edgecolor(OBSTACLE_OUTLINE)
    return ax


def _map(ax, scene: Scene, free: FreeArea, extent, scale: float = 1.0, ticks: float = 9.0) -> _Map:
    _setup_map(ax, scene, extent, scale, ticks)
    m = _Map(ax, scene, free, scale)
    m.add_marker(scene.start, _SIZE["S"])
    m.add_marker(scene.goal, _SIZE["T"])
    m.add_label("S", scene.start, START_COLOR, 11, _SIZE["S"], True, ("S",))
    m.add_label("T", scene.goal, GOAL_COLOR, 11, _SIZE["T"], True, ("T",))
    return m


def _legend_handles(ax, extra: Sequence[Any] = ()) -> list[Any]:
    by_label = {ln.get_label(): ln for ln in ax.get_lines()}
    hs = [*extra, by_label.get("M-line"), by_label.get("S (start)"), by_label.get("T (goal)")]
    return [h for h in hs if h is not None]


def _proxy(marker: str, color: str, label: str, size: float = 7.0) -> Line2D:
    return Line2D([], [], marker=marker, markersize=size, color=color, markeredgecolor="black",
                  linestyle="none", label=label)


def _outside_legend(fig, ax, handles, own_layout: bool, ncol: int | None = None) -> None:
    if not handles:
        return
    ncol = ncol or min(len(handles), 3)
    if own_layout:
        fig.legend(handles=handles, loc="outside lower center", ncol=ncol, fontsize=8, framealpha=0.9)
    else:  # a caller's axes: under it, outside the map
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=ncol, fontsize=8,
                  framealpha=0.9)


def plot_run(scene: Scene, result_or_results: Result | Sequence[Result], ax=None,
             out: str | os.PathLike | None = None, title: str | None = None,
             figsize: tuple[float, float] | None = None, dpi: int = 100, events: bool | None = None,
             legend: bool = True):
    """Draw a scene and one run, or several (one colour per planner).

    Draws the obstacles (holes empty), S and T, the M-line, the path(s), and for a single run its
    hit points H_i and leave points L_i labelled H1, L1, ... where the labels fit (the others are
    named in a caption under the map); the title carries the outcome and the length. ``events``
    forces the H_i/L_i markers and labels on or off (default: on for a single run only). Up to
    :data:`MAX_OVERLAID` runs share one map; more are drawn one panel per run
    (:func:`plot_runs_grid`) unless ``ax`` is given. If ``ax`` is given the figure is drawn into it;
    if ``out`` is given the figure is saved there (PNG, ``figsize`` x ``dpi`` pixels; default
    8 x 6 inches for one map). Returns the matplotlib Figure.
    """
    results = [result_or_results] if isinstance(result_or_results, Result) else list(result_or_results)
    if ax is None and len(results) > MAX_OVERLAID:
        return plot_runs_grid(scene, results, out=out, title=title, figsize=figsize, dpi=dpi, legend=legend)
    own = ax is None
    if own:
        fig = _new_figure(figsize or (8.0, 6.0), dpi)
        ax = fig.add_subplot(1, 1, 1)
    else:
        fig = ax.get_figure()
    free = free_area(scene)
    m = _map(ax, scene, free, view_extent(scene, [r.path for r in results], free=free))
    n = len(results)
    handles = []
    for i, r in enumerate(results):
        # runs often share stretches of path: the first is drawn widest, so each stays visible
        line = draw_path(ax, r, planner_color(r.planner, i), label=run_label(r))
        if line is not None:
            m.lines.append((line, float(n - i)))
            handles.append(line)
            if r.outcome != "reached":
                m.add_marker(r.path[-1], _SIZE["X"])
    if any(r.outcome != "reached" and r.path for r in results):
        handles.append(_proxy("X", "#bbbbbb", "run ended here (T not reached)"))
    if events if events is not None else n == 1:
        for r in results:
            _draw_events(m, r)
        if any(r.hit_points for r in results):
            handles.append(_proxy("v", HIT_COLOR, "H_i: hit point"))
        if any(r.leave_points for r in results):
            handles.append(_proxy("^", LEAVE_COLOR, "L_i: leave point"))
    ax.set_title(title if title is not None else run_title(scene, results), fontsize=10)
    if legend:
        _outside_legend(fig, ax, _legend_handles(ax, handles), own)
    _finish(fig, [m], own)
    if out is not None:
        save(fig, out)
    return fig


def _draw_events(m: _Map, result: Result) -> None:
    """H_i and L_i markers, and their labels (placed later), in the order the run met them."""
    pts = {"H": [tuple(p[:2]) for p in result.hit_points], "L": [tuple(p[:2]) for p in result.leave_points]}
    for kind, marker, color in (("H", "v", HIT_COLOR), ("L", "^", LEAVE_COLOR)):
        if pts[kind]:
            a = np.asarray(pts[kind], dtype=float)
            m.ax.plot(a[:, 0], a[:, 1], marker=marker, markersize=_SIZE[kind], color=color,
                      markeredgecolor="black", linestyle="none", zorder=8, label=f"_{kind}")
            for p in pts[kind]:
                m.add_marker(p, _SIZE[kind])
    # labels in meeting order: H1, L1, H2, L2, ...
    for i in range(max(len(pts["H"]), len(pts["L"]))):
        for kind, color in (("H", HIT_COLOR), ("L", LEAVE_COLOR)):
            if i < len(pts[kind]):
                m.add_label(f"{kind}{i + 1}", pts[kind][i], color, 9, _SIZE[kind], False, (kind, i + 1))


def grid_shape(n: int, aspect: float) -> tuple[int, int]:
    """(rows, columns) of small multiples for ``n`` panels of height/width ``aspect``: about square
    overall, never an empty row."""
    best = None
    for cols in range(1, n + 1):
        rows = math.ceil(n / cols)
        if (rows - 1) * cols >= n:
            continue
        shape = (rows * aspect) / cols  # overall height / width
        score = abs(math.log(shape / 0.9)) + 0.15 * (rows * cols - n)
        if best is None or score < best[0]:
            best = (score, rows, cols)
    return best[1], best[2]


def plot_runs_grid(scene: Scene, results: Sequence[Result], out: str | os.PathLike | None = None,
                   title: str | None = None, figsize: tuple[float, float] | None = None, dpi: int = 100,
                   legend: bool = True, overlays: Sequence[tuple[Sequence[Sequence[float]], dict[str, Any]]] = ()):
    """Small multiples: one panel per run (same view, same scale), titled with the run's planner,
    outcome and length; one legend for all, under the panels. ``overlays``: (path, matplotlib line
    keywords, with its ``label``) drawn in every panel under the run (e.g. an optimum), and named once
    in the legend. Returns the Figure."""
    results = list(results)
    n = max(len(results), 1)
    free = free_area(scene)
    extent = view_extent(scene, [r.path for r in results] + [q for q, _ in overlays], free=free)
    aspect = float(np.clip((extent[3] - extent[2]) / max(extent[1] - extent[0], 1e-300), 0.35, 2.5))
    rows, cols = grid_shape(n, aspect)
    if figsize is None:
        figsize = (cols * PANEL_WIDTH + 0.3, rows * (PANEL_WIDTH * aspect * 0.92 + 0.55) + 1.0)
    fig = _new_figure(figsize, dpi)
    axes = fig.subplots(rows, cols, squeeze=False)
    # one set of ticks for all panels, numbered on the outer ones only (fixed: cheap to draw)
    xt = [v for v in MaxNLocator(5).tick_values(extent[0], extent[1]) if extent[0] <= v <= extent[1]]
    yt = [v for v in MaxNLocator(5).tick_values(extent[2], extent[3]) if extent[2] <= v <= extent[3]]
    maps = []
    for k, ax in enumerate(axes.flat):
        if k >= len(results):
            ax.remove()
            continue
        r = results[k]
        m = _map(ax, scene, free, extent, scale=0.8, ticks=7.0)
        ax.xaxis.set_major_locator(FixedLocator(xt))
        ax.yaxis.set_major_locator(FixedLocator(yt))
        if k + cols < len(results):  # a panel below: no numbers
            ax.xaxis.set_major_formatter(NullFormatter())
        if k % cols:
            ax.yaxis.set_major_formatter(NullFormatter())
        for q, style in overlays:
            a = np.asarray([p[:2] for p in q], dtype=float)
            if len(a):
                ax.plot(a[:, 0], a[:, 1], zorder=3, **style)
        line = draw_path(ax, r, planner_color(r.planner, k), label=run_label(r), end_size=_SIZE["X"] * 0.8)
        if line is not None:
            m.lines.append((line, 1.0))
            if r.outcome != "reached":
                m.add_marker(r.path[-1], _SIZE["X"])
        t = run_label(r)
        if r.reason:
            t += "\n" + textwrap.shorten(r.reason, 55, placeholder=" ...")
        ax.set_title(t, fontsize=8.5, color=planner_color(r.planner, k))
        maps.append(m)
    fig.suptitle(title if title is not None else run_title(scene, results), fontsize=11)
    if legend and maps:
        names = {style.get("label") for _, style in overlays}
        handles = [ln for ln in maps[0].ax.get_lines() if ln.get_label() in names] + _legend_handles(maps[0].ax)
        if any(r.outcome != "reached" and r.path for r in results):
            handles.append(_proxy("X", "#bbbbbb", "run ended here (T not reached)"))
        _outside_legend(fig, maps[0].ax, handles, True, ncol=min(len(handles), 3) if overlays else len(handles))
    _finish(fig, maps, True)
    if out is not None:
        save(fig, out)
    return fig


def plot_scene_comparison(scene: Scene, results: Sequence[Result], out: str | os.PathLike | None = None,
                          figsize: tuple[float, float] | None = None, dpi: int = 100):
    """Every planner's path on one scene (the demo's picture of a scene): one map for up to
    :data:`MAX_OVERLAID` runs, else one panel per run; saved to ``out`` if given."""
    return plot_run(scene, list(results), out=out, figsize=figsize, dpi=dpi, events=False)


def scene_title(scene: Scene, free: FreeArea) -> str:
    n_vertices = sum(len(r) for o in scene.obstacles for r in o.rings)
    verdict = "T reachable" if free.reachable else "T not reachable"
    return (f"{scene.name}: {len(scene.obstacles)} obstacle(s), {n_vertices} vertices, "
            f"|ST| = {_fmt(scene.D)}, {verdict}")


def plot_scene(scene: Scene, out: str | os.PathLike | None = None, title: str | None = None,
               figsize: tuple[float, float] = (8.0, 6.0), dpi: int = 100, free: FreeArea | None = None):
    """The scene alone (``bugnav show``): obstacles, S, T and the M-line, zoomed to the free area
    around S and T (:func:`view_extent`); the title gives the obstacle and vertex counts, |ST| and
    the ground truth. Saved to ``out`` if given; ``free`` is the scene's :func:`free_area` if the
    caller has it already. Returns the Figure."""
    fig = _new_figure(figsize, dpi)
    ax = fig.add_subplot(1, 1, 1)
    free = free_area(scene) if free is None else free
    m = _map(ax, scene, free, view_extent(scene, free=free))
    ax.set_title(title if title is not None else scene_title(scene, free), fontsize=10)
    _outside_legend(fig, ax, _legend_handles(ax), True)
    _finish(fig, [m], True)
    if out is not None:
        save(fig, out)
    return fig


def save(fig, out: str | os.PathLike) -> str:
    """Save a figure (the format follows the extension); creates the parent folder. Returns the path.

    A parent that exists but is not a folder is a one-line :class:`~bugnav.errors.BugnavError`."""
    out = os.fspath(out)
    parent = os.path.dirname(out)
    if parent:
        p = parent
        while p and not os.path.exists(p):
            p = os.path.dirname(p)
        if p and not os.path.isdir(p):
            raise BugnavError(f"{out}: cannot write there: {p} is a file, not a folder")
        os.makedirs(parent, exist_ok=True)
    fig.savefig(out)
    return out
