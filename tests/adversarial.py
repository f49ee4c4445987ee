"""Adversarial scenes for the complete planners (issue 8): the shapes on which rules like Alg1/Alg2's
rule (c), Bug2's M-line test or a reachability verdict go wrong, drawn by hypothesis.

Families (built in a base frame with S near the origin and T near (12, 0), then transformed):

* ``hook``   - a thin strip joined at its top to a block, a pocket between them: the M-line enters the
  obstacle, leaves into the pocket and enters it again, so a hit point lies on explored boundary and
  is met again from its other side. T in a small hole of the block, beyond it, or in the pocket; S and
  T may swap.
* ``holes``  - a block with small holes along the M-line, S or T (or both) in one of them, or S and
  T in one room (an obstacle whose hole is the room) with a holed block inside.
* ``comb``   - a comb whose teeth the M-line crosses many times; a closed comb (a ladder) whose
  cells are holes; T between two teeth or in a cell.
* ``zigzag`` - a thick zigzag wall the M-line crosses many times, T in one of its V-pockets or beyond.
* ``cup``    - cups (U shapes) opening away from the other end around S or T, nested one or two deep.

Every scene is then mirrored (or not), rotated, scaled (1e-3 to 1e3) and shifted (up to 1e6).
"""

from __future__ import annotations

import math

import shapely
import shapely.affinity
from hypothesis import strategies as st
from shapely.geometry import Point as SPoint
from shapely.geometry import Polygon, box

from bugnav.world.scene import Obstacle, Scene

KINDS = ("hook", "holes", "comb", "zigzag", "cup")


def _square(c, r):
    return box(c[0] - r, c[1] - r, c[0] + r, c[1] + r)


def _hook(u, S, T, where, swap):
    a = 1.0 + 2 * u[0]
    w = 0.2 + 0.8 * u[1]
    q = 0.3 + 1.7 * u[2]
    b = 0.3 + 2.7 * u[3]
    H = 3.0 + 9.0 * u[4]
    bar = 0.3 + 1.2 * u[5]
    c = a + w + q
    L, B = 6.0 + 8 * u[6], 2.0 + 6 * u[7]
    top = H + bar + 0.5 + 2.5 * u[8]
    shell = [(c, -B), (c + L, -B), (c + L, top), (c, top), (c, H + bar), (a, H + bar), (a, -b), (a + w, -b),
             (a + w, H), (c, H)]
    holes = []
    if where == 0:  # T in a small hole of the block
        s = 0.05 + 0.4 * u[9]
        T = (c + 1.0 + (L - 2.0) * u[10], 0.0)
        holes.append([(T[0] - s, -s), (T[0] + s, -s), (T[0] + s, s), (T[0] - s, s)])
    elif where == 1:  # beyond the block
        T = (c + L + 1.0 + 3 * u[10], (u[9] - 0.5) * 4)
    else:  # in the pocket
        T = (a + w + q / 2, -b + 0.2 + (H - 0.4 + b) * u[10])
    g = Polygon(shell, holes)
    return [g], (T, S) if swap else (S, T)


def _holes(u, S, T, where):
    x0, x1 = 2.0 + 2 * u[0], 14.0 + 6 * u[1]
    y0, y1 = -(1.0 + 6 * u[2]), 1.0 + 6 * u[3]
    k = 1 + int(u[4] * 4)
    xs = [x0 + (x1 - x0) * (j + 1) / (k + 1) for j in range(k)]
    r = 0.05 + 0.35 * u[5]
    holes = [_square((x, (u[6] - 0.5) * 0.5 * r), r) for x in xs]
    cut = box(x0, y0, x1, y1)
    if where == 0:  # T in a hole
        T = holes[int(u[7] * k) % k].centroid.coords[0]
    elif where == 1:  # S in a hole, T beyond
        S = holes[int(u[7] * k) % k].centroid.coords[0]
        T = (x1 + 1.0 + 2 * u[8], 0.0)
    elif where == 2:  # S and T in two different holes
        if k < 2:
            return None
        S, T = holes[0].centroid.coords[0], holes[-1].centroid.coords[0]
    else:  # S and T inside a room, T in a hole of a block inside it
        T = holes[int(u[7] * k) % k].centroid.coords[0]
        room = box(-3.0, y0 - 3.0, x1 + 3.0, y1 + 3.0)
        walls = box(-4.0 - u[8], y0 - 4.0 - u[8], x1 + 4.0 + u[8], y1 + 4.0 + u[8]).difference(room)
        block = cut
        for h in holes:
            block = block.difference(h)
        return [walls, block], (S, T)
    block = cut
    for h in holes:
        block = block.difference(h)
    return [block], (S, T)


