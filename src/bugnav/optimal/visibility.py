"""The exact Euclidean shortest path among polygon obstacles: the reduced visibility graph + A*.

The free space is the plane minus the open interiors of the obstacles, so a path may slide along an
edge or touch a vertex (grazing is free motion, as everywhere in bugnav). A shortest path is a polyline
that bends only at obstacle vertices that are *convex* as seen from the obstacle (the material turns
left when its ring is walked with the interior on the left), and every one of its segments is
*tangent* at each such vertex: the supporting line of the segment does not enter the obstacle
locally there. Keeping only those vertices and those segments gives the reduced visibility graph
(see ``docs/optimal.md``).

:class:`VisibilityGraph` (:func:`prepare_shortest_paths`) prepares the geometry in O(n) and expands
the graph lazily from each query: when A* expands a node, a flood over the grid cells that are not
hidden behind the edges met so far (:func:`_flood`), restricted to the directions a taut path can
leave the node in, collects the candidate nodes, and each is given exactly the full build's pair test.
:class:`FullVisibilityGraph` is the full build (every node pair tested up front), kept as the reference:
both give the same answers bit for bit. The segment tests are numba kernels that visit the cells of
the shared uniform grid (:mod:`bugnav.geometry.grid`) a segment widened by 2 tolerances meets; every
comparison uses the scene's :class:`~bugnav.geometry.tolerance.Tolerance`: ``length`` for positions,
``angle`` for directions.
"""

from __future__ import annotations

import heapq
import math
import threading
from collections.abc import Sequence

import numpy as np
from numba import njit

from bugnav.geometry.grid import SegmentGrid, slab_cols, slab_rows
from bugnav.geometry.polygons import clean_ring, oriented, ring_neighbours
from bugnav.geometry.tolerance import Tolerance
from bugnav.world.arrays import SceneArrays
from bugnav.world.scene import Obstacle, Point, Scene
from bugnav.world.world import World, _world_order

# The interior wedge of the obstacle at a vertex, swept counter-clockwise from the outgoing edge
# direction ("out") to the direction back along the incoming edge ("back").
KIND_CONVEX = 1  # wedge < 180 deg: a candidate bend point of shortest paths
KIND_STRAIGHT = 0  # wedge = 180 deg (within the angle tolerance): the interior is the left half-plane
KIND_REFLEX = -1  # wedge > 180 deg
KIND_SPIKE = 2  # wedge = 0 deg (a zero-width needle): no direction enters it

# Size of the uniform grid over the edges that the segment tests walk.
CELLS_PER_EDGE = 1.0

# The lazy graph's flood (:func:`_flood`): angular bins around the flooded point, and the margins that
# make "hidden behind an edge" imply "blocked by rule 1" with more than 100 tolerances to spare.
OCC_BINS = 2048
OCC_ANGLE = 1e-4  # radians cut from both ends of an edge's angular span
OCC_LINE = 1e6  # an occluding edge's line passes at least this many length tolerances from the point
OCC_FAR = 1.001  # hidden only beyond this factor x the edge's farther endpoint's distance


# --------------------------------------------------------------------------------------------------
# numba kernels
# --------------------------------------------------------------------------------------------------


@njit(cache=True)
def _enters(kind, ox, oy, bx, by, wx, wy, eps):
    """True if the unit direction w points strictly into the interior wedge (out -> back, CCW)."""
    c_ow = ox * wy - oy * wx  # sin(angle from out to w)
    c_wb = wx * by - wy * bx  # sin(angle from w to back)
    if kind == KIND_CONVEX:
        return c_ow > eps and c_wb > eps
    if kind == KIND_REFLEX:
        return c_ow > eps or c_wb > eps
    if kind == KIND_STRAIGHT:
        return c_ow > eps
    return False


@njit(cache=True)
def _edge_blocks(i, ax, ay, bx, by, uhx, uhy, length, verts, nxt, wedge, kind, tol, eps):
    """True if edge i or its first vertex i stops the segment ab (unit direction uh, length > tol).

    Blocked by (1) a proper crossing of the edge, (2) the vertex on the open segment with either
    direction of the segment pointing strictly into the interior wedge there, (3) an endpoint on the
    vertex, or on the open edge, with the segment leaving it strictly into the interior. Running along
    the edge or touching the vertex is free.
    """
    vx = verts[i, 0]
    vy = verts[i, 1]
    dx = vx - ax
    dy = vy - ay
    hi = uhx * dy - uhy * dx  # signed distance of vertex i from the line ab (left > 0)
    if abs(hi) <= tol:
        t = uhx * dx + uhy * dy
        if t >= -tol and t <= length + tol:
            ox = wedge[i, 0]
            oy = wedge[i, 1]
            bkx = wedge[i, 2]
            bky = wedge[i, 3]
            k = kind[i]
            if t <= tol:  # vertex at a: only the direction a -> b matters
                return _enters(k, ox, oy, bkx, bky, uhx, uhy, eps)
            if t >= length - tol:  # vertex at b: only b -> a
                return _enters(k, ox, oy, bkx, bky, -uhx, -uhy, eps)
            return (_enters(k, ox, oy, bkx, bky, uhx, uhy, eps)
                    or _enters(k, ox, oy, bkx, bky, -uhx, -uhy, eps))
        return False  # an edge from a vertex on the line cannot cross it properly
    j = nxt[i]
    hj = uhx * (verts[j, 1] - ay) - uhy * (verts[j, 0] - ax)
    if (hi > tol and hj < -tol) or (hi < -tol and hj > tol):
        ex = verts[j, 0] - vx
        ey = verts[j, 1] - vy
        le = math.sqrt(ex * ex + ey * ey)
        ehx = ex / le
        ehy = ey / le
        ha = ehx * (ay - vy) - ehy * (ax - vx)
        hb = ehx * (by - vy) - ehy * (bx - vx)
        if (ha > tol and hb < -tol) or (ha < -tol and hb > tol):
            return True  # proper crossing
        s = ehx * uhy - ehy * uhx  # sin(angle from the edge to a -> b); interior on the left
        if abs(ha) <= tol and s > eps:
            return True  # a on the open edge, leaving into the interior
        if abs(hb) <= tol and -s > eps:
            return True  # b on the open edge, the segment arrives from the interior
    return False


