"""Animations of a run: GIF (Pillow) or MP4 (imageio + the ffmpeg of the imageio-ffmpeg wheel).

Each frame shows the obstacles, S, T and the M-line, the path so far, the robot (a disk with a heading
arrow for a vehicle, a dot for the point automaton), the LIDAR rays of the current scan when the
result carries scans, the hit points H_i and leave points L_i met so far, and - in a strip under the
map, never on it - the time, the distance travelled and the speed of the replay.

How long the video is (:func:`plan_frames`): a vehicle plays in real time, a point run in 10 s, and
either is sped up to last at most 30 s unless a ``speed`` or ``duration`` is given; ``max_frames`` caps
the frame count. Frames are drawn by blitting: the static scene is rendered once, and each frame
restores that background and draws only the moving artists onto the reused Agg canvas, then copies the
RGB buffer straight to a streaming writer (:class:`GifWriter`, or ffmpeg's pipe for MP4), so memory does
not grow with the number of frames.

What a Result may carry for the animation (all optional, in ``result.extra``; see docs/cli.md):

``robot``        ``"vehicle"`` or ``"point"``, or the vehicle's parameters (a mapping with ``radius``);
                 a vehicle is drawn as a disk with a heading arrow
``dt``           seconds between consecutive path samples (a vehicle's control step)
``times``        the time of every path sample (overrides ``dt``)
``headings``     the heading (radians, world frame) at every path sample
``poses``        ``[x, y, theta]`` at every path sample (headings are taken from it if no ``headings``)
``robot_radius`` the disk footprint's radius (else ``robot['radius']``)
``scans``        one LIDAR scan per path sample: ``(angles, distances)``; angles in radians relative to
                 the robot's heading (``scan_frame="world"`` for world angles); a distance that is not
                 finite or is at least ``lidar_range`` is no return
``scan_index``   the path sample of each scan, when scans were not recorded at every sample
``scan_frame``   ``"robot"`` (default) or ``"world"``
``lidar_range``  the LIDAR's maximum range (else ``lidar['max_range']``)

The point automaton has no clock: its frames sample the path uniformly by arc length, and the strip
shows the distance and the path length per second of video.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from bugnav.geometry.tolerance import Tolerance
from bugnav.sim.result import Result
from bugnav.viz.plot import (
    HIT_COLOR,
    LEAVE_COLOR,
    draw_scene,
    label_spacing,
    planner_color,
    scene_extent,
    spaced,
)
from bugnav.world.scene import Scene

RAY_COLOR = "#ff9800"
CLOCK_FONT = 9  # points


@dataclass(frozen=True)
class Animation:
    """What :func:`animate` wrote: ``frames`` frames at ``fps`` (``seconds`` from the first to the last),
    ``width`` x ``height`` pixels, showing the run at ``speed`` (see :class:`FramePlan`: simulated seconds
    or path length per second of video), why it was sped up (``capped``), and whether the fps was
    lowered (``fps_lowered``)."""

    out: str
    frames: int
    fps: float
    width: int
    height: int
    seconds: float = 0.0
    speed: float = 1.0
    span: float = 0.0
    vehicle: bool = False
    capped: str | None = None
    fps_lowered: bool = False

    def describe(self) -> str:
        """One line: frames, fps, length, speed, and why the speed or the fps is not the one asked for."""
        text = (f"{self.frames} frames at {self.fps:.3g} fps ({self.seconds:.1f} s), "
                f"{speed_text(self.speed, self.vehicle)}")
        what = f"{self.span:.1f} s simulated" if self.vehicle else f"path length {self.span:.4g}"
        if self.capped == "default":
            text += (f" ({what}: sped up to the {DEFAULT_MAX_SECONDS:g} s default cap; --speed, --duration or "
                     "--max-frames to change)")
        elif self.capped == "max_frames":
            text += f" ({what}: sped up to fit --max-frames {self.frames})"
        elif self.fps_lowered:
            text += f" ({what}: fps lowered to fit --max-frames {self.frames} in the duration)"
        return text


def speed_text(speed: float, vehicle: bool, short: bool = False) -> str:
    """``'2.5x real time'`` for a vehicle, ``'2.5 length units per second'`` (``short``: ``'2.5 length/s'``)
    for a point run."""
    if vehicle:
        return f"{speed:.3g}x real time"
    return f"{speed:.3g} length/s" if short else f"{speed:.3g} length units per second"


DEFAULT_MAX_SECONDS = 30.0
"""The default cap on the video's length, in seconds: a run that would last longer at its default speed
(real time for a vehicle) is sped up to fit; an explicit ``speed`` or ``duration`` is not capped."""

#: the most frames a video may have (an hour at 28 fps): more is an error, not an allocation failure
MAX_FRAMES = 100_000
POINT_DURATION = 10.0
"""A point run has no clock: by default its video lasts this many seconds at a constant path speed."""


@dataclass(frozen=True)
class FramePlan:
    """Where the robot is in each frame, and how the run's clock maps to the video's.

    pos: (F, 2) robot positions; heading: (F,) or None; sample: (F,) index of the last path sample
    at or before the frame; s: (F,) distance travelled; t: (F,) time; scan: (F,) scan index or -1.
    fps: the video's frames per second (lower than asked only when ``duration`` and ``max_frames``
    together need it); speed: simulated seconds (vehicle) or path length (point automaton) per second
    of video; span: the run's whole time (vehicle) or path length (point); vehicle: which of the two;
    capped: why the speed was raised above the one asked for - ``"default"`` (the 30 s default cap),
    ``"max_frames"`` - or None; fps_lowered: True when the fps was lowered to keep both ``duration``
    and ``max_frames``.
    """

    pos: np.ndarray
    heading: np.ndarray | None
    sample: np.ndarray
    s: np.ndarray
    t: np.ndarray
    scan: np.ndarray
    fps: float = 10.0
    speed: float = 1.0
    span: float = 0.0
    vehicle: bool = False
    capped: str | None = None
    fps_lowered: bool = False

    def __len__(self) -> int:
        return len(self.pos)

    @property
    def seconds(self) -> float:
        """The video's length from the first frame to the last, in seconds: (frames - 1) / fps."""
        return (len(self) - 1) / self.fps