def _comb(u, S, T, where):
    k = 2 + int(u[0] * 7)
    x = 2.0
    teeth = []
    for j in range(k):
        w = 0.2 + 0.8 * u[(1 + j) % 12]
        gap = 0.3 + 1.2 * u[(5 + j) % 12]
        teeth.append((x, x + w))
        x += w + gap
    x_end = teeth[-1][1]
    top = 1.0 + 6 * u[9]
    bot = -(1.0 + 6 * u[10])
    base = box(teeth[0][0], bot - 0.5, x_end, bot)
    parts = [base] + [box(a, bot, b, top) for a, b in teeth]
    if where == 2:  # a ladder: the cells are holes
        parts.append(box(teeth[0][0], top, x_end, top + 0.5))
    g = shapely.union_all(parts)
    if where == 0:
        T = (x_end + 1.0 + 3 * u[11], 0.0)
    else:  # between two teeth (an open gap, or a cell of the ladder)
        j = min(int(u[11] * (k - 1)), k - 2)  # u[11] = 1 would name the gap after the last tooth
        T = ((teeth[j][1] + teeth[j + 1][0]) / 2, (bot + top) / 2 * u[3])
    return [g], (S, T)


def _zigzag(u, S, T, where):
    n = 3 + int(u[0] * 6)
    A = 1.0 + 4 * u[1]
    step = 0.8 + 1.5 * u[2]
    pts = [(2.0 + j * step, A if j % 2 == 0 else -A) for j in range(n + 1)]
    width = 0.1 + 0.3 * u[3]
    g = shapely.LineString(pts).buffer(width, cap_style="flat", join_style="mitre", mitre_limit=10.0)
    if where == 0:
        T = (pts[-1][0] + 1.0 + 3 * u[4], 0.0)
    else:  # inside a V-pocket, near its tip
        j = 1 + int(u[4] * (n - 1))
        tip = pts[j]
        T = (tip[0], tip[1] * (0.3 + 0.4 * u[5]))
    return [g], (S, T)


def _cup(u, S, T, where):
    """Cups around S (where 0) or T (where 1) opening away from the other end; 1 or 2 nested."""
    centre = S if where == 0 else T
    away = -1.0 if where == 0 else 1.0  # open to the left around S, to the right around T
    nest = 1 + int(u[0] * 2)
    out = []
    r = 0.5 + 1.0 * u[1]
    for level in range(nest):
        t = 0.2 + 0.3 * u[2 + level]
        outer = _square(centre, r + t)
        inner = _square(centre, r)
        mouth_w = r * (0.3 + 0.6 * u[4 + level])
        side = level % 2 == 0
        ox = centre[0] + away * (r + t / 2) * (1 if side else -1)
        mouth = box(ox - t, centre[1] - mouth_w, ox + t, centre[1] + mouth_w)
        out.append(outer.difference(inner).difference(mouth))
        r = r + t + 0.4 + 0.8 * u[6 + level]
    return out, (S, T)


def _geoms(kind, u, where, swap):
    S, T = (0.0, 0.0), (12.0 + 4 * u[11], 0.0)
    if kind == "hook":
        return _hook(u, S, T, where % 3, swap)
    if kind == "holes":
        return _holes(u, S, T, where % 4)
    if kind == "comb":
        return _comb(u, S, T, where % 3)
    if kind == "zigzag":
        return _zigzag(u, S, T, where % 2)
    return _cup(u, S, T, where % 2)


def _rings(g):
    g = shapely.set_precision(g, 1e-6)
    if g.is_empty:
        return []
    polys = list(getattr(g, "geoms", [g]))
    return [p for p in polys if p.geom_type == "Polygon" and p.area > 1e-4]