@njit(cache=True)
def _segment_free(ax, ay, bx, by, verts, nxt, wedge, kind, gx0, gy0, cs, nx, ny, cstart, cedge, stamp, qid,
                  tol, eps):
    """True iff the closed segment ab does not enter the interior of any obstacle.

    Walks the grid cells the segment (widened by 2 tol) meets, from a towards b, testing each edge
    once (``stamp[e] == qid`` marks it done for this query). A segment strictly inside an obstacle
    without touching its boundary is excluded by the caller: its endpoints are vertices, or points
    checked with :func:`_in_material`.
    """
    ux = bx - ax
    uy = by - ay
    length = math.sqrt(ux * ux + uy * uy)
    if length <= tol:
        return True
    uhx = ux / length
    uhy = uy / length
    pad = 2.0 * tol
    c0, c1 = slab_cols(ax, bx, gx0, cs, nx, pad)
    nc = c1 - c0 + 1
    for ci in range(nc):
        c = c0 + ci if bx >= ax else c1 - ci
        r0, r1 = slab_rows(ax, ay, bx, by, c, gx0, gy0, cs, ny, pad)
        for ri in range(r1 - r0 + 1):
            r = r0 + ri if by >= ay else r1 - ri
            k = r * nx + c
            for q in range(cstart[k], cstart[k + 1]):
                e = cedge[q]
                if stamp[e] == qid:
                    continue
                stamp[e] = qid
                if _edge_blocks(e, ax, ay, bx, by, uhx, uhy, length, verts, nxt, wedge, kind, tol, eps):
                    return False
    return True


@njit(cache=True, inline="always")
def _near_edge(i, px, py, verts, nxt, tol):
    """Is p within tol of edge i (vertex i to vertex nxt[i])?"""
    j = nxt[i]
    x0 = verts[i, 0]
    y0 = verts[i, 1]
    ex = verts[j, 0] - x0
    ey = verts[j, 1] - y0
    ee = ex * ex + ey * ey
    t = ((px - x0) * ex + (py - y0) * ey) / ee
    t = min(1.0, max(0.0, t))
    qx = x0 + t * ex - px
    qy = y0 + t * ey - py
    return qx * qx + qy * qy <= tol * tol


@njit(cache=True, inline="always")
def _crossing_x(i, py, verts, nxt):
    """Where edge i (vertex i to vertex nxt[i]) crosses the horizontal line y = py, half-open in y (the
    crossing-number rule); -inf if it does not cross it."""
    j = nxt[i]
    x0 = verts[i, 0]
    y0 = verts[i, 1]
    x1 = verts[j, 0]
    y1 = verts[j, 1]
    if (y0 > py) != (y1 > py):
        return x0 + (py - y0) * (x1 - x0) / (y1 - y0)
    return -math.inf


@njit(cache=True)
def _in_material(px, py, verts, nxt, tol):
    """True iff p lies strictly inside an obstacle (farther than tol from every edge).

    Obstacles are disjoint and properly nested (an island inside a hole), so p is in material iff
    an odd number of rings contain it.
    """
    inside = False
    for i in range(verts.shape[0]):
        if _near_edge(i, px, py, verts, nxt, tol):
            return False  # on the boundary: touching, not inside
        if _crossing_x(i, py, verts, nxt) > px:
            inside = not inside
    return inside


@njit(cache=True)
def _in_material_grid(px, py, verts, nxt, gx0, gy0, cs, nx, ny, cstart, cedge, tol):
    """:func:`_in_material` through the edge grid, the same answer: an edge within tol of p is
    registered in p's cell (edges are registered widened by 2 tol), and the edges the ray from p to
    the right crosses are those of p's row from p's column on, each counted in the cell that holds
    its crossing. A p outside the grid's box is left to the scan."""
    if not (gx0 <= px < gx0 + nx * cs and gy0 <= py < gy0 + ny * cs):
        return _in_material(px, py, verts, nxt, tol)
    c0 = min(int(math.floor((px - gx0) / cs)), nx - 1)
    row = min(int(math.floor((py - gy0) / cs)), ny - 1)
    k = row * nx + c0
    for q in range(cstart[k], cstart[k + 1]):
        if _near_edge(cedge[q], px, py, verts, nxt, tol):
            return False  # on the boundary: touching, not inside
    inside = False
    for c in range(c0, nx):
        k = row * nx + c
        for q in range(cstart[k], cstart[k + 1]):
            xc = _crossing_x(cedge[q], py, verts, nxt)
            if xc > px and min(max(int(math.floor((xc - gx0) / cs)), 0), nx - 1) == c:
                inside = not inside
    return inside


@njit(cache=True)
def _tangent(i, wx, wy, wedge, kind, eps):
    """True iff the line through vertex i with unit direction w does not enter the obstacle at i."""
    ox = wedge[i, 0]
    oy = wedge[i, 1]
    bx = wedge[i, 2]
    by = wedge[i, 3]
    k = kind[i]
    return not (_enters(k, ox, oy, bx, by, wx, wy, eps) or _enters(k, ox, oy, bx, by, -wx, -wy, eps))


@njit(cache=True)
def _build_edges(node, verts, nxt, wedge, kind, gx0, gy0, cs, nx, ny, cstart, cedge, tol, eps):
    """All bitangent, admissible segments between pairs of nodes (indices into ``node``)."""
    m = node.shape[0]
    stamp = np.full(verts.shape[0], -1, dtype=np.int64)
    qid = 0
    cap = 1024
    ea = np.empty(cap, dtype=np.int64)
    eb = np.empty(cap, dtype=np.int64)
    cnt = 0
    for a in range(m):
        i = node[a]
        xi = verts[i, 0]
        yi = verts[i, 1]
        for b in range(a + 1, m):
            j = node[b]
            wx = verts[j, 0] - xi
            wy = verts[j, 1] - yi
            d = math.sqrt(wx * wx + wy * wy)
            if d <= tol:
                continue
            wx /= d
            wy /= d
            if not _tangent(i, wx, wy, wedge, kind, eps) or not _tangent(j, wx, wy, wedge, kind, eps):
                continue
            qid += 1
            if not _segment_free(xi, yi, verts[j, 0], verts[j, 1], verts, nxt, wedge, kind,
                                 gx0, gy0, cs, nx, ny, cstart, cedge, stamp, qid, tol, eps):
                continue
            if cnt == cap:
                cap *= 2
                na = np.empty(cap, dtype=np.int64)
                nb = np.empty(cap, dtype=np.int64)
                na[:cnt] = ea[:cnt]
                nb[:cnt] = eb[:cnt]
                ea = na
                eb = nb
            ea[cnt] = a
            eb[cnt] = b
            cnt += 1
    return ea[:cnt].copy(), eb[:cnt].copy()