def _positive(name: str, value: float | None) -> None:
    if value is not None and not (value > 0 and math.isfinite(value)):
        raise ValueError(f"{name} must be a positive number, not {value}")


def plan_frames(result: Result, fps: float = 10.0, duration: float | None = None, frames: int | None = None,
                speed: float | None = None, max_frames: int | None = None,
                max_seconds: float = DEFAULT_MAX_SECONDS) -> FramePlan:
    """Choose the frames of an animation.

    The run's progress is its clock for a vehicle (``extra['times']`` or ``extra['dt']``) and the
    distance along the path for the point automaton, which has no clock. The video shows it at a
    constant ``speed``: simulated seconds per second of video for a vehicle (1 = real time), path
    length per second of video for a point run. Frame k shows the run at ``min(k * speed / fps, span)``;
    the last frame is always the run's end. At most one of these sets the speed:

    * ``speed``: as given (never capped by ``max_seconds``);
    * ``duration``: the video lasts ``duration`` seconds (``round(duration * fps) + 1`` frames);
    * ``frames``: exactly that many frames;
    * none: a vehicle in real time, a point run in :data:`POINT_DURATION` seconds; when that would last
      longer than ``max_seconds``, sped up to last ``max_seconds`` (``capped == "default"``).

    ``max_frames`` caps the frame count whatever chose the speed: the speed is raised to fit
    (``capped == "max_frames"``), or, with ``duration``, the fps is lowered so that the video still lasts
    ``duration`` seconds (``fps_lowered``).

    A vehicle frame shows the latest path sample at or before its time; a point frame the position at
    its distance along the path (interpolated); a point run has no clock, its ``t`` is ``s``.
    """
    if sum(x is not None for x in (duration, frames, speed)) > 1:
        raise ValueError("give at most one of speed, duration and frames")
    _positive("fps", fps)
    _positive("duration", duration)
    _positive("speed", speed)
    _positive("max_seconds", max_seconds)
    for name, v in (("frames", frames), ("max_frames", max_frames)):
        if v is not None and (int(v) != v or v < 2):
            raise ValueError(f"{name} must be a whole number of at least 2, not {v}")
    path = np.asarray([p[:2] for p in result.path], dtype=float).reshape(-1, 2)
    if len(path) == 0:
        raise ValueError("result has an empty path: nothing to animate")
    cum = _cumlen(path)
    ex = result.extra or {}
    scan_of = _scan_lookup(result, len(path))
    headings = _headings(ex, len(path))
    vehicle = is_vehicle(result)
    if vehicle:
        if "times" in ex:
            times = np.asarray(ex["times"], dtype=float)
            if len(times) != len(path):
                raise ValueError(f"result.extra['times'] has {len(times)} values for {len(path)} path samples")
        else:
            times = np.arange(len(path)) * float(ex.get("dt", 0.1))
        span = float(times[-1] - times[0])
    else:
        span = float(cum[-1])

    capped = None
    fps_lowered = False
    if span <= 0:  # nothing moves: one frame (or the frames asked for), all the same
        k, n = 1.0, (int(frames) - 1 if frames is not None else 0)
    else:
        if speed is not None:
            k = float(speed)
        elif duration is not None:
            k = span / duration
        elif frames is not None:
            k = span * fps / (int(frames) - 1)
        else:
            k = 1.0 if vehicle else span / POINT_DURATION
            if span / k > max_seconds * (1 + 1e-12):
                k, capped = span / max_seconds, "default"
        # the number of frame intervals: the last frame may come early, at the run's end
        x = span * fps / k * (1 - 1e-12)
        n = max(1, math.ceil(x)) if x < 1e15 else 10**15  # too many (refused below), and never inf
        if frames is not None:
            n = int(frames) - 1
        if max_frames is not None and n + 1 > max_frames:
            n = int(max_frames) - 1
            if duration is not None:
                fps, fps_lowered = n / duration, True
            else:
                k, capped = span * fps / n, "max_frames"
    if n + 1 > MAX_FRAMES:  # before any allocation (--fps 1e9 asked numpy for 75 GiB)
        many = f"{float(n + 1):.3g}" if n < 10**15 else "more than 1e+15"
        raise ValueError(f"the video would have {many} frames, more than {MAX_FRAMES}: lower fps or duration, "
                         f"raise speed, or set max_frames")
    q = np.minimum(np.arange(n + 1) * (k / fps), span)
    q[-1] = span

    if vehicle:
        eps = 1e-9 * max(span, 1.0)
        idx = np.clip(np.searchsorted(times - times[0], q + eps, side="right") - 1, 0, len(path) - 1)
        if headings is None:  # heading from the direction of travel
            headings = np.zeros(len(path))
            if len(path) > 1:
                d = np.diff(path, axis=0)
                headings[:-1] = np.arctan2(d[:, 1], d[:, 0])
                headings[-1] = headings[-2]
        return FramePlan(path[idx], headings[idx], idx, cum[idx], times[idx], scan_of[idx], fps=fps, speed=k,
                         span=span, vehicle=True, capped=capped, fps_lowered=fps_lowered)
    s = q
    seg = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, max(len(path) - 2, 0))
    if len(path) == 1:
        pos = np.repeat(path, len(s), axis=0)
        seg = np.zeros(len(s), dtype=np.int64)
    else:
        L = cum[seg + 1] - cum[seg]
        u = np.where(L > 0, (s - cum[seg]) / np.where(L > 0, L, 1.0), 0.0)[:, None]
        pos = path[seg] + u * (path[seg + 1] - path[seg])
        # the last frame is the path's end exactly
        pos[-1] = path[-1]
    return FramePlan(pos, None, seg, s, s.copy(), scan_of[seg], fps=fps, speed=k, span=span,
                     vehicle=False, capped=capped, fps_lowered=fps_lowered)