def adversarial_scene(kind: str, u: list[float], where: int = 0, swap: bool = False, mirror: bool = False,
                      angle: float = 0.0, scale: float = 1.0, shift: tuple[float, float] = (0.0, 0.0)) -> Scene | None:
    """One adversarial scene, or None when the parameters give no valid scene (S or T too close to an
    obstacle, obstacles touching). ``u``: 12 numbers in [0, 1]."""
    made = _geoms(kind, u, where, swap)
    if made is None:
        return None
    geoms, (S, T) = made
    polys = [p for g in geoms for p in _rings(g)]
    if not polys:
        return None
    for i, p in enumerate(polys):
        if not p.is_valid or any(p.distance(q) < 0.05 for q in polys[:i]):
            return None
        if p.distance(SPoint(S)) < 0.02 or p.distance(SPoint(T)) < 0.02:
            return None
    if math.dist(S, T) < 0.5:
        return None
    c, s = math.cos(angle), math.sin(angle)

    def f(p):
        x, y = float(p[0]), -float(p[1]) if mirror else float(p[1])
        return ((c * x - s * y) * scale + shift[0], (s * x + c * y) * scale + shift[1])

    obstacles = [Obstacle.of([f(q) for q in list(p.exterior.coords)[:-1]],
                             [[f(q) for q in list(h.coords)[:-1]] for h in p.interiors]) for p in polys]
    return Scene(f(S), f(T), obstacles, name=f"adv-{kind}-{where}")


@st.composite
def adversarial_scenes(draw, kinds=KINDS):
    kind = draw(st.sampled_from(kinds))
    u = draw(st.lists(st.floats(0, 1), min_size=12, max_size=12))
    where = draw(st.integers(0, 3))
    swap = draw(st.booleans())
    mirror = draw(st.booleans())
    angle = draw(st.sampled_from([0.0, math.pi / 2, math.pi, 1.0, 2.5, -0.7]))
    scale = draw(st.sampled_from([1.0, 1e-3, 0.37, 3.1, 1e3]))
    shift = draw(st.sampled_from([(0.0, 0.0), (1e6, -1e6), (-3.7e5, 2.2e5), (13.0, -7.0)]))
    return adversarial_scene(kind, u, where, swap, mirror, angle, scale, shift)


# ------------------------------------------------------------------------------------------------------
# Degenerate families (the second round of issue 8): exact coincidences with the M-line, spirals, tiny
# gaps, serpentines, integer grids. Built in exact arithmetic (integers and halves) so that the
# coincidences are exact; transformed afterwards by exact quarter turns and mirrors (which keep them)
# or by the general transforms above (which make them near-coincidences).

DEGENERATE_KINDS = ("spiral", "mline_edges", "mline_vertices", "serpentine", "gap", "grid", "revisit")


def _spiral(u, where):
    """A square spiral wall of thickness t, n turns, with S (where 0) or T (where 1) at its centre, the
    other outside; where 2: its entrance sealed (the centre walled in); where 3: S and T both inside,
    in different turns."""
    turns = 1 + int(u[0] * 4)
    t = 0.2 + 0.4 * u[1]
    g = 0.4 + 1.0 * u[2]  # the corridor's width
    pitch = t + g
    pts = [(0.0, 0.0)]
    x = y = 0.0
    dirs = [(1, 0), (0, 1), (-1, 0), (0, -1)]
    step = pitch
    for k in range(4 * turns):
        dx, dy = dirs[k % 4]
        x, y = x + dx * step, y + dy * step
        pts.append((x, y))
        if k % 2 == 1:
            step += pitch
    wall = shapely.LineString(pts[1:]).buffer(t / 2, cap_style="flat", join_style="mitre", mitre_limit=3.0)
    centre = (pitch / 2 - pitch / 2 * u[3] * 0.5, pitch / 2 * u[4] * 0.5)
    far = (step + 3 + 4 * u[5], (u[6] - 0.5) * 2 * step)
    geoms = [wall]
    if where == 2:  # seal: a plug across the last corridor
        end = pts[-1]
        geoms = [shapely.union_all([wall, _square(end, pitch + t / 2)])]
    if where == 0:
        return geoms, (centre, far)
    if where == 3:
        mid = pts[2 + int(u[7] * max(1, len(pts) - 4))]
        return geoms, (centre, (mid[0] + (g / 2 + t / 2) * 0.9 * (1 if u[8] < 0.5 else -1), mid[1]))
    return geoms, (far, centre)


