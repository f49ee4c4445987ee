"""Exact shortest paths on MovingAI maps, bugnav beside extremitypathfinder, each in a fresh process.

The issue's row "shortest path, MovingAI 16room_000: extremitypathfinder no result in 500 s" comes
from here. Per map, the longest of the first ``--queries`` scenarios of its ``.scen`` file is asked
(the cold figure is the worst case); each side runs in its own subprocess, bugnav first, then the
peer with a limit on its CPU time (``--timeout``; CPU, so that a shared machine's load does not
shorten it). A side that does not answer in time is reported as "no result in N s CPU". Lengths
are compared when both answer.

    .venv/bin/python benchmarks/bench_peer_maps.py [--maps 16room_000.map ...] [--timeout 500]

Needs extremitypathfinder (in the ``test`` extra) and the data folder (``../shared/data`` or
``BUGNAV_DATA``); skips with a message otherwise.
"""

from __future__ import annotations

import json
import math
import os
import resource
import signal
import subprocess
import sys
import textwrap
import time

sys.path.insert(0, os.path.dirname(__file__))
from common import ArgumentParser, data_dir, positive_float, positive_int  # noqa: E402

_COMMON = textwrap.dedent("""
    import json, sys, time
    from bugnav.io.movingai import load_movingai
    path, n = sys.argv[1], int(sys.argv[2])
    scenes = load_movingai(path, limit=n)
    sc = max(scenes, key=lambda s: s.D)
""")

_BUGNAV = _COMMON + textwrap.dedent("""
    from bugnav.optimal import prepare_shortest_paths
    from bugnav.world.scene import Scene
    tiny = Scene((0, 0), (4, 0), [[(1, -1), (3, -1), (3, 1), (1, 1)]])
    prepare_shortest_paths(tiny).query((0, 0), (4, 0))  # numba kernels loaded: not part of the timing
    t0, c0 = time.perf_counter(), time.process_time()
    length, _ = prepare_shortest_paths(sc).query(sc.start, sc.goal)
    print(json.dumps(dict(time=time.perf_counter() - t0, cpu=time.process_time() - c0, length=length, D=sc.D,
                          vertices=sum(len(r) for o in sc.obstacles for r in o.rings))))
""")

_PEER = _COMMON + textwrap.dedent("""
    import shapely
    from extremitypathfinder import PolygonEnvironment
    t0 = time.perf_counter()
    # The free region of S: the innermost obstacle hole containing S is the boundary (a map's border
    # is one obstacle with the free space as its holes), the obstacles inside that hole are holes.
    start = shapely.Point(sc.start)
    boundary, inner = None, []
    for o in sc.obstacles:
        for h in o.holes:
            hp = shapely.Polygon(h)
            if hp.contains(start) and (boundary is None or boundary.area > hp.area):
                boundary = hp
    if boundary is None:  # open world: a box around everything
        xs = [p[0] for o in sc.obstacles for p in o.shell] + [sc.start[0], sc.goal[0]]
        ys = [p[1] for o in sc.obstacles for p in o.shell] + [sc.start[1], sc.goal[1]]
        boundary = shapely.box(min(xs) - 10, min(ys) - 10, max(xs) + 10, max(ys) + 10)
    shells = [shapely.Polygon(o.shell) for o in sc.obstacles]
    tree = shapely.STRtree(shells)
    for i, shell in enumerate(shells):
        rep = shell.representative_point()
        # skip the obstacle around S and any obstacle nested in another one's hole
        if boundary.contains(rep) and not shell.contains(start) and not any(
                j != i and not shells[j].contains(start) for j in tree.query(rep, predicate="within")):
            inner.append(list(shapely.geometry.polygon.orient(shell, -1.0).exterior.coords)[:-1])
    outer = list(shapely.geometry.polygon.orient(boundary, 1.0).exterior.coords)[:-1]
    env = PolygonEnvironment()
    env.store(outer, inner, validate=False)
    if not env.prepared:
        env.prepare()
    _, length = env.find_shortest_path(sc.start, sc.goal)
    print(json.dumps(dict(time=time.perf_counter() - t0, length=length)))
""")


