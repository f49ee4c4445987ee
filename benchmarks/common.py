"""Shared helpers for the benchmark scripts (not part of the package)."""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections import Counter
from pathlib import Path

import numpy as np

from bugnav.world.scene import Obstacle, Scene


class ArgumentParser(argparse.ArgumentParser):
    """argparse with the project's usage errors: one line, ``prog: error: MESSAGE (see prog --help)``,
    exit code 2 (argparse prints the usage block first: two lines or more). Subcommand parsers made by
    ``add_subparsers`` are of this class too."""

    def error(self, message: str):  # type: ignore[override]
        text = " ".join(str(message).split())
        self.exit(2, f"{self.prog}: error: {text} (see {self.prog} --help)\n")


def data_dir() -> Path:
    """The shared data folder as bugnav finds it (``$BUGNAV_DATA``, else ``../shared/data`` beside the
    checkout); a path that may not exist: the benchmarks skip the maps they do not find."""
    from bugnav.bench.suites import find_data_dir

    d, _ = find_data_dir()
    return d if d is not None else Path(__file__).resolve().parents[1].parent / "shared" / "data"


def median_time(fn, repeat: int = 7, warmup: int = 1) -> float:
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def polygon_field(n_edges: int = 1000, sides: int = 10, seed: int = 0) -> Scene:
    """Regular ``sides``-gons on a jittered grid straddling the M-line, ``n_edges`` edges in all."""
    rng = np.random.default_rng(seed)
    n = n_edges // sides
    rows = int(math.ceil(math.sqrt(n / 4))) | 1  # odd: one row lies on the M-line
    cols = int(math.ceil(n / rows))
    obstacles = []
    k = 0
    for r in range(rows):
        for c in range(cols):
            if k == n:
                break
            cx = 2.0 + 3.0 * c + rng.uniform(-0.4, 0.4)
            cy = 3.0 * (r - (rows - 1) / 2) + rng.uniform(-0.4, 0.4)
            rad = rng.uniform(0.6, 1.2)
            ph = rng.uniform(0, 2 * math.pi)
            obstacles.append(Obstacle.of([(cx + rad * math.cos(ph + 2 * math.pi * i / sides),
                                           cy + rad * math.sin(ph + 2 * math.pi * i / sides)) for i in range(sides)]))
            k += 1
    length = 3.0 * cols + 2.0
    return Scene((0.0, 0.1), (length, -0.1), obstacles, name=f"field-{n_edges}")


def parallel_counts(check, seeds: list[int], parts: int, workers: int = 2) -> tuple[Counter, list[str], float]:
    """Run ``check(seeds_part) -> (Counter, notes)`` over ``parts`` interleaved parts of ``seeds`` on
    ``workers`` processes; the summed counts, all notes, and the wall time in seconds."""
    from concurrent.futures import ProcessPoolExecutor

    t0 = time.perf_counter()
    total: Counter = Counter()
    notes: list[str] = []
    with ProcessPoolExecutor(max_workers=workers) as ex:
        for c, nt in ex.map(check, [seeds[i::parts] for i in range(parts)]):
            total.update(c)
            notes += nt
    return total, notes, time.perf_counter() - t0


def table(headers: list[str], rows: list[list]) -> str:
    cells = [[str(h) for h in headers]] + [[f"{v:.4g}" if isinstance(v, float) else str(v) for v in r] for r in rows]
    w = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    lines = ["| " + " | ".join(c.ljust(w[i]) for i, c in enumerate(r)) + " |" for r in cells]
    lines.insert(1, "|" + "|".join("-" * (x + 2) for x in w) + "|")
    return "\n".join(lines)


def rectangle_field(n: int, seed: int = 0, size: float = 1000.0, decoys: int = 0) -> Scene:
    """``n`` random axis-parallel rectangles (sides 0.3-1 x 0.45 size / sqrt(n)) in a size x size world,
    at least 3 apart and clear of S = (10.5, 10.5) and T = (size - 9.5, size - 9.5) (cell centres of the
    1-unit grid the grid planners use); ``decoys`` more squares of the same size in a band below the
    world (y < -50), where no run goes: edges added at a fixed number of events."""
    rng = np.random.default_rng(seed)
    side = size / math.sqrt(n) * 0.45
    rects: list[tuple[float, float, float, float]] = []
    S, T = (10.5, 10.5), (size - 9.5, size - 9.5)
    while len(rects) < n:
        w, h = rng.uniform(0.3, 1.0, 2) * side
        x, y = rng.uniform(0, size - w), rng.uniform(0, size - h)
        r = (x, y, x + w, y + h)
        if any(not (r[2] + 3 < q[0] or q[2] + 3 < r[0] or r[3] + 3 < q[1] or q[3] + 3 < r[1]) for q in rects):
            continue
        if any(r[0] - 3 < p[0] < r[2] + 3 and r[1] - 3 < p[1] < r[3] + 3 for p in (S, T)):
            continue
        rects.append(r)
    cols = max(1, int(math.sqrt(decoys * 4)))
    for k in range(decoys):
        x, y = (k % cols) * 2.0 * side, -50.0 - side - (k // cols) * 2.0 * side
        rects.append((x, y, x + side, y + side))
    obs = [Obstacle.of([(a, b), (c, b), (c, d), (a, d)]) for a, b, c, d in rects]
    return Scene(S, T, obs, name=f"rectangles-{n}" + (f"+{decoys}" if decoys else ""))


def occupancy_grid(scene: Scene, size: int = 1000):
    """The scene's rectangles (axis-parallel obstacles) as a size x size occupancy grid of 1-unit
    cells (cell (i, j) covers [j, j + 1] x [i, i + 1]; 1 = occupied, every cell an obstacle touches)."""
    grid = np.zeros((size, size), dtype=np.uint8)
    for o in scene.obstacles:
        xs = [p[0] for p in o.shell]
        ys = [p[1] for p in o.shell]
        x0, x1 = max(0, int(math.floor(min(xs)))), min(size, int(math.ceil(max(xs))))
        y0, y1 = max(0, int(math.floor(min(ys)))), min(size, int(math.ceil(max(ys))))
        if x0 < x1 and y0 < y1:
            grid[y0:y1, x0:x1] = 1
    return grid


def _number(text: str, kind: type, least: float, strict: bool) -> int | float:
    """argparse type body: ``text`` as ``kind`` (int or a finite float), at least ``least`` (above it,
    if ``strict``); else argparse's one-line usage error, not a traceback later."""
    try:
        value = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not {'an integer' if kind is int else 'a number'}") from None
    finite = kind is int or math.isfinite(value)
    if not (finite and (value > least if strict else value >= least)):
        bound = f"{'>' if strict else '>='} {least:g}"
        raise argparse.ArgumentTypeError(f"{text!r} must be {bound}" if kind is int
                                         else f"{text!r} must be a finite number {bound}")
    return value


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    return _number(text, int, 1, False)


def nonneg_int(text: str) -> int:
    """argparse type: an integer >= 0 (0 where the option's help says what 0 means)."""
    return _number(text, int, 0, False)


def nonneg_float(text: str) -> float:
    """argparse type: a finite number >= 0."""
    return _number(text, float, 0, False)


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    return _number(text, float, 0, True)
