"""Walled-in start and goal sweep (a script, not the test suite): the range Bugs on scenes where S or T
is enclosed, in every copy an adversary would try.

Scenes: bugnav's ``start_walled`` and ``goal_walled`` generators and tests/strategies.random_scene
with ``enclose`` in {start, goal, both}, seeds 0..N-1; each scene also mirrored (x -> -x), rotated by a
seeded angle, and shifted by a seeded offset of up to 1e3 of its extent. Planners: TangentBug with
R = inf, 2 and 0, DistBug with R = inf, both local directions. Counts capped runs (``failed``) and
wrong verdicts against ``bugnav.reachable`` (of the copy itself).

    .venv/bin/python benchmarks/check_walled.py [N]     # default N = 100 seeds
"""

from __future__ import annotations

import math
import os
import sys
from collections import Counter

sys.path.insert(0, os.path.dirname(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

import numpy as np  # noqa: E402
from common import ArgumentParser, parallel_counts, table  # noqa: E402

import bugnav  # noqa: E402
from bugnav.world.scene import Obstacle, Scene  # noqa: E402

CONFIGS = [("tangentbug", {}), ("tangentbug", {"max_range": 2.0}), ("tangentbug", {"max_range": 0.0}),
           ("distbug", {})]


def transformed(sc: Scene, fn, tag: str) -> Scene:
    def ring(r):
        return [fn(p) for p in r]

    obs = [Obstacle.of(ring(o.shell), [ring(h) for h in o.holes]) for o in sc.obstacles]
    return Scene(fn(sc.start), fn(sc.goal), obs, name=f"{sc.name}-{tag}")


def copies(sc: Scene, seed: int) -> list[Scene]:
    rng = np.random.default_rng([seed, 77])
    a = float(rng.uniform(0, 2 * math.pi))
    c, s = math.cos(a), math.sin(a)
    pts = np.array(sc.points(), dtype=float)
    extent = float(np.hypot(*(pts.max(axis=0) - pts.min(axis=0))))
    off = rng.uniform(-1e3, 1e3, 2) * extent
    return [
        sc,
        transformed(sc, lambda p: (-p[0], p[1]), "mirror"),
        transformed(sc, lambda p: (c * p[0] - s * p[1], s * p[0] + c * p[1]), "rot"),
        transformed(sc, lambda p: (p[0] + float(off[0]), p[1] + float(off[1])), "shift"),
    ]


def scenes_for(seed: int) -> list[Scene]:
    from bugnav.scenes.generators import generate
    from strategies import random_scene

    base = [generate("start_walled", seed, 1)[0], generate("goal_walled", seed, 1)[0]]
    base += [random_scene(seed, enclose=e) for e in ("start", "goal", "both")]
    return [c for sc in base for c in copies(sc, seed)]


def _check(seeds: list[int]) -> tuple[Counter, list[str]]:
    c: Counter = Counter()
    notes: list[str] = []
    for seed in seeds:
        for sc in scenes_for(seed):
            try:
                bugnav.validate_scene(sc)
            except bugnav.SceneError as exc:
                c["invalid copies skipped"] += 1
                notes.append(f"seed {seed}: {exc}")
                continue
            truth = bugnav.reachable(sc)
            c["scenes"] += 1
            for name, kw in CONFIGS:
                key = name + "".join(f" R={v:g}" for v in kw.values())
                for d in ("left", "right"):
                    r = bugnav.run(sc, name, d, validate=False, **kw)
                    c[(key, "runs")] += 1
                    if r.outcome == "failed":
                        c[(key, "capped")] += 1
                        notes.append(f"{sc.name} {key} {d}: {r.reason}")
                    elif (r.outcome == "reached") != truth:
                        c[(key, "wrong")] += 1
                        notes.append(f"{sc.name} {key} {d}: {r.outcome} but reachable={truth}")
    return c, notes


def main() -> None:
    ap = ArgumentParser(description="Walled-in starts and goals, with copies, x every point planner.")
    ap.add_argument("n", nargs="?", type=int, default=100, help="number of scenes (default 100)")
    n = ap.parse_args().n
    if n < 1:  # -1 printed an empty table and exit 0, as if all was well
        ap.error(f"n must be >= 1, got {n}")
    total, notes, dt = parallel_counts(_check, list(range(n)), parts=16)
    names = sorted({k[0] for k in total if isinstance(k, tuple)})
    rows = [[p, total[(p, "runs")], total[(p, "wrong")], total[(p, "capped")]] for p in names]
    print(f"{total['scenes']} walled scenes and copies ({total['invalid copies skipped']} invalid skipped), "
          f"{dt:.1f} s on 2 processes")
    print(table(["planner", "runs", "wrong verdicts", "capped"], rows))
    for line in notes[:40]:
        print("  ", line)
    sys.exit(1 if any(total[(p, k)] for p in names for k in ("wrong", "capped")) else 0)


if __name__ == "__main__":
    main()