@njit(cache=True)
def _terminal_links(px, py, node, verts, nxt, wedge, kind, gx0, gy0, cs, nx, ny, cstart, cedge, tol, eps):
    """Distance from p to each node it can join by an admissible segment tangent at the node (else inf)."""
    m = node.shape[0]
    stamp = np.full(verts.shape[0], -1, dtype=np.int64)
    out = np.full(m, np.inf)
    for a in range(m):
        i = node[a]
        wx = verts[i, 0] - px
        wy = verts[i, 1] - py
        d = math.sqrt(wx * wx + wy * wy)
        if d <= tol:
            continue  # p is this vertex; its own links are computed from p directly
        if not _tangent(i, wx / d, wy / d, wedge, kind, eps):
            continue
        if _segment_free(px, py, verts[i, 0], verts[i, 1], verts, nxt, wedge, kind,
                         gx0, gy0, cs, nx, ny, cstart, cedge, stamp, a, tol, eps):
            out[a] = d
    return out


# --------------------------------------------------------------------------------------------------
# numba kernels of the lazy graph: the visible nodes of one point, found by a flood over the grid cells
# that are not hidden behind the edges met so far (see docs/optimal.md, "Lazy expansion")
# --------------------------------------------------------------------------------------------------


@njit(cache=True)
def _pang(dx, dy):
    """The pseudo-angle of direction (dx, dy) in [0, 4): 0 along +x, 1 along +y, 2 along -x, 3 along -y,
    monotone in the angle, and antipodes 2 apart. It changes by at most 1 per radian, so a margin of
    d in pseudo-angle is at least d radians."""
    if dy >= 0.0:
        if dx >= 0.0:
            s = dx + dy
            return dy / s if s > 0.0 else 0.0
        return 1.0 - dx / (dy - dx)
    if dx < 0.0:
        return 2.0 - dy / (-dx - dy)
    return 3.0 + dx / (dx - dy)


@njit(cache=True)
def _wrap4(a):
    """The pseudo-angle a brought into [0, 4)."""
    while a >= 4.0:
        a -= 4.0
    while a < 0.0:
        a += 4.0
    return a


@njit(cache=True)
def _wrap(a):
    """The pseudo-angle difference a brought into (-2, 2]."""
    while a > 2.0:
        a -= 4.0
    while a <= -2.0:
        a += 4.0
    return a


@njit(cache=True)
def _occluder(ax, ay, bx, by, line_min, tol):
    """True iff the edge from a to b (relative to the flooded point p) may hide points behind it: its
    line passes at least ``line_min`` from p."""
    ex = bx - ax
    ey = by - ay
    le = math.sqrt(ex * ex + ey * ey)
    return le > tol and abs(ax * ey - ay * ex) >= line_min * le


