"""Correctness sweep (a script, not the test suite): every complete point planner, both local
directions where it has one, on N random scenes, a third each from tests/strategies.random_scene
(disjoint convex and non-convex polygons, some with S, T or both walled in), random_hard_scene
(bending walls) and bugnav's generators in turn (mazes, rooms, spirals, U-traps, walled-in ends).
Counts wrong verdicts (against bugnav.reachable), bound violations, paths that enter an obstacle
(shapely, 1e-7 deep) and capped runs.

    .venv/bin/python benchmarks/check_correctness.py [N]     # default N = 1000
    .venv/bin/python benchmarks/check_correctness.py N adversarial   # tests/adversarial.py's families

With ``adversarial`` the scenes are drawn from tests/adversarial.py instead, half from its first
families (hooks, holes, combs, zigzags, cups) and half from its degenerate ones (spirals, M-line edges
and vertices, serpentines, slits, integer grids, rooms), each mirrored, rotated, scaled and shifted
by the seed; the range-sensing planners also run with R = a tenth of the scene (and TangentBug with
R = 0), and the heuristic planners run too (counted: wrong verdicts and capped runs).
"""

from __future__ import annotations

import os
import sys
from collections import Counter

sys.path.insert(0, os.path.dirname(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

import shapely  # noqa: E402
from common import ArgumentParser, parallel_counts, table  # noqa: E402

import bugnav  # noqa: E402
from bugnav.planners.registry import POINT, default_registry  # noqa: E402
from bugnav.world.shapes import scene_polygons  # noqa: E402

ENCLOSE = [None, "start", "goal", "both"]


def scene_for(seed: int):
    from bugnav.scenes.generators import generate
    from strategies import GENERATED_KINDS, random_hard_scene, random_scene

    if seed % 3 == 0:
        return random_scene(seed, enclose=ENCLOSE[seed % 4] if seed % 5 == 0 else None)
    if seed % 3 == 1:
        return random_hard_scene(seed)
    return generate(GENERATED_KINDS[(seed // 3) % len(GENERATED_KINDS)], seed, 1)[0]


def adversarial_for(seed: int):
    import math
    import random

    from adversarial import DEGENERATE_KINDS, KINDS, adversarial_scene, degenerate_scene

    rng = random.Random(seed)
    u = [rng.random() for _ in range(12)]
    if seed % 2 == 0:
        return adversarial_scene(rng.choice(KINDS), u, where=rng.randrange(4), swap=rng.random() < 0.5,
                                 mirror=rng.random() < 0.5, angle=rng.choice([0.0, math.pi / 2, 1.0, -2.5]),
                                 scale=rng.choice([1.0, 1e-3, 1e3]), shift=rng.choice([(0.0, 0.0), (1e6, -1e6)]))
    return degenerate_scene(rng.choice(DEGENERATE_KINDS), u, where=rng.randrange(4), swap=rng.random() < 0.5,
                            quarter=rng.randrange(4), mirror=rng.random() < 0.5,
                            scale=rng.choice([1.0, 2.0**-10, 1e-3, 1e3]),
                            shift=rng.choice([(0.0, 0.0), (1e6, 0.0), (1e6, -1e6)]),
                            angle=rng.choice([0.0, 0.0, 1e-9, 0.3]))


def _cases(spec, ext: float, adversarial: bool):
    """(direction, parameters) of the runs of ``spec``: both directions; with ``adversarial`` also R = a
    tenth of the scene's extent, and R = 0 for TangentBug."""
    dirs = ("left", "right") if spec.takes("direction") else (None,)
    ranges: tuple = ({},)
    if adversarial and spec.takes("max_range"):
        ranges = ({}, {"max_range": 0.1 * ext}) + (({"max_range": 0.0},) if spec.name == "tangentbug" else ())
    return [(d, kw) for d in dirs for kw in ranges]


def _check(seeds: list[int], adversarial: bool = False) -> tuple[Counter, list[str]]:
    import math

    reg = default_registry()
    planners = [s for s in reg if s.robot == POINT and (s.complete or adversarial)]
    c: Counter = Counter()
    notes: list[str] = []
    for seed in seeds:
        sc = adversarial_for(seed) if adversarial else scene_for(seed)
        if sc is None:
            c["invalid scenes skipped"] += 1
            continue
        try:
            bugnav.validate_scene(sc)
        except bugnav.SceneError as exc:
            c["invalid scenes skipped"] += 1
            notes.append(f"seed {seed}: {exc}")
            continue
        truth = bugnav.reachable(sc)
        c["scenes"] += 1
        c["unreachable scenes"] += not truth
        pts = sc.points()
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        ext = math.hypot(max(xs) - min(xs), max(ys) - min(ys))
        far = max(abs(v) for p in pts for v in p)
        depth = max(1e-7 * ext, 1e4 * 2.2e-16 * far) if adversarial else 1e-7
        shrunk = [p.buffer(-depth) for p in scene_polygons(sc)]
        for spec in planners:
            for d, kw in _cases(spec, ext, adversarial):
                r = bugnav.run(sc, spec.name, d, validate=False, **kw)
                key = spec.name + ("" if not kw else f" R={'0' if kw['max_range'] == 0 else 'ext/10'}")
                c[(key, "runs")] += 1
                if r.outcome == "failed" and (spec.complete or "safety cap" in r.reason):
                    c[(key, "capped")] += 1
                    notes.append(f"{sc.name} {key} {d}: {r.reason}")
                elif r.outcome == "failed":
                    pass  # a heuristic planner that gave up, with its reason
                elif (r.outcome == "reached") != truth:
                    c[(key, "wrong")] += 1
                    notes.append(f"{sc.name} {key} {d}: {r.outcome} but reachable={truth}")
                slack = 1e4 * 2.2e-16 * far if adversarial else 0.0
                if r.bound is not None and r.path_length > r.bound * (1 + 1e-9) + slack:
                    c[(key, "bound")] += 1
                    notes.append(f"{sc.name} {key} {d}: length {r.path_length} > bound {r.bound}")
                line = shapely.LineString(r.path) if len(r.path) > 1 else None
                if line is not None and any(line.intersects(p) for p in shrunk):
                    c[(key, "through")] += 1
                    notes.append(f"{sc.name} {key} {d}: path enters an obstacle")
    return c, notes


def _check_adversarial(seeds: list[int]) -> tuple[Counter, list[str]]:
    return _check(seeds, adversarial=True)


def main() -> None:
    ap = ArgumentParser(description="Random (or adversarial) scenes x every complete point planner.")
    ap.add_argument("n", nargs="?", type=int, default=1000, help="number of scenes (default 1000)")
    ap.add_argument("family", nargs="?", choices=["random", "adversarial"], default="random")
    args = ap.parse_args()
    if args.n < 1:  # 0 or -3 printed an empty table and exit 0, as if all was well
        ap.error(f"n must be >= 1, got {args.n}")
    n, adversarial = args.n, args.family == "adversarial"
    total, notes, dt = parallel_counts(_check_adversarial if adversarial else _check, list(range(n)), parts=32)
    names = sorted({k[0] for k in total if isinstance(k, tuple)})
    rows = [[p, total[(p, "runs")], total[(p, "wrong")], total[(p, "bound")], total[(p, "through")],
             total[(p, "capped")]] for p in names]
    kind = "adversarial" if adversarial else "random"
    print(f"{total['scenes']} {kind} scenes ({total['unreachable scenes']} unreachable, "
          f"{total['invalid scenes skipped']} invalid skipped), {dt:.1f} s on 2 processes")
    print(table(["planner", "runs", "wrong verdicts", "bound violations", "paths through obstacles",
                 "capped"], rows))
    for line in notes[:40]:
        print("  ", line)
    sys.exit(1 if notes else 0)


if __name__ == "__main__":
    main()