def _mline_edges(u, where):
    """Axis-parallel integer boxes whose top or bottom edge lies exactly on the M-line y = 0 (the robot
    slides along them: free motion, not a contact), and boxes across it; T on y = 0 beyond, on a box's
    corner line, or in a notch."""
    k = 2 + int(u[0] * 5)
    x = 2
    parts = []
    for j in range(k):
        w = 1 + int(u[(1 + j) % 12] * 3)
        h = 1 + int(u[(4 + j) % 12] * 3)
        mode = int(u[(7 + j) % 12] * 3)
        if mode == 0:
            parts.append(box(x, 0, x + w, h))  # bottom edge on the M-line
        elif mode == 1:
            parts.append(box(x, -h, x + w, 0))  # top edge on the M-line
        else:
            parts.append(box(x, -h, x + w, h))  # across it
        x += w + 1 + int(u[(10 + j) % 12] * 2)
    if where == 1:  # an L whose foot lies along the M-line and whose leg blocks it
        parts.append(shapely.union_all([box(x, 0, x + 3, 1), box(x + 2, -2, x + 3, 1)]))
        x += 4
    geoms = [p for p in parts]
    T = (float(x + 1 + int(u[11] * 3)), 0.0)
    if where == 2:  # T exactly on the line through a box's corner, just past it
        T = (float(x), 0.0)
    return geoms, ((0.0, 0.0), T)


def _mline_vertices(u, where):
    """Diamonds, chevrons (a reflex vertex on the M-line) and triangles whose vertices lie exactly on
    the M-line y = 0, in a row; where 1: a star whose every other vertex is on the M-line."""
    k = 1 + int(u[0] * 5)
    x = 2.0
    geoms = []
    for j in range(k):
        w = 1.0 + int(u[(1 + j) % 12] * 3)
        h = 0.5 + int(u[(4 + j) % 12] * 4) * 0.5
        mode = int(u[(7 + j) % 12] * 4)
        if mode == 0:  # a diamond: two vertices on the M-line
            ring = [(x, 0.0), (x + w / 2, -h), (x + w, 0.0), (x + w / 2, h)]
        elif mode == 1:  # a chevron pointing at T: its reflex vertex on the M-line
            ring = [(x, -h), (x + w, 0.0), (x, h), (x + w / 2, 0.0)]
        elif mode == 2:  # a chevron pointing at S
            ring = [(x + w, -h), (x + w / 2, 0.0), (x + w, h), (x, 0.0)]
        else:  # a triangle with one vertex on the M-line, above or below it
            s = 1.0 if u[(10 + j) % 12] < 0.5 else -1.0
            ring = [(x, 0.0), (x + w, s * h), (x, s * h)]
        geoms.append(Polygon(ring))
        x += w + 0.5 + int(u[(10 + j) % 12] * 2)
    if where == 1:
        n = 4 + int(u[11] * 4)
        c, R, r = x + 2.0, 1.5, 0.6
        star = []
        for i in range(2 * n):
            a = math.pi * i / n
            rr = R if i % 2 == 0 else r
            star.append((c + rr * math.cos(a), rr * math.sin(a)))
        star[0] = (c + R, 0.0)
        star[n] = (c - R, 0.0)  # 2n vertices: the ones at angle 0 and pi lie on the M-line exactly
        geoms.append(Polygon(star))
        x = c + R + 1.0
    return geoms, ((0.0, 0.0), (x + 1.0, 0.0))


def _serpentine(u, where):
    """One thick meander the M-line crosses many times: a wall going up and down across y = 0, its
    turns alternating above and below; T beyond it (where 0), inside one of its bays (where 1), or
    S inside a bay (where 2)."""
    n = 3 + int(u[0] * 6)
    A = 1.0 + 3 * u[1]
    pitch = 0.8 + 1.2 * u[2]
    t = 0.1 + 0.3 * u[3]
    pts = []
    for j in range(n + 1):
        x = 2.0 + j * pitch
        lo, hi = (-A, A) if j % 2 == 0 else (A, -A)
        pts += [(x, lo), (x, hi)]
    g = shapely.LineString(pts).buffer(t / 2, cap_style="flat", join_style="mitre", mitre_limit=3.0)
    end = 2.0 + n * pitch
    bay = 1 + int(u[4] * (n - 1))
    inside = (2.0 + (bay - 0.5) * pitch, (u[5] - 0.5) * A)
    if where == 1:
        return [g], ((0.0, 0.0), inside)
    if where == 2:
        return [g], (inside, (end + 2.0, 0.0))
    return [g], ((0.0, 0.0), (end + 1.0 + 2 * u[6], (u[7] - 0.5) * 2 * A))