@njit(cache=True)
def _flood(px, py, vtx, wlo, whi, verts, nxt, wedge, kind, gx0, gy0, cs, nx, ny, cstart, cedge, ncstart, ncnode,
           cell_seen, estamp, ctr, occ, queue, cand, tol):
    """The nodes lying in the grid cells that may be visible from p: writes them into ``cand`` and
    returns their count. A superset of the nodes p sees; the caller tests each exactly.

    Cells are visited breadth first from p's cell (8-neighbours). ``occ[k]`` is a distance beyond
    which every point whose direction from p falls in angular bin k is hidden: an edge e (whose line
    passes at least OCC_LINE tolerances from p) covering the whole bin, shrunk by OCC_ANGLE at both
    ends, sets it to OCC_FAR x its farther endpoint's distance; any segment from p to such a point
    crosses e properly by more than 100 tolerances, which the exact test (rule 1) always blocks. A
    cell whose every bin is hidden before its nearest point is skipped and not flooded through; the
    cells along a free segment never are, so every visible node is reached.

    With ``vtx >= 0`` (p is that convex vertex) the bins deep inside the two cones that no tangent
    segment at the vertex can take (the interior wedge and its mirror, see :func:`_tangent`) start
    hidden. With ``wlo >= 0`` only the directions in the window from pseudo-angle ``wlo``
    counter-clockwise to ``whi`` (widened by 1e-6) are flooded: every other bin starts hidden.
    """
    ctr[0] += 1
    q = ctr[0]
    nb = occ.shape[0]
    bw = 4.0 / nb  # bins of pseudo-angle (_pang)
    for k in range(nb):
        occ[k] = np.inf
    if vtx >= 0 and kind[vtx] == KIND_CONVEX:
        a_out = _pang(wedge[vtx, 0], wedge[vtx, 1])
        width = _wrap(_pang(wedge[vtx, 2], wedge[vtx, 3]) - a_out)  # the wedge, in (0, 2)
        for side in range(2):
            lo = a_out + side * 2.0 + 1e-6
            hi = a_out + side * 2.0 + width - 1e-6
            for kk in range(int(math.ceil(lo / bw)), int(math.floor(hi / bw))):
                occ[kk % nb] = 0.0
    if wlo >= 0.0:
        lo = whi + 1e-6
        hi = lo + (4.0 - _wrap4(whi - wlo)) - 2e-6
        for kk in range(int(math.ceil(lo / bw)), int(math.floor(hi / bw))):
            occ[kk % nb] = 0.0
    line_min = OCC_LINE * tol
    inv = 1.0 / cs
    cx = min(max(int(math.floor((px - gx0) * inv)), 0), nx - 1)
    cy = min(max(int(math.floor((py - gy0) * inv)), 0), ny - 1)
    c = cy * nx + cx
    head = 0
    tail = 1
    queue[0] = c
    cell_seen[c] = q
    ncand = 0
    while head < tail:
        c = queue[head]
        head += 1
        cx = c % nx
        cy = c // nx
        x0 = gx0 + cx * cs
        y0 = gy0 + cy * cs
        x1 = x0 + cs
        y1 = y0 + cs
        ddx = max(x0 - px, 0.0, px - x1)
        ddy = max(y0 - py, 0.0, py - y1)
        dmin = math.sqrt(ddx * ddx + ddy * ddy)
        if dmin > 0.0:
            # the cell's angular range seen from p (p is outside the closed cell: less than pi wide)
            ac = _pang(0.5 * (x0 + x1) - px, 0.5 * (y0 + y1) - py)
            lo = 0.0
            hi = 0.0
            for corner in range(4):
                qx = x0 if corner == 0 or corner == 3 else x1
                qy = y0 if corner < 2 else y1
                d = _wrap(_pang(qx - px, qy - py) - ac)
                lo = min(lo, d)
                hi = max(hi, d)
            k0 = int(math.floor((ac + lo - 1e-9) / bw))
            k1 = int(math.floor((ac + hi + 1e-9) / bw))
            hidden = True
            for kk in range(k0, k1 + 1):
                if occ[kk % nb] >= dmin:
                    hidden = False
                    break
            if hidden:
                continue
        for k in range(ncstart[c], ncstart[c + 1]):
            cand[ncand] = ncnode[k]
            ncand += 1
        for k in range(cstart[c], cstart[c + 1]):
            e = cedge[k]
            if estamp[e] == q:
                continue
            estamp[e] = q
            ax = verts[e, 0] - px
            ay = verts[e, 1] - py
            j = nxt[e]
            bx = verts[j, 0] - px
            by = verts[j, 1] - py
            if not _occluder(ax, ay, bx, by, line_min, tol):
                continue  # p (nearly) on the edge's line: it hides nothing robustly
            a0 = _pang(ax, ay)
            a1 = _pang(bx, by)
            span = _wrap(a1 - a0)
            far = max(ax * ax + ay * ay, bx * bx + by * by)
            # with the next edge, when j is no silhouette vertex seen from p (the chain i, j, k keeps
            # turning the same way around p): the pair hides the bin of j's direction too
            k2 = nxt[j]
            if kind[j] != KIND_SPIKE:
                cx2 = verts[k2, 0] - px
                cy2 = verts[k2, 1] - py
                if _occluder(bx, by, cx2, cy2, line_min, tol):
                    span2 = _wrap(_pang(cx2, cy2) - a1)
                    if (span > 0.0 and span2 > 0.0) or (span < 0.0 and span2 < 0.0):
                        if abs(span + span2) < 1.9:
                            span = span + span2
                            far = max(far, cx2 * cx2 + cy2 * cy2)
            lo = a0 + min(0.0, span) + OCC_ANGLE
            hi = a0 + max(0.0, span) - OCC_ANGLE
            if hi - lo < bw:
                continue
            far = OCC_FAR * math.sqrt(far)
            for kk in range(int(math.ceil(lo / bw)), int(math.floor(hi / bw))):
                kb = kk % nb
                if occ[kb] > far:
                    occ[kb] = far
        for oy in range(-1, 2):
            ry = cy + oy
            if ry < 0 or ry >= ny:
                continue
            for ox in range(-1, 2):
                rx = cx + ox
                if rx < 0 or rx >= nx:
                    continue
                r = ry * nx + rx
                if cell_seen[r] != q:
                    cell_seen[r] = q
                    queue[tail] = r
                    tail += 1
    return ncand


@njit(cache=True)
def _hidden(px, py, qx, qy, occ):
    """True iff q is hidden from p by the bins of the flood that just ran (sound at any time)."""
    dx = qx - px
    dy = qy - py
    nb = occ.shape[0]
    k = int(math.floor(_pang(dx, dy) / (4.0 / nb))) % nb
    return math.sqrt(dx * dx + dy * dy) > occ[k]


@njit(cache=True)
def _node_links(a, wlo, whi, node, verts, nxt, wedge, kind, gx0, gy0, cs, nx, ny, cstart, cedge, ncstart, ncnode,
                cell_seen, estamp, stamp, ctr, occ, queue, cand, tol, eps):
    """The graph neighbours of node a: (node indices increasing, lengths). Each pair is tested exactly
    as the full build (:func:`_build_edges`) tests it - lower node index first - so the edges and
    their weights are the same bits."""
    i0 = node[a]
    ncand = _flood(verts[i0, 0], verts[i0, 1], i0, wlo, whi, verts, nxt, wedge, kind, gx0, gy0, cs, nx, ny, cstart,
                   cedge, ncstart, ncnode, cell_seen, estamp, ctr, occ, queue, cand, tol)
    nbr = np.empty(ncand, dtype=np.int64)
    cnt = 0
    for c in range(ncand):
        b = cand[c]
        if b == a or _hidden(verts[i0, 0], verts[i0, 1], verts[node[b], 0], verts[node[b], 1], occ):
            continue
        lo = min(a, b)
        hi = max(a, b)
        i = node[lo]
        j = node[hi]
        xi = verts[i, 0]
        yi = verts[i, 1]
        wx = verts[j, 0] - xi
        wy = verts[j, 1] - yi
        d = math.sqrt(wx * wx + wy * wy)
        if d <= tol:
            continue
        wx /= d
        wy /= d
        if not _tangent(i, wx, wy, wedge, kind, eps) or not _tangent(j, wx, wy, wedge, kind, eps):
            continue
        ctr[0] += 1
        if not _segment_free(xi, yi, verts[j, 0], verts[j, 1], verts, nxt, wedge, kind,
                             gx0, gy0, cs, nx, ny, cstart, cedge, stamp, ctr[0], tol, eps):
            continue
        nbr[cnt] = b
        cnt += 1
    nbr = np.sort(nbr[:cnt])
    w = np.empty(cnt)
    for k in range(cnt):
        lo = min(a, nbr[k])
        hi = max(a, nbr[k])
        w[k] = math.hypot(verts[node[hi], 0] - verts[node[lo], 0], verts[node[hi], 1] - verts[node[lo], 1])
    return nbr, w