def _child_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def side(code: str, args: list[str], timeout: float) -> tuple[dict | None, float, float]:
    """(answer or None on timeout, wall s, CPU s of the child)."""
    cpu0, t0 = _child_cpu(), time.perf_counter()
    lim = int(math.ceil(timeout))

    def cpu_limit() -> None:  # the kernel stops the child (SIGXCPU) after `timeout` s of CPU
        resource.setrlimit(resource.RLIMIT_CPU, (lim, lim + 5))

    proc = subprocess.Popen([sys.executable, "-c", code, *args], stdout=subprocess.PIPE, text=True,
                            preexec_fn=cpu_limit)
    try:
        out, _ = proc.communicate(timeout=50 * timeout)  # a wall-clock guard far beyond the CPU limit
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        return None, time.perf_counter() - t0, _child_cpu() - cpu0
    if proc.returncode in (-signal.SIGXCPU, -signal.SIGKILL):
        return None, time.perf_counter() - t0, _child_cpu() - cpu0
    if proc.returncode != 0:
        raise SystemExit(f"bench_peer_maps.py: a subprocess failed (exit {proc.returncode}) on {args[0]}")
    return json.loads(out.strip().splitlines()[-1]), time.perf_counter() - t0, _child_cpu() - cpu0


def main() -> None:
    ap = ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=["16room_000.map"], help="MovingAI map file names")
    ap.add_argument("--queries", type=positive_int, default=21, help="scenarios read; the longest is asked")
    ap.add_argument("--timeout", type=positive_float, default=500.0,
                    help="CPU-time limit per side, s (CPU, not wall clock: the machine may be shared)")
    args = ap.parse_args()
    try:
        import extremitypathfinder  # noqa: F401
    except ImportError:
        print("extremitypathfinder not installed (pip install -e '.[test]'): nothing to compare")
        return
    folder = data_dir() / "movingai"
    if not folder.is_dir():
        print(f"MovingAI maps: skipped ({folder} not found)")
        return
    print("load average (1, 5, 15 min): " + ", ".join(f"{x:.2f}" for x in os.getloadavg())
          + f" on {os.cpu_count()} cores")
    hdr = (f"{'map':>15} {'vertices':>8} {'bugnav s':>9} {'(CPU)':>7} {'extremitypathfinder':>22} {'(CPU)':>8} "
           f"{'ratio':>8} {'lengths':>10}")
    print(hdr)
    print("-" * len(hdr))
    for name in args.maps:
        path = folder / name
        if not path.exists():
            print(f"{name:>15} (not found)")
            continue
        cmd = [str(path), str(args.queries)]
        ours, _, our_cpu = side(_BUGNAV, cmd, args.timeout)
        peer, peer_wall, peer_cpu = side(_PEER, cmd, args.timeout)
        if ours is None:
            print(f"{name.removesuffix('.map'):>15} bugnav gave no result in {args.timeout:g} s CPU")
            continue
        if peer is None:
            theirs, ratio, same = f"no result in {peer_cpu:.0f} s CPU", f">{peer_cpu / ours['cpu']:.0f}x", "-"
        else:
            theirs = f"{peer['time']:.2f} s"
            ratio = f"{peer['time'] / ours['time']:.0f}x"
            same = f"{abs(peer['length'] - ours['length']) / ours['length']:.0e}"
        print(f"{name.removesuffix('.map'):>15} {ours['vertices']:>8} {ours['time']:>9.3f} {our_cpu:>7.1f} "
              f"{theirs:>22} {peer_cpu:>8.1f} {ratio:>8} {same:>10}")
    print("\nbugnav s: prepare_shortest_paths + the first query (the longest scenario), numba loaded; "
          "extremitypathfinder: store + prepare + find_shortest_path; (CPU): the whole subprocess's CPU "
          "time, imports and file reading included; ratio: the peer's time over bugnav's (CPU times when the "
          "peer gave no result); lengths: relative difference")


if __name__ == "__main__":
    main()