def _cumlen(path: np.ndarray) -> np.ndarray:
    if len(path) < 2:
        return np.zeros(len(path))
    seg = np.hypot(np.diff(path[:, 0]), np.diff(path[:, 1]))
    return np.concatenate([[0.0], np.cumsum(seg)])


def is_vehicle(result: Result) -> bool:
    """A vehicle run: ``extra['robot']`` is ``"vehicle"`` or the robot's parameters (a mapping), or the
    result has a clock or headings (``dt``, ``times``, ``headings``, ``poses``)."""
    ex = result.extra or {}
    robot = ex.get("robot")
    if isinstance(robot, str):
        return robot == "vehicle"
    if isinstance(robot, dict):
        return True
    return any(k in ex for k in ("headings", "poses", "dt", "times"))


def _headings(ex: dict, n: int) -> np.ndarray | None:
    if "headings" in ex:
        h = np.asarray(ex["headings"], dtype=float)
        what = "headings"
    elif "poses" in ex:
        h = np.asarray(ex["poses"], dtype=float).reshape(-1, 3)[:, 2]
        what = "poses"
    else:
        return None
    if len(h) != n:
        raise ValueError(f"result.extra[{what!r}] has {len(h)} values for {n} path samples")
    return h


def robot_radius_of(result: Result) -> float | None:
    """``extra['robot_radius']``, else ``extra['robot']['radius']`` (the vehicle's parameters), else None."""
    ex = result.extra or {}
    if ex.get("robot_radius") is not None:
        return float(ex["robot_radius"])
    robot = ex.get("robot")
    if isinstance(robot, dict) and robot.get("radius") is not None:
        return float(robot["radius"])
    return None