def _gap(u, where):
    """A wall across the M-line with one narrow slit, its width 10^-2 to 10^-8 of the wall's length
    (the tolerance is 1e-10 of the extent: every slit is passable); T behind the wall, in a room whose
    only door is the slit (where 1), or the slit closed by a second wall behind it (where 2: T walled in,
    a slit leading nowhere)."""
    w = 10.0 ** -(2 + int(u[0] * 7))  # slit width
    y0 = (u[1] - 0.5) * 4  # where the slit is
    x0 = 4.0 + 2 * u[2]
    t = 0.2 + 0.5 * u[3]
    H = 5.0 + 3 * u[4]
    lower = box(x0, -H, x0 + t, y0 - w / 2)
    upper = box(x0, y0 + w / 2, x0 + t, H)
    T = (x0 + t + 2.0 + 2 * u[5], (u[6] - 0.5) * 2)
    if where == 0:
        return [lower, upper], ((0.0, 0.0), T)
    # a room: the wall with the slit is its west side; one obstacle (a C whose mouth is the slit)
    room_e = T[0] + 2.0
    room = shapely.union_all([lower, upper, box(x0, H, room_e + t, H + t), box(room_e, -H - t, room_e + t, H),
                              box(x0, -H - t, room_e, -H)])
    if where == 2:  # a second wall behind the slit, 3 slit widths in, joined to the room: T walled in
        d = 3 * w
        room = shapely.union_all([room, box(x0 + t + d, -H, x0 + 2 * t + d, H)])
    return [room], ((0.0, 0.0), T)


def _grid(u, where):
    """An integer grid of filled cells (random, density 0.3-0.6) with the cells that only touch at a
    corner filled in (obstacles must not touch): many vertices and edges exactly on horizontal,
    vertical and diagonal M-lines, holes that are rooms of one cell. S and T at cell centres
    (where 0), at cell corners (where 1: the M-line runs along edges and through vertices), or on a
    diagonal through corners (where 2)."""
    n = 5 + int(u[0] * 6)
    rng_state = int(u[1] * 2**31) | 1
    density = 0.35 + 0.4 * u[2]

    def rnd():
        nonlocal rng_state
        rng_state = (rng_state * 1103515245 + 12345) % 2**31
        return rng_state / 2**31

    filled = {(i, j) for i in range(1, n - 1) for j in range(n) if rnd() < density}
    changed = True
    while changed:  # fill one cell of every diagonal-only contact
        changed = False
        for i in range(n):
            for j in range(n):
                for di in (1,):
                    for dj in (-1, 1):
                        a, b = (i, j) in filled, (i + di, j + dj) in filled
                        c1, c2 = (i + di, j) in filled, (i, j + dj) in filled
                        if a and b and not c1 and not c2:
                            filled.add((i + di, j))
                            changed = True
                        if not a and not b and c1 and c2:
                            filled.add((i, j))
                            changed = True
    if not filled:
        return None
    g = shapely.union_all([box(i, j, i + 1, j + 1) for i, j in filled])
    free = [(i, j) for i in range(n) for j in range(n) if (i, j) not in filled]
    if len(free) < 2:
        return None
    if where == 0:
        a, b = free[int(u[3] * len(free)) % len(free)], free[int(u[4] * len(free)) % len(free)]
        S, T = (a[0] + 0.5, a[1] + 0.5), (b[0] + 0.5, b[1] + 0.5)
    elif where == 1:
        j = int(u[3] * (n + 1))
        S, T = (-1.0, float(j)), (float(n + 1), float(j))
    else:
        S, T = (-1.0, -1.0), (float(n + 1), float(n + 1))
    return [g], (S, T)