@njit(cache=True)
def _point_links(px, py, inside, node, verts, nxt, wedge, kind, gx0, gy0, cs, nx, ny, cstart, cedge, ncstart,
                 ncnode, cell_seen, estamp, stamp, ctr, occ, queue, cand, tol, eps):
    """Distance from p to each node it joins by an admissible segment tangent at the node (else inf),
    tested exactly as :func:`_terminal_links`; only the flooded candidates when p is inside the grid's
    box (``inside``), every node otherwise."""
    m = node.shape[0]
    out = np.full(m, np.inf)
    if inside:
        ncand = _flood(px, py, -1, -1.0, -1.0, verts, nxt, wedge, kind, gx0, gy0, cs, nx, ny, cstart, cedge, ncstart,
                       ncnode, cell_seen, estamp, ctr, occ, queue, cand, tol)
    else:
        ncand = m
        for a in range(m):
            cand[a] = a
    for c in range(ncand):
        a = cand[c]
        i = node[a]
        if inside and _hidden(px, py, verts[i, 0], verts[i, 1], occ):
            continue
        wx = verts[i, 0] - px
        wy = verts[i, 1] - py
        d = math.sqrt(wx * wx + wy * wy)
        if d <= tol:
            continue
        if not _tangent(i, wx / d, wy / d, wedge, kind, eps):
            continue
        ctr[0] += 1
        if _segment_free(px, py, verts[i, 0], verts[i, 1], verts, nxt, wedge, kind,
                         gx0, gy0, cs, nx, ny, cstart, cedge, stamp, ctr[0], tol, eps):
            out[a] = d
    return out


@njit(cache=True)
def _taut_window(dx, dy, i, wedge):
    """The pseudo-angle window (lo, hi) of the directions in which a taut path arriving at the convex
    vertex i in direction (dx, dy) may leave: it wraps around the obstacle, so it leaves between the
    arriving direction and the side of the tangent cone (see :func:`_flood`) next to the interior
    wedge. (-1, -1) when the arriving direction lies in neither tangent cone (no pruning)."""
    a_in = _pang(dx, dy)
    a_out = _pang(wedge[i, 0], wedge[i, 1])
    a_back = _pang(wedge[i, 2], wedge[i, 3])
    # cone A from back to -out (counter-clockwise), cone B from -back to out
    if _wrap4(a_in - a_back) <= _wrap4(a_out + 2.0 - a_back):
        return a_back, a_in
    if _wrap4(a_in - a_back - 2.0) <= _wrap4(a_out - a_back - 2.0):
        return a_in, a_out
    return -1.0, -1.0


@njit(cache=True)
def _taut_side(dx, dy, i, wedge):
    """:func:`_taut_window` and the side of the tangent cone it lies on: (lo, hi, 0) for the window
    (back, a_in) of cone A, (lo, hi, 1) for (a_in, out) of cone B, (-1, -1, -1) for no pruning. On
    each side the window's fixed end is the same for every arriving direction, so two windows of one
    side are nested, the narrower inside the wider."""
    lo, hi = _taut_window(dx, dy, i, wedge)
    if lo < 0.0:
        return lo, hi, -1
    if lo == _pang(wedge[i, 2], wedge[i, 3]):
        return lo, hi, 0
    return lo, hi, 1


@njit(cache=True)
def _keep(nbr, w, adj_nb, adj_w, used):
    """Append a neighbour list to the kept buffers (grown by doubling): (its offset, adj_nb, adj_w)."""
    n0 = used[0]
    n = nbr.shape[0]
    if n0 + n > adj_nb.shape[0]:
        cap = max(2 * adj_nb.shape[0], n0 + n)
        nb2 = np.empty(cap, dtype=np.int64)
        w2 = np.empty(cap)
        nb2[:n0] = adj_nb[:n0]
        w2[:n0] = adj_w[:n0]
        adj_nb = nb2
        adj_w = w2
    adj_nb[n0:n0 + n] = nbr
    adj_w[n0:n0 + n] = w
    used[0] = n0 + n
    return n0, adj_nb, adj_w