def lidar_range_of(result: Result) -> float:
    """``extra['lidar_range']``, else ``extra['lidar']['max_range']``, else infinity."""
    ex = result.extra or {}
    if ex.get("lidar_range") is not None:
        return float(ex["lidar_range"])
    lidar = ex.get("lidar")
    if isinstance(lidar, dict) and lidar.get("max_range") is not None:
        return float(lidar["max_range"])
    return math.inf


def _scan_lookup(result: Result, n_samples: int) -> np.ndarray:
    """For each path sample, the index of the latest scan taken at or before it (-1 if none)."""
    ex = result.extra or {}
    scans = ex.get("scans")
    out = np.full(n_samples, -1, dtype=np.int64)
    if not scans:
        return out
    if "scan_index" in ex:
        idx = np.asarray(ex["scan_index"], dtype=np.int64)
    elif len(scans) == n_samples:
        idx = np.arange(n_samples)
    else:
        raise ValueError(f"result.extra['scans'] has {len(scans)} scans for {n_samples} path samples; "
                         "give extra['scan_index'] (the path sample of each scan)")
    for k, i in enumerate(idx):
        if 0 <= i < n_samples:
            out[i] = k
    # carry the latest scan forward to samples without one
    last = -1
    for i in range(n_samples):
        if out[i] >= 0:
            last = out[i]
        else:
            out[i] = last
    return out


def event_positions(scene: Scene, result: Result, points: list, kind: str) -> np.ndarray:
    """The distance along the path at which each H_i (kind 'hit') or L_i (kind 'leave') is met.

    Uses the run's events when they match the points one for one; otherwise finds each point on the
    path (the first segment, after the previous point's, within the scene's length tolerance of it;
    else the nearest segment).
    """
    path = np.asarray([p[:2] for p in result.path], dtype=float).reshape(-1, 2)
    cum = _cumlen(path)
    evs = [e for e in (result.events or []) if e.kind == kind]
    if len(evs) == len(points) and all(0 <= e.path_index < len(path) for e in evs):
        return np.array([cum[e.path_index] for e in evs], dtype=float)
    if len(path) < 2:
        return np.zeros(len(points))
    tol = Tolerance.for_points(scene.points()).length
    a, b = path[:-1], path[1:]
    ab = b - a
    ab2 = np.einsum("ij,ij->i", ab, ab)
    out = []
    j0 = 0
    for q in points:
        q = np.asarray(q[:2], dtype=float)
        u = np.clip(np.einsum("ij,ij->i", q - a[j0:], ab[j0:]) / np.where(ab2[j0:] > 0, ab2[j0:], 1.0), 0, 1)
        proj = a[j0:] + u[:, None] * ab[j0:]
        d = np.hypot(proj[:, 0] - q[0], proj[:, 1] - q[1])
        near = np.flatnonzero(d <= tol)
        k = int(near[0]) if len(near) else int(np.argmin(d))
        j = j0 + k
        out.append(cum[j] + u[k] * math.sqrt(ab2[j]))
        j0 = j
    return np.asarray(out, dtype=float)