def _revisit(u, where):
    """A G-shape: the M-line enters a room through its door side, so the hit point H_1 on the outside is
    met again from the inside (the room's wall is thin) and T is in the room or beyond it; where 1: two
    Gs facing each other."""
    t = 0.2 + 0.4 * u[0]
    R = 2.0 + 3 * u[1]
    door = 0.4 + 1.0 * u[2]
    cx = 4.0 + R
    outer = box(cx - R, -R, cx + R, R)
    inner = box(cx - R + t, -R + t, cx + R - t, R - t)
    ring = outer.difference(inner)
    # the door: in the far wall, above or below the M-line
    dy = (R - t - door / 2 - 0.1) * (u[3] - 0.5) * 2
    ring = ring.difference(box(cx + R - t - 0.01, dy - door / 2, cx + R + 0.01, dy + door / 2))
    # a lip inside the room, from the near wall, along the M-line: the M-line runs under it
    lip = box(cx - R + t, -t / 2 + (u[4] - 0.5) * 0.5, cx + R * (0.2 + 0.5 * u[5]), t / 2 + (u[4] - 0.5) * 0.5)
    g = shapely.union_all([ring, lip])
    geoms = [g]
    T = (cx + (u[6] - 0.5) * R, (R - t) * (0.3 + 0.4 * u[7])) if u[8] < 0.5 else (cx + R + 2.0, 0.0)
    if where == 1:
        g2 = shapely.affinity.scale(g, xfact=-1, yfact=1, origin=(cx + R + 1.0 + t, 0))
        geoms.append(g2)
        T = (cx + 2 * R + 4.0 + 2 * t + 2.0, 0.0) if u[8] >= 0.5 else T
    return geoms, ((0.0, 0.0), T)


def _degenerate_geoms(kind, u, where):
    if kind == "spiral":
        return _spiral(u, where % 4)
    if kind == "mline_edges":
        return _mline_edges(u, where % 3)
    if kind == "mline_vertices":
        return _mline_vertices(u, where % 2)
    if kind == "serpentine":
        return _serpentine(u, where % 3)
    if kind == "gap":
        return _gap(u, where % 3)
    if kind == "grid":
        return _grid(u, where % 3)
    return _revisit(u, where % 2)


def _exact_rings(g):
    polys = list(getattr(g, "geoms", [g]))
    return [p for p in polys if p.geom_type == "Polygon" and p.area > 0]


def degenerate_scene(kind: str, u: list[float], where: int = 0, swap: bool = False, quarter: int = 0,
                     mirror: bool = False, scale: float = 1.0, shift: tuple[float, float] = (0.0, 0.0),
                     angle: float = 0.0) -> Scene | None:
    """One scene of :data:`DEGENERATE_KINDS`, or None when the parameters give no valid scene.

    Transforms, in order: mirror (y -> -y), ``quarter`` exact quarter turns, rotation by ``angle``
    (not exact), ``scale``, ``shift``. Coincidences with the M-line survive the exact ones (and powers
    of two in ``scale``)."""
    made = _degenerate_geoms(kind, u, where)
    if made is None:
        return None
    geoms, (S, T) = made
    if swap:
        S, T = T, S
    polys = [p for g in geoms for p in _exact_rings(g)]
    if not polys:
        return None
    if math.dist(S, T) < 0.5:
        return None
    ca, sa = math.cos(angle), math.sin(angle)

    def f(p):
        x, y = float(p[0]), float(p[1])
        if mirror:
            y = -y
        for _ in range(quarter % 4):
            x, y = -y, x
        if angle:
            x, y = ca * x - sa * y, sa * x + ca * y
        return (x * scale + shift[0], y * scale + shift[1])

    obstacles = [Obstacle.of([f(q) for q in list(p.exterior.coords)[:-1]],
                             [[f(q) for q in list(h.coords)[:-1]] for h in p.interiors]) for p in polys]
    return Scene(f(S), f(T), obstacles, name=f"deg-{kind}-{where}")


@st.composite
def degenerate_scenes(draw, kinds=DEGENERATE_KINDS):
    kind = draw(st.sampled_from(kinds))
    u = draw(st.lists(st.floats(0, 1), min_size=12, max_size=12))
    return degenerate_scene(kind, u, where=draw(st.integers(0, 3)), swap=draw(st.booleans()),
                            quarter=draw(st.integers(0, 3)), mirror=draw(st.booleans()),
                            scale=draw(st.sampled_from([1.0, 2.0**-10, 1e-3, 1e3, 1024.0])),
                            shift=draw(st.sampled_from([(0.0, 0.0), (1e6, 0.0), (1e6, -1e6), (-2.5e5, 7.0)])),
                            angle=draw(st.sampled_from([0.0, 0.0, 0.0, 1e-9, 0.3, -2.2])))