@njit(cache=True)
def _lazy_astar(xy, sdist, tdist, sx, sy, tx, ty, taut, side_off, side_cnt, side_span, adj_off, adj_cnt, adj_nb,
                adj_w, used, node, verts, nxt, wedge, kind, gx0, gy0, cs, nx, ny, cstart, cedge, ncstart, ncnode,
                cell_seen, estamp, stamp, ctr, occ, queue, cand, tol, eps):
    """A* from S (id m) to T (id m+1) over nodes 0..m-1 of the reduced visibility graph, the graph built
    lazily: every neighbour list it computes is kept in ``adj_*`` for later queries on the same graph.
    (:class:`FullVisibilityGraph` passes its whole adjacency in ``adj_*``, so nothing is computed.)

    Without ``taut`` (or when the arriving direction gives no taut window) a node's whole neighbour
    list is computed the first time it is expanded (:func:`_node_links`), indexed by ``adj_off`` /
    ``adj_cnt``. With ``taut`` a node u arriving on side ``sd`` of its tangent cone floods only its
    taut window; the windows of one side all start at the same fixed end, so they are nested
    (:func:`_taut_side`). The list found is kept for (u, sd) with the window's width (``side_off[2u +
    sd]``, ``side_cnt``, ``side_span``). A later expansion (in this query or a later one) whose window
    is no wider reads the kept list, restricted to its own window (widened by 1e-6, as the flood): the
    kept flood found every visible node of the wider window, so nothing the exact test accepts is
    lost. A wider window is flooded (exactly as without the cache) and replaces the kept one.
    Returns (g(T), predecessors, adj_nb, adj_w) - the two buffers grow by doubling."""
    m = xy.shape[0]
    g = np.full(m + 2, np.inf)
    pred = np.full(m + 2, -1, dtype=np.int64)
    done = np.zeros(m + 2, dtype=np.bool_)
    s = m
    t = m + 1
    g[s] = 0.0
    heap = [(0.0, s)]
    while len(heap) > 0:
        _, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        if u == t:
            break
        gu = g[u]
        if u == s:
            for v in range(m):
                if sdist[v] < np.inf and gu + sdist[v] < g[v]:
                    g[v] = gu + sdist[v]
                    pred[v] = s
                    hx = xy[v, 0] - tx
                    hy = xy[v, 1] - ty
                    heapq.heappush(heap, (g[v] + math.sqrt(hx * hx + hy * hy), v))
            continue
        if tdist[u] < np.inf and gu + tdist[u] < g[t]:
            g[t] = gu + tdist[u]
            pred[t] = u
            heapq.heappush(heap, (g[t], t))
        used[1] += 1
        sd = -1
        tlo = -1.0
        thi = -1.0
        if taut:
            p = pred[u]
            px = sx if p == s else xy[p, 0]
            py = sy if p == s else xy[p, 1]
            tlo, thi, sd = _taut_side(xy[u, 0] - px, xy[u, 1] - py, node[u], wedge)
        tspan = _wrap4(thi - tlo)
        if sd >= 0 and adj_off[u] < 0:
            key = 2 * u + sd
            if side_off[key] < 0 or tspan > side_span[key]:  # none kept, or a narrower window kept
                nbr, w = _node_links(u, tlo, thi, node, verts, nxt, wedge, kind, gx0, gy0, cs, nx, ny, cstart, cedge,
                                     ncstart, ncnode, cell_seen, estamp, stamp, ctr, occ, queue, cand, tol, eps)
                off, adj_nb, adj_w = _keep(nbr, w, adj_nb, adj_w, used)
                side_off[key] = off
                side_cnt[key] = nbr.shape[0]
                side_span[key] = tspan
            k0 = side_off[key]
            k1 = k0 + side_cnt[key]
        else:
            if adj_off[u] < 0:
                nbr, w = _node_links(u, -1.0, -1.0, node, verts, nxt, wedge, kind, gx0, gy0, cs, nx, ny, cstart,
                                     cedge, ncstart, ncnode, cell_seen, estamp, stamp, ctr, occ, queue, cand, tol, eps)
                off, adj_nb, adj_w = _keep(nbr, w, adj_nb, adj_w, used)
                adj_off[u] = off
                adj_cnt[u] = nbr.shape[0]
            k0 = adj_off[u]
            k1 = k0 + adj_cnt[u]
        for k in range(k0, k1):
            v = adj_nb[k]
            if sd >= 0 and _wrap4(_pang(xy[v, 0] - xy[u, 0], xy[v, 1] - xy[u, 1]) - tlo + 1e-6) > tspan + 2e-6:
                continue  # outside this expansion's taut window
            nd = gu + adj_w[k]
            if nd < g[v]:
                g[v] = nd
                pred[v] = u
                hx = xy[v, 0] - tx
                hy = xy[v, 1] - ty
                heapq.heappush(heap, (nd + math.sqrt(hx * hx + hy * hy), v))
    return g[t], pred, adj_nb, adj_w


# --------------------------------------------------------------------------------------------------
# Python layer
# --------------------------------------------------------------------------------------------------


def _polyline_length(path: list[Point]) -> float:
    return math.fsum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(path, path[1:], strict=False))


def _rings_and_tol(source: Scene | World | Sequence[Obstacle],
                   tol: Tolerance | None) -> tuple[list[np.ndarray], Tolerance]:
    """The obstacles' rings, oriented with the interior on the left and cleaned exactly as
    :class:`World` does it, and the tolerance (the scene's unless ``tol`` is given).

    A World's rings are taken as they are; a Scene's are computed without building the World (its
    ring-walking structures are not needed here)."""
    if isinstance(source, World):
        return source.rings, tol if tol is not None else source.tol
    if isinstance(source, Scene):
        scene = source
    else:
        obstacles = [o if isinstance(o, Obstacle) else Obstacle.of(o) for o in source]
        p0 = obstacles[0].shell[0] if obstacles else (0.0, 0.0)
        scene = Scene(start=p0, goal=p0, obstacles=obstacles)
    a = SceneArrays.of(scene)
    if tol is not None and tol != a.tol:
        rings = [oriented(clean_ring(raw, tol.length), hole=ri > 0)
                 for obs in scene.obstacles for ri, raw in enumerate(obs.rings)]
        return rings, tol
    idx, sizes = _world_order(a)  # World's vectorised pass: bit for bit clean_ring + oriented, ring by ring
    pts = a.points[idx]
    bounds = np.concatenate([[0], np.cumsum(sizes)]).tolist()
    return [pts[bounds[k]:bounds[k + 1]] for k in range(len(sizes))], a.tol


