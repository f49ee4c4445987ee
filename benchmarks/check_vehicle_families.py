"""Success rates of the vehicle planners on the generated vehicle scene families (a script, not the
test suite): ``bugnav.scenes.vehicle_families`` - random convex fields, one U, one L, one comb, a
wall with a gap of random width - in 10 x 10 m rooms, every scene one the 0.5 m disk can cross.

Scene ``i`` of a family is ``family(kind, SEED, N)[i]``; each run uses LIDAR seed ``i``.

The rate counts only the scenes with a way for the disk *with the safety margin*: S and T in one part
of the free space shrunk by r + ``GAP_MARGIN`` = 0.30 m (``disk_reaches(scene, 0.30)``), i.e. a way
whose every passage is at least 2 (r + GAP_MARGIN) = 0.60 m wide - the gaps the vehicle planners are
meant to take (``bugnav.planners.vehicle.gaps``). Every scene of a family is one the bare disk (r =
0.25 m) crosses; those whose only ways are narrower than 0.60 m (the ``gap`` family has a few) are
run too but left out of the rate, and listed as ``no 0.60 m way`` with how many of them were reached.
Prints, per family and planner: the scenes, those left out, the runs counted, how many reached T,
the rate, the rate over every scene, and the failures counted by reason (the first word of the run's
reason: ``stalled``, ``loop``, ``timeout``, ``collided``, ``sleep`` for M-Bug's "no visible way
out"), then the first failing counted scenes of each (family, planner) to reproduce.

    .venv/bin/python benchmarks/check_vehicle_families.py [--count N] [--planners mbug,vfh,...]
        [--families convex,u,...] [--seed S] [--workers W] [--copy mirror|rot90|rot180]

Defaults: N = 300 per family, planner mbug, seed 0, 2 worker processes. ``--copy`` runs every scene
mirrored (x -> 10 - x) or turned by 90 or 180 degrees about the room's centre instead (the same
room, the same obstacles seen the other way round; names get ``-mirror`` etc.).
"""

from __future__ import annotations

import os
import sys
from collections import Counter

sys.path.insert(0, os.path.dirname(__file__))

from common import ArgumentParser, parallel_counts, table  # noqa: E402

import bugnav  # noqa: E402
from bugnav.planners.registry import default_registry  # noqa: E402
from bugnav.scenes.vehicle_families import FAMILIES  # noqa: E402

VEHICLE_PLANNERS = ("mbug", "tangentbug-vehicle", "bug2-vehicle", "distbug-vehicle", "vfh", "vfh+")


def reason_word(r) -> str:
    if r.outcome == "reached":
        return "reached"
    if r.outcome == "failed":
        text = r.reason.lower()
        if "no visible way out" in text:
            return "sleep"
        return text.split(":")[0].split()[0] if text else "failed"
    return r.outcome


COPIES = {
    "none": None,
    "mirror": lambda p: (10.0 - p[0], p[1]),
    "rot90": lambda p: (10.0 - p[1], p[0]),
    "rot180": lambda p: (10.0 - p[0], 10.0 - p[1]),
}


def copy_scene(sc, copy: str):
    """The scene mirrored or turned about the 10 x 10 m room's centre (``COPIES``)."""
    from bugnav.world.scene import Obstacle, Scene

    fn = COPIES[copy]
    if fn is None:
        return sc
    obs = [Obstacle.of([fn(p) for p in o.shell], [[fn(p) for p in h] for h in o.holes]) for o in sc.obstacles]
    return Scene(fn(sc.start), fn(sc.goal), obs, name=f"{sc.name}-{copy}", meta=sc.meta)