class _Renderer:
    """One reused Agg figure; the static scene is drawn once and each frame is blitted over it."""

    def __init__(self, scene: Scene, result: Result, plan: FramePlan, size: tuple[int, int], dpi: int,
                 robot_radius: float | None):
        self.scene, self.result, self.plan = scene, result, plan
        w, h = size
        self.fig = Figure(figsize=(w / dpi, h / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        # a strip at the bottom for the clock: one line of CLOCK_FONT points with some air
        self._strip = min(0.3, 1.9 * CLOCK_FONT / 72 * dpi / h)
        self.fig.subplots_adjust(left=0.01, right=0.99, bottom=self._strip, top=0.93)
        ax = self.ax = self.fig.add_subplot(1, 1, 1)
        draw_scene(ax, scene)
        path = np.asarray([p[:2] for p in result.path], dtype=float).reshape(-1, 2)
        self.path = path
        xmin, xmax, ymin, ymax = scene_extent(scene, [path])
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(ymin, ymax)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xticks([])
        ax.set_yticks([])
        d = f" ({result.direction})" if result.direction else ""
        ax.set_title(f"{scene.name}: {result.planner}{d} - {result.outcome}, "
                     f"length {result.path_length:.3f}", fontsize=10)
        color = planner_color(result.planner)
        self.vehicle = is_vehicle(result)
        ex = result.extra or {}
        size_ref = max(xmax - xmin, ymax - ymin)
        r = robot_radius if robot_radius is not None else robot_radius_of(result)
        self.radius = float(r) if r is not None else 0.012 * size_ref
        self.scans = ex.get("scans") or []
        self.scan_world = ex.get("scan_frame", "robot") == "world"
        self.lidar_range = lidar_range_of(result)

        A = dict(animated=True)
        # all rays as one polyline broken by NaNs: one path to draw per frame instead of one per beam
        (self.rays,) = ax.plot([], [], color=RAY_COLOR, linewidth=0.5, alpha=0.45, zorder=3, **A)
        (self.ray_hits,) = ax.plot([], [], linestyle="none", marker=".", markersize=2.5, color="#e65100",
                                   zorder=3, **A)
        (self.trail,) = ax.plot([], [], color=color, linewidth=1.8, zorder=4, solid_joinstyle="round", **A)
        if self.vehicle:
            self.body = Circle((0, 0), self.radius, facecolor=color, edgecolor="black", linewidth=0.8,
                               alpha=0.85, zorder=10, **A)
            ax.add_patch(self.body)
            self.arrow = Polygon(np.zeros((3, 2)), closed=True, facecolor="white", edgecolor="black",
                                 linewidth=0.6, zorder=11, **A)
            ax.add_patch(self.arrow)
            self.dot = None
        else:
            (self.dot,) = ax.plot([], [], marker="o", markersize=7, color=color, markeredgecolor="black",
                                  linestyle="none", zorder=10, **A)
            self.body = self.arrow = None
        self.h_at = event_positions(scene, result, list(result.hit_points), "hit")
        self.l_at = event_positions(scene, result, list(result.leave_points), "leave")
        self.h_pts = np.asarray(result.hit_points, dtype=float).reshape(-1, 2)
        self.l_pts = np.asarray(result.leave_points, dtype=float).reshape(-1, 2)
        (self.h_mark,) = ax.plot([], [], marker="v", markersize=7, color=HIT_COLOR, markeredgecolor="black",
                                 linestyle="none", zorder=8, **A)
        (self.l_mark,) = ax.plot([], [], marker="^", markersize=7, color=LEAVE_COLOR, markeredgecolor="black",
                                 linestyle="none", zorder=8, **A)
        gap = label_spacing(scene, [path])  # crowded labels are left out, as in the static plots

        def labels(kind, pts, off, color):
            return [ax.annotate(f"{kind}{i}", tuple(p), xytext=off, textcoords="offset points", fontsize=9,
                                color=color, fontweight="bold", zorder=9, **A) if show else None
                    for i, (p, show) in enumerate(zip(pts, spaced(pts, gap), strict=True), 1)]

        self.h_text = labels("H", self.h_pts, (-14, 6), HIT_COLOR)
        self.l_text = labels("L", self.l_pts, (5, -13), LEAVE_COLOR)
        # the clock sits in a strip under the map, outside the axes: it never covers the scene
        self._speed = speed_text(plan.speed, plan.vehicle, short=True)
        self.clock = self.fig.text(0.012, self._strip, "", ha="left", va="top", fontsize=CLOCK_FONT,
                                   family="monospace", **A)
        # a smaller font if the widest text of the run would not fit the width
        self.clock.set_text(self._clock_text(float(np.max(plan.t)), float(np.max(plan.s))).replace(" ", "8"))
        wide = self.clock.get_window_extent(self.canvas.get_renderer()).width
        if wide > 0.97 * w:
            self.clock.set_fontsize(CLOCK_FONT * 0.97 * w / wide)
            wide = 0.97 * w
        self.clock.set_text("")
        self.canvas.draw()
        # just under the map as drawn (its aspect is fixed, so it may not fill its slot), inside the strip,
        # from the map's left edge unless that would push the text past the figure's right edge
        box = ax.get_position()
        self.clock.set_position((min(box.x0 + 0.004, 0.988 - wide / w), box.y0 - 0.25 * CLOCK_FONT / 72 * dpi / h))
        self.base = self.canvas.copy_from_bbox(self.fig.bbox)  # the static scene
        # H_i and L_i stay once met, so they are drawn into the background when they appear (each label
        # once per run, not once per frame); ``_events_on`` is what the current background holds
        self.background = self.base
        self._events_on = (np.zeros(len(self.h_pts), bool), np.zeros(len(self.l_pts), bool))
        self.width, self.height = (int(v) for v in self.canvas.get_width_height())
        self._eps = Tolerance.for_points(scene.points()).length

    def _clock_text(self, t: float, s: float) -> str:
        if self.vehicle:
            return f"t = {t:.2f} s   d = {s:.2f}   {self._speed}"
        return f"d = {s:.2f}   {self._speed}"

    def _events_background(self, h_on: np.ndarray, l_on: np.ndarray) -> None:
        """Make ``self.background`` the static scene plus the H_i/L_i markers and labels in the masks."""
        old_h, old_l = self._events_on
        if np.array_equal(h_on, old_h) and np.array_equal(l_on, old_l):
            return
        grows = not (np.any(old_h & ~h_on) or np.any(old_l & ~l_on))
        new_h, new_l = (h_on & ~old_h, l_on & ~old_l) if grows else (h_on, l_on)
        self.canvas.restore_region(self.background if grows else self.base)
        self.h_mark.set_data(self.h_pts[new_h, 0], self.h_pts[new_h, 1])
        self.l_mark.set_data(self.l_pts[new_l, 0], self.l_pts[new_l, 1])
        self.ax.draw_artist(self.h_mark)
        self.ax.draw_artist(self.l_mark)
        for t in [t for t, on in zip(self.h_text, new_h, strict=True) if on and t is not None] + \
                 [t for t, on in zip(self.l_text, new_l, strict=True) if on and t is not None]:
            self.ax.draw_artist(t)
        self.background = self.canvas.copy_from_bbox(self.fig.bbox)
        self._events_on = (h_on.copy(), l_on.copy())

    def _rays(self, f: int, x: float, y: float, heading: float) -> None:
        k = int(self.plan.scan[f])
        if k < 0 or k >= len(self.scans):
            self.rays.set_data([], [])
            self.ray_hits.set_data([], [])
            return
        angles, dist = self.scans[k]
        ang = np.asarray(angles, dtype=float)
        dist = np.asarray(dist, dtype=float)
        if not self.scan_world:
            ang = ang + heading
        hit = np.isfinite(dist) & (dist < self.lidar_range)
        reach = np.where(hit, dist, self.lidar_range if math.isfinite(self.lidar_range) else 0.0)
        ex, ey = x + reach * np.cos(ang), y + reach * np.sin(ang)
        keep = reach > 0
        m = int(keep.sum())
        xs = np.full((m, 3), np.nan)
        ys = np.full((m, 3), np.nan)
        xs[:, 0], ys[:, 0] = x, y
        xs[:, 1], ys[:, 1] = ex[keep], ey[keep]
        self.rays.set_data(xs.ravel(), ys.ravel())
        self.ray_hits.set_data(ex[hit], ey[hit])

    def frames(self) -> Iterator[np.ndarray]:
        """Every frame in order, each drawn when the next one is asked for (one image in memory)."""
        for f in range(len(self.plan)):
            yield self.frame(f)

    def frame(self, f: int) -> np.ndarray:
        plan, ax = self.plan, self.ax
        x, y = (float(v) for v in plan.pos[f])
        heading = float(plan.heading[f]) if plan.heading is not None else 0.0
        i = int(plan.sample[f])
        trail = np.vstack([self.path[: i + 1], [[x, y]]])
        self.trail.set_data(trail[:, 0], trail[:, 1])
        self._rays(f, x, y, heading)
        s = float(plan.s[f])
        h_on = self.h_at <= s + self._eps
        l_on = self.l_at <= s + self._eps
        self._events_background(h_on, l_on)
        if self.vehicle:
            self.body.center = (x, y)
            c, sn = math.cos(heading), math.sin(heading)
            r = self.radius
            tip = (x + 1.6 * r * c, y + 1.6 * r * sn)
            left = (x + 0.5 * r * c - 0.45 * r * sn, y + 0.5 * r * sn + 0.45 * r * c)
            right = (x + 0.5 * r * c + 0.45 * r * sn, y + 0.5 * r * sn - 0.45 * r * c)
            self.arrow.set_xy(np.array([tip, left, right]))
        else:
            self.dot.set_data([x], [y])
        self.clock.set_text(self._clock_text(float(plan.t[f]), s))

        self.canvas.restore_region(self.background)
        for a in (self.rays, self.ray_hits, self.trail):
            ax.draw_artist(a)
        for a in (self.body, self.arrow, self.dot):
            if a is not None:
                ax.draw_artist(a)
        self.fig.draw_artist(self.clock)
        return np.asarray(self.canvas.buffer_rgba())[:, :, :3].copy()


def render_frames(scene: Scene, result: Result, fps: float = 10.0, robot_radius: float | None = None,
                  size: tuple[int, int] = (640, 480), dpi: int = 100, **plan_kw: Any) -> Iterator[np.ndarray]:
    """Yield the frames of the animation as (height, width, 3) uint8 arrays (see :func:`plan_frames`),
    one at a time: each is drawn when it is asked for."""
    plan = plan_frames(result, fps=fps, **plan_kw)
    r = _Renderer(scene, result, plan, size, dpi, robot_radius)
    yield from r.frames()


FORMATS = (".gif", ".mp4")


def check_out(out: str | os.PathLike) -> str:
    """``out`` as a string if it ends in .gif or .mp4 (any case); else a ValueError naming it."""
    out = os.fspath(out)
    ext = os.path.splitext(out)[1].lower()
    if ext not in FORMATS:
        raise ValueError(f"{out}: animation format must be .gif or .mp4, not {ext or 'none'!r}")
    return out


def animate(scene: Scene, result: Result, out: str | os.PathLike = "run.gif", fps: float = 10.0,
            robot_radius: float | None = None, size: tuple[int, int] = (640, 480), dpi: int = 100,
            progress: Callable[[int, int], None] | None = None, **plan_kw: Any) -> Animation:
    """Render ``result`` on ``scene`` to ``out`` (``.gif`` or ``.mp4``) and return what was written.

    ``fps`` frames per second of video; ``robot_radius`` the vehicle disk (default
    ``result.extra['robot_radius']``); ``size`` in pixels (MP4 sizes are rounded up to multiples of
    16). Other keywords (``speed``, ``duration``, ``frames``, ``max_frames``, ``max_seconds``) choose
    the frames: see :func:`plan_frames`; by default a vehicle plays in real time
    and a point run in 10 s, both capped at 30 s of video. ``progress(done, total)`` is called after
    each frame is written (and with 0 once the scene is drawn).

    Memory does not grow with the number of frames: each frame is drawn on one reused canvas and
    handed to the writer at once (a streaming GIF encoder, or ffmpeg's pipe for MP4).
    """
    out = check_out(out)
    ext = os.path.splitext(out)[1].lower()
    if ext == ".mp4":
        size = (16 * math.ceil(size[0] / 16), 16 * math.ceil(size[1] / 16))
    plan = plan_frames(result, fps=fps, **plan_kw)
    n = len(plan)
    renderer = _Renderer(scene, result, plan, size, dpi, robot_radius)  # draws the static scene
    if progress is not None:
        progress(0, n)
    parent = os.path.dirname(out)
    if parent:
        os.makedirs(parent, exist_ok=True)
    writer = _open_writer(out, renderer, plan.fps)
    done = 0
    try:
        for image in renderer.frames():
            writer.append(image)
            done += 1
            if progress is not None:
                progress(done, n)
    except BaseException:
        writer.close()
        with contextlib.suppress(OSError):
            os.remove(out)  # a half-written file is no animation
        raise
    writer.close()
    return Animation(out, done, plan.fps, size[0], size[1], seconds=plan.seconds, speed=plan.speed,
                     span=plan.span, vehicle=plan.vehicle, capped=plan.capped, fps_lowered=plan.fps_lowered)


def _open_writer(out: str, renderer: _Renderer, fps: float):
    """The streaming writer of ``out``'s format: ``append(frame)`` writes one frame, ``close()`` ends it."""
    if out.lower().endswith(".gif"):
        n = len(renderer.plan)
        # one palette for the whole GIF, from the first and the last frame (the last holds the whole trail
        # and every H_i/L_i label); drawn out of order, which the renderer allows
        return GifWriter(out, (renderer.width, renderer.height), fps,
                         palette_from=np.vstack([renderer.frame(0), renderer.frame(n - 1)]))
    return _Mp4Writer(out, fps)


class _Mp4Writer:
    def __init__(self, out: str, fps: float):
        import imageio.v2 as imageio

        self._w = imageio.get_writer(out, format="FFMPEG", mode="I", fps=fps, codec="libx264",
                                     pixelformat="yuv420p", macro_block_size=16, quality=7,
                                     ffmpeg_log_level="error")

    def append(self, image: np.ndarray) -> None:
        self._w.append_data(image)

    def close(self) -> None:
        self._w.close()


class GifWriter:
    """An animated GIF written frame by frame: memory holds one frame, whatever their number.

    One global 255-colour palette (from ``palette_from``, an RGB image: typically the first and the
    last frame side by side), each frame mapped to it without dithering; index 255 is transparent.
    Each frame after the first stores only the rectangle that changed since the previous one, its
    unchanged pixels transparent (disposal 1, "leave in place"), so the decoded frames are exactly the
    palette-mapped images. A frame identical to the previous one is stored as one transparent pixel,
    so the file has exactly one frame per ``append``. GIF delays are whole centiseconds: the delay is
    ``round(100 / fps)`` cs, at least 2 (browsers slow shorter delays down).
    """

    TRANSPARENT = 255

    def __init__(self, out: str, size: tuple[int, int], fps: float, palette_from: np.ndarray):
        from PIL import Image

        self.size = (int(size[0]), int(size[1]))
        self.delay_ms = 10 * max(2, round(100.0 / fps))
        pal = Image.fromarray(np.ascontiguousarray(palette_from[:, :, :3])).quantize(
            colors=255, method=Image.Quantize.FASTOCTREE)
        used = (pal.getpalette() or [0, 0, 0])[: 3 * 255]  # at most 255 colours: index 255 stays free
        self._palette = Image.new("P", (1, 1))
        self._palette.putpalette(used)
        colors = used + [0] * (3 * 256 - len(used))
        self._prev: np.ndarray | None = None
        self.frames = 0
        self._fp = open(out, "wb")  # noqa: SIM115  (closed by close())
        w, h = self.size
        self._fp.write(b"GIF89a" + w.to_bytes(2, "little") + h.to_bytes(2, "little")
                       + bytes([0xF7, 0, 0]) + bytes(colors)
                       + b"\x21\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")  # 256 colours; loop forever

    def indices(self, image: np.ndarray) -> np.ndarray:
        """The palette index of every pixel of ``image`` (h, w, 3), as written."""
        from PIL import Image

        q = Image.fromarray(np.ascontiguousarray(image[:, :, :3])).quantize(palette=self._palette,
                                                                            dither=Image.Dither.NONE)
        return np.asarray(q)

    def append(self, image: np.ndarray) -> None:
        from PIL import GifImagePlugin, Image

        h, w = image.shape[:2]
        if (w, h) != self.size:
            raise ValueError(f"frame of {w}x{h} pixels in a {self.size[0]}x{self.size[1]} GIF")
        idx = self.indices(image)
        params: dict[str, Any] = {"duration": self.delay_ms, "disposal": 1}
        if self._prev is None:
            x0, y0, crop = 0, 0, idx
        else:
            changed = idx != self._prev
            rows, cols = np.flatnonzero(changed.any(axis=1)), np.flatnonzero(changed.any(axis=0))
            if len(rows) == 0:  # the same picture: one transparent pixel keeps the frame count
                x0, y0, crop = 0, 0, np.full((1, 1), self.TRANSPARENT, dtype=np.uint8)
            else:
                y0, y1, x0, x1 = int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1
                crop = np.where(changed[y0:y1, x0:x1], idx[y0:y1, x0:x1], self.TRANSPARENT).astype(np.uint8)
            params["transparency"] = self.TRANSPARENT
        im = Image.fromarray(np.ascontiguousarray(crop), mode="P")
        for chunk in GifImagePlugin.getdata(im, offset=(x0, y0), **params):
            self._fp.write(chunk)
        self._prev = idx
        self.frames += 1

    def close(self) -> None:
        if self._fp.closed:
            return
        try:
            self._fp.write(b";")
        finally:
            self._fp.close()