class _Geometry:
    """What both graphs share: the flat vertex arrays, the wedge and kind of every vertex, the uniform
    grid over the edges, the nodes (convex vertices) and the exact segment predicates."""

    def __init__(self, source: Scene | World | Sequence[Obstacle], tol: Tolerance | None = None):
        rings, self.tol = _rings_and_tol(source, tol)
        self._prepare_geometry(rings)

    def _prepare_geometry(self, rings: list[np.ndarray]) -> None:
        tol = self.tol
        sizes = [len(r) for r in rings]
        verts = np.vstack(rings).astype(np.float64) if rings else np.zeros((0, 2))
        nxt, prv = ring_neighbours(sizes)
        out = verts[nxt] - verts
        back = verts[prv] - verts
        out /= np.hypot(out[:, 0], out[:, 1])[:, None]
        back /= np.hypot(back[:, 0], back[:, 1])[:, None]
        sin = out[:, 0] * back[:, 1] - out[:, 1] * back[:, 0]  # sin of the interior wedge angle
        cos = (out * back).sum(axis=1)
        kind = np.where(sin > tol.angle, KIND_CONVEX, KIND_REFLEX).astype(np.int64)
        flat = np.abs(sin) <= tol.angle
        kind[flat & (cos < 0)] = KIND_STRAIGHT
        kind[flat & (cos >= 0)] = KIND_SPIKE
        self._verts = verts
        self._nxt = nxt
        self._wedge = np.ascontiguousarray(np.hstack([out, back]))
        self._kind = kind
        self._make_grid()
        self._node = np.flatnonzero(kind == KIND_CONVEX).astype(np.int64)
        self.nodes = verts[self._node].copy()

    def _make_grid(self) -> None:
        """The uniform grid over the edges (:class:`~bugnav.geometry.grid.SegmentGrid`): about
        CELLS_PER_EDGE cells per edge over the vertices' box, cells at least 1000 length tolerances
        wide, every edge registered with a pad of 2 tolerances."""
        verts = self._verts
        n = len(verts)
        if n == 0:
            self._grid = (0.0, 0.0, 1.0, 1, 1, np.zeros(2, dtype=np.int64), np.zeros(0, dtype=np.int64))
            return
        x0, y0 = verts.min(axis=0)
        x1, y1 = verts.max(axis=0)
        w, h = float(x1 - x0), float(y1 - y0)
        cells = CELLS_PER_EDGE * n
        cs = max(math.sqrt(w * h / cells), max(w, h) / cells, 1e3 * self.tol.length)
        nx = int(w // cs) + 1
        ny = int(h // cs) + 1
        edges = np.hstack([verts, verts[self._nxt]])
        g = SegmentGrid(edges, float(x0), float(y0), cs, nx, ny, 2.0 * self.tol.length)
        self._grid = (g.gx0, g.gy0, g.cs, g.nx, g.ny, g.cstart, g.cseg)

    def _geom(self):
        return (self._verts, self._nxt, self._wedge, self._kind, *self._grid, self.tol.length, self.tol.angle)

    def segment_free(self, a: Point, b: Point) -> bool:
        """True iff the segment ab does not enter any obstacle's interior (grazing allowed)."""
        if self.in_obstacle(a) or self.in_obstacle(b):
            return False
        return self._segment_clear(a, b)

    def _segment_clear(self, a: Point, b: Point) -> bool:
        """:meth:`segment_free` for ends known not to lie in material."""
        g = self._geom()
        stamp = np.full(len(self._verts), -1, dtype=np.int64)
        ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
        return bool(_segment_free(ax, ay, bx, by, *g[:-2], stamp, 0, *g[-2:]))

    def in_obstacle(self, p: Point) -> bool:
        """True iff p lies strictly inside an obstacle (a point on a boundary is free)."""
        gx0, gy0, cs, nx, ny, cstart, cedge = self._grid
        if not len(self._verts):
            return False
        return bool(_in_material_grid(float(p[0]), float(p[1]), self._verts, self._nxt, gx0, gy0, cs, nx, ny,
                                      cstart, cedge, self.tol.length))

    def _trivial(self, s: Point, t: Point) -> tuple[float, list[Point]] | None:
        """The answer when no graph search is needed: S or T in material, or ST itself free."""
        if self.in_obstacle(s) or self.in_obstacle(t):
            return math.inf, []
        if self._segment_clear(s, t):
            path = [s, t]
            return _polyline_length(path), path
        return None

    def _path(self, s: Point, t: Point, pred: np.ndarray) -> tuple[float, list[Point]]:
        m = len(self._node)
        ids = []
        u = int(pred[m + 1])
        while u != m:
            ids.append(u)
            u = int(pred[u])
        path = [s] + [(float(self.nodes[k, 0]), float(self.nodes[k, 1])) for k in reversed(ids)] + [t]
        return _polyline_length(path), path


class VisibilityGraph(_Geometry):
    """Exact shortest paths among a set of obstacles, reusable for many (S, T) queries.

    ``VisibilityGraph(scene)`` (or a :class:`World`, or a sequence of :class:`Obstacle`) prepares the
    geometry: flat vertex arrays, the uniform grid over the edges and the nodes (the convex vertices),
    in O(n) - no edge of the graph is computed yet. :meth:`query` runs A* from S; the neighbours of a
    node are computed when A* expands it (a flood over the grid cells that may be visible from it,
    then the exact tangency and segment tests on the nodes found there), so a query costs what its
    own search touches. With ``taut`` (the default) a node expanded from a parent floods only the
    directions a taut path can leave it in (:func:`_taut_window`), and what it found is kept per
    (node, cone side): a later expansion whose window is no wider, in this query or a later one,
    reuses it without a flood (:func:`_lazy_astar`); with ``taut=False`` it floods every tangent
    direction and its whole neighbour list is kept for later queries. Either way the graph is the
    reduced visibility graph of :class:`FullVisibilityGraph`, edge for edge, and the answers are the
    same bits.

    With a Scene or World the tolerance is the scene's (``Tolerance.for_points(scene.points())``);
    with bare obstacles it is computed from their vertices unless ``tol`` is given. Queries on one
    graph are serialised by a lock (the scratch arrays and the cache are shared).

    Attributes
    ----------
    tol : the Tolerance used for every comparison
    nodes : (m, 2) array, the convex vertices (graph nodes)
    taut : whether queries prune to taut paths
    last_expanded : how many nodes the last query expanded
    expanded, links : how many nodes have a neighbour list (or a taut window's) kept, and how many
        (node, neighbour) entries the kept buffers hold (superseded narrower windows included)
    """

    def __init__(self, source: Scene | World | Sequence[Obstacle], tol: Tolerance | None = None,
                 taut: bool = True):
        super().__init__(source, tol)
        self.taut = taut
        m = len(self._node)
        gx0, gy0, cs, nx, ny = self._grid[:5]
        ncell = nx * ny
        # the nodes of every grid cell (CSR, increasing node index inside a cell)
        if m:
            ix = np.clip(np.floor((self.nodes[:, 0] - gx0) / cs), 0, nx - 1).astype(np.int64)
            iy = np.clip(np.floor((self.nodes[:, 1] - gy0) / cs), 0, ny - 1).astype(np.int64)
            cell = iy * nx + ix
        else:
            cell = np.zeros(0, dtype=np.int64)
        self._ncnode = np.argsort(cell, kind="stable").astype(np.int64)
        self._ncstart = np.zeros(ncell + 1, dtype=np.int64)
        np.cumsum(np.bincount(cell, minlength=ncell), out=self._ncstart[1:])
        # the flood's and the segment tests' scratch (stamps compared with a running counter)
        self._cell_seen = np.zeros(ncell, dtype=np.int64)
        self._estamp = np.zeros(len(self._verts), dtype=np.int64)
        self._stamp = np.zeros(len(self._verts), dtype=np.int64)
        self._ctr = np.zeros(1, dtype=np.int64)
        self._occ = np.empty(OCC_BINS)
        self._queue = np.empty(ncell, dtype=np.int64)
        self._cand = np.empty(max(m, 1), dtype=np.int64)
        # the lazily built adjacency
        self._side_off = np.full(2 * m, -1, dtype=np.int64)  # taut windows kept per (node, cone side)
        self._side_cnt = np.zeros(2 * m, dtype=np.int64)
        self._side_span = np.zeros(2 * m)  # the pseudo-angle width of each kept window
        self._adj_off = np.full(m, -1, dtype=np.int64)
        self._adj_cnt = np.zeros(m, dtype=np.int64)
        self._adj_nb = np.empty(1024, dtype=np.int64)
        self._adj_w = np.empty(1024)
        self._used = np.zeros(2, dtype=np.int64)  # stored links, expansions of the last query
        self._lock = threading.Lock()
        self._box = (float(gx0), float(gy0), float(gx0 + nx * cs), float(gy0 + ny * cs))

    @property
    def expanded(self) -> int:
        return int(((self._adj_off >= 0) | (self._side_off[0::2] >= 0) | (self._side_off[1::2] >= 0)).sum())

    @property
    def links(self) -> int:
        return int(self._used[0])

    @property
    def last_expanded(self) -> int:
        """How many nodes the last query expanded (each one flood)."""
        return int(self._used[1])

    def _scratch(self):
        return (self._ncstart, self._ncnode, self._cell_seen, self._estamp, self._stamp, self._ctr, self._occ,
                self._queue, self._cand)

    def _inside(self, p: Point) -> bool:
        x0, y0, x1, y1 = self._box
        return x0 <= p[0] < x1 and y0 <= p[1] < y1

    def _point_links(self, p: Point) -> np.ndarray:
        g = self._geom()
        return _point_links(p[0], p[1], self._inside(p), self._node, *g[:-2], *self._scratch(), *g[-2:])

    def neighbours(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """The graph neighbours of node ``k`` (node indices, increasing) and the edge lengths."""
        g = self._geom()
        with self._lock:
            return _node_links(int(k), -1.0, -1.0, self._node, *g[:-2], *self._scratch(), *g[-2:])

    def query(self, s: Point, t: Point) -> tuple[float, list[Point]]:
        """The shortest path from s to t: ``(length, [s, ..., t])``, or ``(math.inf, [])``."""
        s = (float(s[0]), float(s[1]))
        t = (float(t[0]), float(t[1]))
        done = self._trivial(s, t)
        if done is not None:
            return done
        g = self._geom()
        with self._lock:
            sdist = self._point_links(s)
            tdist = self._point_links(t)
            self._used[1] = 0
            gt, pred, self._adj_nb, self._adj_w = _lazy_astar(
                self.nodes, sdist, tdist, s[0], s[1], t[0], t[1], self.taut, self._side_off, self._side_cnt,
                self._side_span, self._adj_off, self._adj_cnt,
                self._adj_nb, self._adj_w, self._used, self._node, *g[:-2], *self._scratch(), *g[-2:])
        if not math.isfinite(gt):
            return math.inf, []
        return self._path(s, t, pred)


class FullVisibilityGraph(_Geometry):
    """The reference: the whole reduced visibility graph built up front by testing every pair of nodes
    (O(m^2) tangency tests; minutes and gigabytes on a 100 000-vertex map). Same constructor and
    :meth:`query` as :class:`VisibilityGraph`, which must give the same answers bit for bit; kept as
    the tests' oracle and for reading the whole graph.

    Attributes (besides ``tol`` and ``nodes``): ``edges`` (k, 2) node index pairs (lower first) joined
    by an admissible bitangent segment, ``weights`` (k,) their lengths.
    """

    def __init__(self, source: Scene | World | Sequence[Obstacle], tol: Tolerance | None = None):
        super().__init__(source, tol)
        ea, eb = _build_edges(self._node, *self._geom())
        self.edges = np.stack([ea, eb], axis=1) if len(ea) else np.zeros((0, 2), dtype=np.int64)
        d = self.nodes[eb] - self.nodes[ea]
        self.weights = np.hypot(d[:, 0], d[:, 1])
        m = len(self._node)
        # CSR adjacency, both directions
        src = np.concatenate([ea, eb])
        dst = np.concatenate([eb, ea])
        w = np.concatenate([self.weights, self.weights])
        order = np.lexsort((dst, src))
        self._indices = dst[order].astype(np.int64)
        self._adj_w = w[order].astype(np.float64)
        self._indptr = np.zeros(m + 1, dtype=np.int64)
        np.cumsum(np.bincount(src, minlength=m), out=self._indptr[1:])

    def query(self, s: Point, t: Point) -> tuple[float, list[Point]]:
        """The shortest path from s to t: ``(length, [s, ..., t])``, or ``(math.inf, [])``."""
        s = (float(s[0]), float(s[1]))
        t = (float(t[0]), float(t[1]))
        done = self._trivial(s, t)
        if done is not None:
            return done
        geom = self._geom()
        sdist = _terminal_links(s[0], s[1], self._node, *geom)
        tdist = _terminal_links(t[0], t[1], self._node, *geom)
        # the lazy graph's A* loop, with every neighbour list given: it never floods (nor needs the scratch)
        m = len(self._node)
        i1 = np.zeros(1, dtype=np.int64)
        f1 = np.zeros(1)
        g, pred, _, _ = _lazy_astar(
            self.nodes, sdist, tdist, s[0], s[1], t[0], t[1], False, np.full(2 * m, -1, dtype=np.int64),
            np.zeros(2 * m, dtype=np.int64), np.zeros(2 * m), self._indptr[:-1].copy(), np.diff(self._indptr),
            self._indices, self._adj_w, np.zeros(2, dtype=np.int64), self._node, *geom[:-2],
            i1, i1, i1, i1, i1, i1, f1, i1, i1, *geom[-2:])
        if not math.isfinite(g):
            return math.inf, []
        return self._path(s, t, pred)