def _check(job: list[tuple[str, int, int, tuple[str, ...], str]]) -> tuple[Counter, list[str]]:
    c: Counter = Counter()
    notes: list[str] = []
    from bugnav.planners.vehicle.gaps import GAP_MARGIN
    from bugnav.scenes.vehicle_families import RADIUS, disk_reaches

    for kind, seed, i, planners, copy in job:
        sc = copy_scene(_scene(kind, seed, i), copy)
        counted = disk_reaches(sc, RADIUS + GAP_MARGIN)  # a way whose passages are all >= 0.60 m
        for p in planners:
            r = bugnav.run(sc, p, seed=i)
            w = reason_word(r)
            c[(kind, p, "scenes")] += 1
            if not counted:
                c[(kind, p, "narrow")] += 1
                c[(kind, p, "narrow reached")] += w == "reached"
                continue
            c[(kind, p, "runs")] += 1
            c[(kind, p, w)] += 1
            if w != "reached":
                notes.append(f"{kind}\t{p}\t{sc.name}\t{w}\t{r.reason[:90]}")
    return c, notes


def _scene(kind: str, seed: int, i: int):
    import numpy as np

    from bugnav.scenes.vehicle_families import draw

    return draw(kind, np.random.default_rng([seed, i]), f"vehicle-{kind}-s{seed}-{i:03d}")


def main(argv: list[str] | None = None) -> None:
    ap = ArgumentParser(description=" ".join(__doc__.split("\n\n")[0].split()))
    ap.add_argument("--count", type=int, default=300, help="scenes per family (default 300)")
    ap.add_argument("--planners", default="mbug",
                    help="comma-separated vehicle planners (default mbug; e.g. " + ",".join(VEHICLE_PLANNERS) + ")")
    ap.add_argument("--families", default=",".join(FAMILIES),
                    help="comma-separated families (default all: " + ",".join(FAMILIES) + ")")
    ap.add_argument("--seed", type=int, default=0, help="the families' generator seed (default 0)")
    ap.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--show", type=int, default=5, help="failing scenes listed per family and planner (default 5)")
    ap.add_argument("--copy", default="none", choices=sorted(COPIES),
                    help="run mirrored or turned copies (default none)")
    a = ap.parse_args(argv)
    planners = tuple(p for p in a.planners.split(",") if p)
    kinds = [k for k in a.families.split(",") if k]
    known = set(default_registry().names(robot="vehicle"))
    bad = [p for p in planners if p not in known]
    if a.count < 1 or a.workers < 1 or a.show < 0 or a.seed < 0:
        ap.error("--count and --workers must be >= 1, --show and --seed >= 0")
    if not planners or bad:
        ap.error(f"--planners: unknown planner {bad[0]!r}" if bad else "--planners: none given")
    if not kinds or any(k not in FAMILIES for k in kinds):
        ap.error(f"--families: choose from {', '.join(FAMILIES)}")
    jobs = [(k, a.seed, i, planners, a.copy) for k in kinds for i in range(a.count)]
    parts = max(1, 4 * a.workers)
    total, notes, wall = parallel_counts(_check, jobs, parts, a.workers)
    words = sorted({key[2] for key in total} - {"scenes", "narrow", "narrow reached", "runs", "reached"})
    rows = []
    for k in kinds:
        for p in planners:
            m = total[(k, p, "scenes")]
            n = total[(k, p, "runs")]
            ok = total[(k, p, "reached")]
            nw, nok = total[(k, p, "narrow")], total[(k, p, "narrow reached")]
            rows.append([k, p, m, f"{nw} ({nok} reached)", n, ok, f"{100.0 * ok / n:.1f} %" if n else "-",
                         f"{100.0 * (ok + nok) / m:.1f} %" if m else "-"]
                        + [total[(k, p, w)] for w in words])
    print(table(["family", "planner", "scenes", "no 0.60 m way", "runs", "reached", "rate", "all scenes"]
                + words, rows))
    print(f"\n{len(jobs)} scenes x {len(planners)} planners in {wall:.0f} s on {a.workers} processes")
    shown: Counter = Counter()
    for line in sorted(notes):
        k, p = line.split("\t")[:2]
        if shown[(k, p)] < a.show:
            print(line)
            shown[(k, p)] += 1


if __name__ == "__main__":
    main()
