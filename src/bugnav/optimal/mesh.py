"""Exact Euclidean shortest paths by interval search over a navigation mesh (Polyanya).

The free space is triangulated once (a constrained Delaunay triangulation of the obstacles' edges
inside a box around them, ``pythoncdt``; the triangles inside obstacles are told apart by their
depth, the number of constraint edges between them and the outside), and the free triangles are
merged into convex polygons (:func:`_polygons`). A query is Polyanya's search (Cui, Harabor &
Grastien, IJCAI 2017): a search node is a *root* (S, or an obstacle vertex the path turns at) and an
*interval* of a mesh edge that the root sees, with the polygon behind it; its f value is the length
to the root plus a lower bound on the rest through the interval (the target reflected across the
interval's line when it lies on the root's side). Expanding a node projects the interval through
its polygon: the parts of the polygon's far edges inside the cone from the root are *observable*
successors (same root); the parts outside the cone, behind an interval end that is an obstacle
corner, are *non-observable* successors rooted at that corner. A node whose root is a vertex of its
polygon (a "fan": the path just turned there) sees the whole polygon.
Roots reached again with a longer g are pruned (Polyanya's root-level pruning). Every turn is at an
obstacle vertex, so the answer is the reduced visibility graph's (:mod:`bugnav.optimal.visibility`)
shortest path; ``docs/optimal.md`` says what is compared with what, and how.

Corners (vertices a path may turn at) are the obstacle vertices that are convex or straight in the
tolerance's sense (:data:`~bugnav.optimal.visibility.KIND_CONVEX`, ``KIND_STRAIGHT``): the convex
ones are the reduced graph's nodes; a path runs straight through a straight one (a zero turn, then
dropped from the returned path). Every position comparison uses the scene's tolerance.
"""

from __future__ import annotations

import heapq
import math
import threading
from collections.abc import Sequence

import numpy as np
from numba import njit

from bugnav.geometry.tolerance import Tolerance
from bugnav.optimal.visibility import KIND_CONVEX, KIND_STRAIGHT, VisibilityGraph, _Geometry, _polyline_length
from bugnav.world.scene import Obstacle, Point, Scene
from bugnav.world.world import World

BOX_MARGIN = 0.25  # the meshed box: the vertices' box grown by this fraction of its size (+ 1000 tol)
SEED_CELLS = 64  # point location starts from the triangle of a coarse SEED_CELLS x SEED_CELLS grid
NODE_CAP = 4096  # initial capacity of a query's search node arrays (grown by doubling)
MAX_NODES_PER_TRIANGLE = 8  # a safety net: a search generating more nodes than this x triangles gives up
MERGE_MIN_SIN = 1e-6  # a merged polygon turns by more than this sine (x 1000 the angle tolerance) at every vertex

# search node fields: nf[k] = (g, Lx, Ly, Rx, Ry), ni[k] = (root, va, vb, tri, parent, kind)
# and the kind of node in ni[k, 5]
NODE_CONE, NODE_FAN, NODE_TURN, NODE_TARGET = 0, 1, 2, 3


@njit(cache=True)
def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


@njit(cache=True)
def _seg_dist(px, py, ax, ay, bx, by):
    """Distance from p to the closed segment ab."""
    ex = bx - ax
    ey = by - ay
    ee = ex * ex + ey * ey
    t = 0.0 if ee == 0.0 else ((px - ax) * ex + (py - ay) * ey) / ee
    t = min(1.0, max(0.0, t))
    qx = ax + t * ex - px
    qy = ay + t * ey - py
    return math.sqrt(qx * qx + qy * qy)


@njit(cache=True)
def _locate(px, py, t0, P, TV, TN):
    """A triangle of the whole triangulation whose closed interior holds p (a walk from t0), or -1."""
    t = t0
    nt = TV.shape[0]
    limit = 4 * int(math.sqrt(nt)) + 1000
    for step in range(limit):
        moved = False
        for kk in range(3):
            k = (kk + step) % 3  # a rotating first edge: the walk cannot cycle for long
            a = TV[t, k]
            b = TV[t, (k + 1) % 3]
            if _cross(P[b, 0] - P[a, 0], P[b, 1] - P[a, 1], px - P[a, 0], py - P[a, 1]) < 0.0:
                n = TN[t, k]
                if n < 0:
                    return -1
                t = n
                moved = True
                break
        if not moved:
            return t
    for t in range(nt):  # the walk did not settle: scan
        inside = True
        for k in range(3):
            a = TV[t, k]
            b = TV[t, (k + 1) % 3]
            if _cross(P[b, 0] - P[a, 0], P[b, 1] - P[a, 1], px - P[a, 0], py - P[a, 1]) < 0.0:
                inside = False
                break
        if inside:
            return t
    return -1


@njit(cache=True)
def _near_tris(px, py, t0, P, TV, TN, tol):
    """The triangles whose closed interior is within tol of p: a breadth-first walk from t0 across
    the edges within tol of p (one triangle when p is inside, two on an edge, a fan at a vertex)."""
    out = [t0]
    head = 0
    while head < len(out):
        t = out[head]
        head += 1
        for k in range(3):
            a = TV[t, k]
            b = TV[t, (k + 1) % 3]
            n = TN[t, k]
            if n < 0 or _seg_dist(px, py, P[a, 0], P[a, 1], P[b, 0], P[b, 1]) > tol:
                continue
            seen = False
            for u in out:
                if u == n:
                    seen = True
                    break
            if not seen:
                out.append(n)
    return out


@njit(cache=True)
def _cut(rx, ry, qx, qy, ax, ay, bx, by, tol):
    """Where the line from r through q meets the segment ab (clamped to it); within tol of an end,
    that end exactly (so an interval that ends at a vertex is recognised as ending there)."""
    dx = qx - rx
    dy = qy - ry
    ex = bx - ax
    ey = by - ay
    den = _cross(dx, dy, ex, ey)
    s = 0.0 if den == 0.0 else _cross(dx, dy, rx - ax, ry - ay) / den  # a + s e on the line r + u d
    s = min(1.0, max(0.0, s))
    x = ax + s * ex
    y = ay + s * ey
    if math.hypot(x - ax, y - ay) <= tol:
        return ax, ay
    if math.hypot(x - bx, y - by) <= tol:
        return bx, by
    return x, y


@njit(cache=True)
def _h(rx, ry, lx, ly, qx, qy, tx, ty):
    """Polyanya's heuristic: a lower bound on the length from root r through the interval [l, q]
    (l the left end seen from r, q the right) to t; t reflected across the interval's line when it
    lies on r's side."""
    ex = qx - lx
    ey = qy - ly
    sr = _cross(ex, ey, rx - lx, ry - ly)
    st = _cross(ex, ey, tx - lx, ty - ly)
    if (sr > 0.0 and st > 0.0) or (sr < 0.0 and st < 0.0):
        ee = ex * ex + ey * ey
        if ee > 0.0:
            k = 2.0 * st / ee
            tx = tx + k * ey
            ty = ty - k * ex
    # within the cone from r (right ray r->q, left ray r->l)?
    if _cross(qx - rx, qy - ry, tx - rx, ty - ry) < 0.0:  # right of the right ray
        return math.hypot(qx - rx, qy - ry) + math.hypot(tx - qx, ty - qy)
    if _cross(lx - rx, ly - ry, tx - rx, ty - ry) > 0.0:  # left of the left ray
        return math.hypot(lx - rx, ly - ry) + math.hypot(tx - lx, ty - ly)
    return math.hypot(tx - rx, ty - ry)


@njit(cache=True)
def _grow(nf, ni, cnt):
    if cnt < nf.shape[0]:
        return nf, ni
    nf2 = np.empty((2 * nf.shape[0], nf.shape[1]))
    ni2 = np.empty((2 * ni.shape[0], ni.shape[1]), dtype=np.int64)
    nf2[:cnt] = nf[:cnt]
    ni2[:cnt] = ni[:cnt]
    return nf2, ni2


@njit(cache=True)
def _convex_turn(P, y, a, x, min_sin):
    """Whether the boundary y -> a -> x turns left at a by more than min_sin (the sine of the turn)."""
    ux = P[a, 0] - P[y, 0]
    uy = P[a, 1] - P[y, 1]
    wx = P[x, 0] - P[a, 0]
    wy = P[x, 1] - P[a, 1]
    return _cross(ux, uy, wx, wy) > min_sin * math.hypot(ux, uy) * math.hypot(wx, wy)


@njit(cache=True)
def _polygons(P, TV, NB, free, order, merge, min_sin):
    """The free triangles merged into convex polygons (Hertel-Mehlhorn: a diagonal shared by two free
    polygons is removed when both of its ends stay convex, by more than ``min_sin``; diagonals tried in
    ``order``, longest first). Without ``merge``, one polygon per free triangle.

    Returns (PS, PV, PN, tri_poly): polygon p's vertices are PV[PS[p]:PS[p+1]], counter-clockwise; PN
    at the same place is the polygon across the edge from that vertex to the next (-1: an obstacle's
    edge or the box); tri_poly the polygon of every triangle (-1 when not free)."""
    nt = TV.shape[0]
    nh = 3 * nt
    nxt = np.empty(nh, dtype=np.int64)
    prv = np.empty(nh, dtype=np.int64)
    twin = np.full(nh, -1, dtype=np.int64)
    alive = np.zeros(nh, dtype=np.bool_)
    org = np.empty(nh, dtype=np.int64)
    uf = np.arange(nt)
    for t in range(nt):
        for k in range(3):
            h = 3 * t + k
            org[h] = TV[t, k]
            if not free[t]:
                continue
            alive[h] = True
            nxt[h] = 3 * t + (k + 1) % 3
            prv[h] = 3 * t + (k + 2) % 3
            n = NB[t, k]
            if n >= 0:
                b = TV[t, (k + 1) % 3]
                for kk in range(3):
                    if TV[n, kk] == b:
                        twin[h] = 3 * n + kk
    if merge:
        for h in order:
            tw = twin[h]
            if tw < 0 or not alive[h] or not alive[tw]:
                continue
            if not _convex_turn(P, org[prv[h]], org[h], org[nxt[nxt[tw]]], min_sin):
                continue
            if not _convex_turn(P, org[prv[tw]], org[tw], org[nxt[nxt[h]]], min_sin):
                continue
            ph = prv[h]
            nh_ = nxt[h]
            pt = prv[tw]
            nt_ = nxt[tw]
            nxt[ph] = nt_
            prv[nt_] = ph
            nxt[pt] = nh_
            prv[nh_] = pt
            alive[h] = False
            alive[tw] = False
            a = h // 3
            while uf[a] != a:
                a = uf[a]
            b = tw // 3
            while uf[b] != b:
                b = uf[b]
            uf[max(a, b)] = min(a, b)
    poly_of = np.full(nh, -1, dtype=np.int64)
    PS = np.empty(nt + 1, dtype=np.int64)
    PV = np.empty(nh, dtype=np.int64)
    PH = np.empty(nh, dtype=np.int64)
    root_poly = np.full(nt, -1, dtype=np.int64)
    npoly = 0
    cnt = 0
    for h0 in range(nh):
        if not alive[h0] or poly_of[h0] >= 0:
            continue
        PS[npoly] = cnt
        h = h0
        while True:
            poly_of[h] = npoly
            PV[cnt] = org[h]
            PH[cnt] = h
            cnt += 1
            h = nxt[h]
            if h == h0:
                break
        a = h0 // 3
        while uf[a] != a:
            a = uf[a]
        root_poly[a] = npoly
        npoly += 1
    PS[npoly] = cnt
    PN = np.full(cnt, -1, dtype=np.int64)
    for i in range(cnt):
        tw = twin[PH[i]]
        if tw >= 0 and alive[tw]:
            PN[i] = poly_of[tw]
    tri_poly = np.full(nt, -1, dtype=np.int64)
    for t in range(nt):
        if free[t]:
            a = t
            while uf[a] != a:
                a = uf[a]
            tri_poly[t] = root_poly[a]
    return PS[:npoly + 1].copy(), PV[:cnt].copy(), PN, tri_poly


@njit(cache=True)
def _push(nf, ni, cnt, heap, root, rx, ry, g, lx, ly, qx, qy, va, vb, poly, parent, tx, ty, kind, tol, skip, ub):
    """Append a search node (root, g, interval [l, q] on the edge va -> vb of polygon poly) and push it;
    skipped when poly is -1 (the edge is an obstacle's) or the interval is a point (unless a fan).

    ``kind``: NODE_CONE (an interval seen from the root), NODE_FAN (the root is an end of the edge: it
    sees all of poly) or NODE_TURN (the root is an end of the edge and the path just turned there: it
    sees the part of poly beyond the ray from the previous root, which (lx, ly) holds).

    Also skipped: a node into a dead end (``skip[poly]``: a polygon whose only free neighbour is the one
    the node comes from, and that does not hold t: nothing lies beyond it), and a node whose f is no
    less than ``ub[0]``, the shortest way to t found so far."""
    if poly < 0 or skip[poly]:
        return nf, ni, cnt
    if kind == NODE_CONE and math.hypot(qx - lx, qy - ly) <= tol:
        return nf, ni, cnt
    if kind != NODE_CONE:
        h = math.hypot(tx - rx, ty - ry)
    else:
        h = _h(rx, ry, lx, ly, qx, qy, tx, ty)
    if g + h >= ub[0]:
        return nf, ni, cnt
    nf, ni = _grow(nf, ni, cnt)
    nf[cnt, 0] = g
    nf[cnt, 1] = lx
    nf[cnt, 2] = ly
    nf[cnt, 3] = qx
    nf[cnt, 4] = qy
    ni[cnt, 0] = root
    ni[cnt, 1] = va
    ni[cnt, 2] = vb
    ni[cnt, 3] = poly
    ni[cnt, 4] = parent
    ni[cnt, 5] = kind
    heapq.heappush(heap, (g + h, cnt))
    return nf, ni, cnt + 1


@njit(cache=True)
def _search(sx, sy, tx, ty, s_polys, t_polys, P, PS, PV, PN, corner, W, tol, eps, max_nodes, best, turn_from,
            turn_g, is_t, skip, dead):
    """Polyanya from s to t. Returns (node arrays, index of the target node or -1, nodes expanded): the
    target node's g is the length, and its parent chain gives the roots (the turns) back to s."""
    # best (per vertex), turn_from / turn_g (per vertex and side: the root and g of the last turn made
    # there) and is_t come in reset (inf, -2, inf, False) and leave reset: only what the search touched
    # is written back
    touched = [0]
    touched.pop()
    ub = np.full(1, np.inf)
    for t in t_polys:
        is_t[t] = True
        skip[t] = False
    nf, ni, u, pops = _search_loop(sx, sy, tx, ty, s_polys, P, PS, PV, PN, corner, W, tol, eps, max_nodes, best,
                                   turn_from, turn_g, is_t, skip, ub, touched)
    for v in touched:
        best[v] = np.inf
        turn_from[2 * v] = -2
        turn_from[2 * v + 1] = -2
        turn_g[2 * v] = np.inf
        turn_g[2 * v + 1] = np.inf
    for t in t_polys:
        is_t[t] = False
        skip[t] = dead[t]
    return nf, ni, u, pops


@njit(cache=True)
def _search_loop(sx, sy, tx, ty, s_polys, P, PS, PV, PN, corner, W, tol, eps, max_nodes, best, turn_from, turn_g,
                 is_t, skip, ub, touched):
    """The search of :func:`_search` (its scratch arrays given).

    In a node's polygon (n vertices, counter-clockwise), V(0) = va and V(1) = vb are the ends of the
    edge it entered by, V(j) the others, and e_j (j = 1 .. n-1) the far edge V(j) -> V(j+1), N(j) the
    polygon across it: seen from the root they run from right (e_1, at vb) to left (e_{n-1}, at va)."""
    nf = np.empty((NODE_CAP, 5))
    ni = np.empty((NODE_CAP, 6), dtype=np.int64)
    cnt = 0
    heap = [(0.0, 0)]
    heap.pop()
    # initial nodes: every edge of every polygon around s that does not hold s
    for t in s_polys:
        s0 = PS[t]
        n = PS[t + 1] - s0
        for k in range(n):
            a = PV[s0 + k]
            b = PV[s0 + (k + 1) % n]
            if _seg_dist(sx, sy, P[a, 0], P[a, 1], P[b, 0], P[b, 1]) <= tol:
                continue
            nf, ni, cnt = _push(nf, ni, cnt, heap, -1, sx, sy, 0.0, P[b, 0], P[b, 1], P[a, 0], P[a, 1], b, a,
                                PN[s0 + k], -1, tx, ty, NODE_CONE, tol, skip, ub)
    pops = 0
    while len(heap) > 0:
        f, u = heapq.heappop(heap)
        if ni[u, 5] == NODE_TARGET:
            return nf, ni, u, pops
        g = nf[u, 0]
        r = ni[u, 0]
        if r >= 0 and g > best[r]:
            continue  # root reached more cheaply since
        pops += 1
        if cnt > max_nodes:
            return nf, ni, -2, pops  # a safety net: the caller answers with the visibility graph
        rx = sx if r < 0 else P[r, 0]
        ry = sy if r < 0 else P[r, 1]
        lx = nf[u, 1]
        ly = nf[u, 2]
        qx = nf[u, 3]
        qy = nf[u, 4]
        pa = ni[u, 1]
        pb = ni[u, 2]
        poly = ni[u, 3]
        s0 = PS[poly]
        n = PS[poly + 1] - s0
        k = 0
        while PV[s0 + k] != pa:
            k += 1
        fan = r == pa or r == pb
        lv = lx == P[pa, 0] and ly == P[pa, 1] and corner[pa] and r != pa
        qv = qx == P[pb, 0] and qy == P[pb, 1] and corner[pb] and r != pb
        if is_t[poly]:  # t is in this polygon: the straight line, or round an interval end
            dt = -1.0
            via = r
            if fan:
                dt = g + math.hypot(tx - rx, ty - ry)
            else:
                dq = math.hypot(qx - rx, qy - ry)
                dl = math.hypot(lx - rx, ly - ry)
                c_r = _cross(qx - rx, qy - ry, tx - rx, ty - ry)
                c_l = _cross(lx - rx, ly - ry, tx - rx, ty - ry)
                if c_r < -tol * dq:
                    if qv:
                        dt = g + dq + math.hypot(tx - qx, ty - qy)
                        via = pb
                elif c_l > tol * dl:
                    if lv:
                        dt = g + dl + math.hypot(tx - lx, ty - ly)
                        via = pa
                else:
                    dt = g + math.hypot(tx - rx, ty - ry)
            if dt >= 0.0 and dt < ub[0]:
                ub[0] = dt
                nf, ni = _grow(nf, ni, cnt)
                nf[cnt, 0] = dt
                ni[cnt, 0] = via
                ni[cnt, 3] = poly
                ni[cnt, 4] = u
                ni[cnt, 5] = NODE_TARGET
                heapq.heappush(heap, (dt, cnt))
                cnt += 1
            continue
        if fan:  # the root is a vertex of this polygon: every far edge, or those beyond the turn's ray
            whole = True
            if ni[u, 5] == NODE_TURN:  # only beyond the ray from the previous root (in lx, ly) through r
                dx = rx - lx
                dy = ry - ly
                if r == pb:  # a right turn: the part right of the ray, sweeping clockwise from e_1
                    if _cross(dx, dy, P[pa, 0] - rx, P[pa, 1] - ry) > 0.0:
                        whole = False
                        m = n  # the first far vertex from the right on or left of the ray (V(n) = va)
                        for j in range(2, n):
                            v = PV[s0 + (k + j) % n]
                            if _cross(dx, dy, P[v, 0] - rx, P[v, 1] - ry) >= 0.0:
                                m = j
                                break
                        if m == 2:  # the ray leaves by e_1: the turn goes on beyond it
                            v2 = PV[s0 + (k + 2) % n]
                            nf, ni, cnt = _push(nf, ni, cnt, heap, r, rx, ry, g, lx, ly, P[pb, 0], P[pb, 1], v2, pb,
                                                PN[s0 + (k + 1) % n], u, tx, ty, NODE_TURN, tol, skip, ub)
                        else:
                            a = PV[s0 + (k + m - 1) % n]
                            b = PV[s0 + (k + m) % n]
                            xx, xy = _cut(lx, ly, rx, ry, P[b, 0], P[b, 1], P[a, 0], P[a, 1], tol)
                            nf, ni, cnt = _push(nf, ni, cnt, heap, r, rx, ry, g, xx, xy, P[a, 0], P[a, 1], b, a,
                                                PN[s0 + (k + m - 1) % n], u, tx, ty, NODE_CONE, tol, skip, ub)
                            for j in range(m - 2, 1, -1):
                                a = PV[s0 + (k + j) % n]
                                b = PV[s0 + (k + j + 1) % n]
                                nf, ni, cnt = _push(nf, ni, cnt, heap, r, rx, ry, g, P[b, 0], P[b, 1], P[a, 0],
                                                    P[a, 1], b, a, PN[s0 + (k + j) % n], u, tx, ty, NODE_CONE, tol,
                                                    skip, ub)
                            v2 = PV[s0 + (k + 2) % n]
                            nf, ni, cnt = _push(nf, ni, cnt, heap, r, rx, ry, g, P[v2, 0], P[v2, 1], P[pb, 0],
                                                P[pb, 1], v2, pb, PN[s0 + (k + 1) % n], u, tx, ty, NODE_FAN, tol,
                                                skip, ub)
                else:  # a left turn at r == pa: the part left of the ray, sweeping counter-clockwise
                    if _cross(dx, dy, P[pb, 0] - rx, P[pb, 1] - ry) < 0.0:
                        whole = False
                        m = 1  # the first far vertex from the left on or right of the ray (V(1) = vb)
                        for j in range(n - 1, 1, -1):
                            v = PV[s0 + (k + j) % n]
                            if _cross(dx, dy, P[v, 0] - rx, P[v, 1] - ry) <= 0.0:
                                m = j
                                break
                        vl = PV[s0 + (k + n - 1) % n]
                        if m == n - 1:  # the ray leaves by e_{n-1}: the turn goes on beyond it
                            nf, ni, cnt = _push(nf, ni, cnt, heap, r, rx, ry, g, lx, ly, P[pa, 0], P[pa, 1], pa, vl,
                                                PN[s0 + (k + n - 1) % n], u, tx, ty, NODE_TURN, tol, skip, ub)
                        else:
                            a = PV[s0 + (k + m) % n]
                            b = PV[s0 + (k + m + 1) % n]
                            xx, xy = _cut(lx, ly, rx, ry, P[a, 0], P[a, 1], P[b, 0], P[b, 1], tol)
                            nf, ni, cnt = _push(nf, ni, cnt, heap, r, rx, ry, g, P[b, 0], P[b, 1], xx, xy, b, a,
                                                PN[s0 + (k + m) % n], u, tx, ty, NODE_CONE, tol, skip, ub)
                            for j in range(m + 1, n - 1):
                                a = PV[s0 + (k + j) % n]
                                b = PV[s0 + (k + j + 1) % n]
                                nf, ni, cnt = _push(nf, ni, cnt, heap, r, rx, ry, g, P[b, 0], P[b, 1], P[a, 0],
                                                    P[a, 1], b, a, PN[s0 + (k + j) % n], u, tx, ty, NODE_CONE, tol,
                                                    skip, ub)
                            nf, ni, cnt = _push(nf, ni, cnt, heap, r, rx, ry, g, P[pa, 0], P[pa, 1], P[vl, 0],
                                                P[vl, 1], pa, vl, PN[s0 + (k + n - 1) % n], u, tx, ty, NODE_FAN, tol,
                                                skip, ub)
            if whole:
                if r == pa:  # e_1 .. e_{n-2} whole, then the fan on e_{n-1} (at va)
                    for j in range(1, n - 1):
                        a = PV[s0 + (k + j) % n]
                        b = PV[s0 + (k + j + 1) % n]
                        nf, ni, cnt = _push(nf, ni, cnt, heap, r, rx, ry, g, P[b, 0], P[b, 1], P[a, 0], P[a, 1],
                                            b, a, PN[s0 + (k + j) % n], u, tx, ty, NODE_CONE, tol, skip, ub)
                    vl = PV[s0 + (k + n - 1) % n]
                    nf, ni, cnt = _push(nf, ni, cnt, heap, r, rx, ry, g, P[pa, 0], P[pa, 1], P[vl, 0], P[vl, 1], pa,
                                        vl, PN[s0 + (k + n - 1) % n], u, tx, ty, NODE_FAN, tol, skip, ub)
                else:  # e_{n-1} .. e_2 whole, then the fan on e_1 (at vb)
                    for j in range(n - 1, 1, -1):
                        a = PV[s0 + (k + j) % n]
                        b = PV[s0 + (k + j + 1) % n]
                        nf, ni, cnt = _push(nf, ni, cnt, heap, r, rx, ry, g, P[b, 0], P[b, 1], P[a, 0], P[a, 1],
                                            b, a, PN[s0 + (k + j) % n], u, tx, ty, NODE_CONE, tol, skip, ub)
                    v2 = PV[s0 + (k + 2) % n]
                    nf, ni, cnt = _push(nf, ni, cnt, heap, r, rx, ry, g, P[v2, 0], P[v2, 1], P[pb, 0], P[pb, 1], v2,
                                        pb, PN[s0 + (k + 1) % n], u, tx, ty, NODE_FAN, tol, skip, ub)
            continue
        dq = math.hypot(qx - rx, qy - ry)
        dl = math.hypot(lx - rx, ly - ry)
        # the far edges the right and the left ray leave by: e_jR, e_jL (a far vertex within tol of the right
        # ray counts as right of it; a cone narrower than tol leaves by e_jR only)
        jR = n - 1
        for j in range(2, n):
            v = PV[s0 + (k + j) % n]
            if _cross(qx - rx, qy - ry, P[v, 0] - rx, P[v, 1] - ry) / dq > tol:
                jR = j - 1
                break
        jL = 1
        for j in range(n - 1, 1, -1):
            v = PV[s0 + (k + j) % n]
            if _cross(lx - rx, ly - ry, P[v, 0] - rx, P[v, 1] - ry) / dl < -tol:
                jL = j
                break
        if jL < jR:
            jL = jR
        # the turns: a corner at an interval end that the ray from r passes with the obstacle on the turn's
        # side (a taut path wraps round it), reached no more cheaply before
        gq = g + dq
        gl = g + dl
        if qv and dq > 0.0:
            wx = (qx - rx) / dq
            wy = (qy - ry) / dq
            qv = _cross(wx, wy, W[pb, 0], W[pb, 1]) <= eps and _cross(wx, wy, W[pb, 2], W[pb, 3]) <= eps
        if lv and dl > 0.0:
            wx = (lx - rx) / dl
            wy = (ly - ry) / dl
            lv = _cross(wx, wy, W[pa, 0], W[pa, 1]) >= -eps and _cross(wx, wy, W[pa, 2], W[pa, 3]) >= -eps
        if qv:
            key = 2 * pb
            if gq > best[pb] or (turn_from[key] == r and turn_g[key] == gq):
                qv = False  # reached more cheaply, or this very turn was made already (from a sibling)
            else:
                if best[pb] == np.inf:
                    touched.append(pb)
                best[pb] = gq
                turn_from[key] = r
                turn_g[key] = gq
        if lv:
            key = 2 * pa + 1
            if gl > best[pa] or (turn_from[key] == r and turn_g[key] == gl):
                lv = False
            else:
                if best[pa] == np.inf:
                    touched.append(pa)
                best[pa] = gl
                turn_from[key] = r
                turn_g[key] = gl
        # the observable successors: e_jR from the right ray's exit, e_jL up to the left ray's, all between
        xrx = xry = xlx = xly = 0.0
        for j in range(jR, jL + 1):
            a = PV[s0 + (k + j) % n]
            b = PV[s0 + (k + j + 1) % n]
            if j == jR:
                ex, ey = _cut(rx, ry, qx, qy, P[a, 0], P[a, 1], P[b, 0], P[b, 1], tol)
                xrx = ex
                xry = ey
            else:
                ex = P[a, 0]
                ey = P[a, 1]
            if j == jL:
                fx, fy = _cut(rx, ry, lx, ly, P[a, 0], P[a, 1], P[b, 0], P[b, 1], tol)
                xlx = fx
                xly = fy
            else:
                fx = P[b, 0]
                fy = P[b, 1]
            nf, ni, cnt = _push(nf, ni, cnt, heap, r, rx, ry, g, fx, fy, ex, ey, b, a, PN[s0 + (k + j) % n], u, tx,
                                ty, NODE_CONE, tol, skip, ub)
        if qv:  # right of the right ray, seen from the turn at pb: e_1 .. e_jR (e_jR up to the exit)
            v2 = PV[s0 + (k + 2) % n]
            if jR == 1:  # the ray r -> pb leaves the polygon at pb: the turn goes on beyond e_1
                nf, ni, cnt = _push(nf, ni, cnt, heap, pb, qx, qy, gq, rx, ry, qx, qy, v2, pb, PN[s0 + (k + 1) % n],
                                    u, tx, ty, NODE_TURN, tol, skip, ub)
            else:
                nf, ni, cnt = _push(nf, ni, cnt, heap, pb, qx, qy, gq, P[v2, 0], P[v2, 1], P[pb, 0], P[pb, 1], v2,
                                    pb, PN[s0 + (k + 1) % n], u, tx, ty, NODE_FAN, tol, skip, ub)
                for j in range(2, jR + 1):
                    a = PV[s0 + (k + j) % n]
                    b = PV[s0 + (k + j + 1) % n]
                    ex = xrx if j == jR else P[b, 0]
                    ey = xry if j == jR else P[b, 1]
                    nf, ni, cnt = _push(nf, ni, cnt, heap, pb, qx, qy, gq, ex, ey, P[a, 0], P[a, 1], b, a,
                                        PN[s0 + (k + j) % n], u, tx, ty, NODE_CONE, tol, skip, ub)
        if lv:  # left of the left ray, seen from the turn at pa: e_jL (from the exit) .. e_{n-1}
            vl = PV[s0 + (k + n - 1) % n]
            if jL == n - 1:  # the ray r -> pa leaves the polygon at pa: the turn goes on beyond e_{n-1}
                nf, ni, cnt = _push(nf, ni, cnt, heap, pa, lx, ly, gl, rx, ry, lx, ly, pa, vl,
                                    PN[s0 + (k + n - 1) % n], u, tx, ty, NODE_TURN, tol, skip, ub)
            else:
                for j in range(jL, n - 1):
                    a = PV[s0 + (k + j) % n]
                    b = PV[s0 + (k + j + 1) % n]
                    ex = xlx if j == jL else P[a, 0]
                    ey = xly if j == jL else P[a, 1]
                    nf, ni, cnt = _push(nf, ni, cnt, heap, pa, lx, ly, gl, P[b, 0], P[b, 1], ex, ey, b, a,
                                        PN[s0 + (k + j) % n], u, tx, ty, NODE_CONE, tol, skip, ub)
                nf, ni, cnt = _push(nf, ni, cnt, heap, pa, lx, ly, gl, P[pa, 0], P[pa, 1], P[vl, 0], P[vl, 1], pa,
                                    vl, PN[s0 + (k + n - 1) % n], u, tx, ty, NODE_FAN, tol, skip, ub)
    return nf, ni, -1, pops


@njit(cache=True)
def _roots(ni, u):
    """The turns of the path ending at target node u, from s to t (mesh vertex ids)."""
    out = []
    last = -2
    while u >= 0:
        r = ni[u, 0]
        if r >= 0 and r != last:
            out.append(r)
            last = r
        u = ni[u, 4]
    out.reverse()
    return out


# --------------------------------------------------------------------------------------------------
# Python layer
# --------------------------------------------------------------------------------------------------


def _morton(q: np.ndarray) -> np.ndarray:
    """The Z-order key of 16-bit cell coordinates q (k, 2)."""
    out = np.zeros(len(q), dtype=np.uint64)
    for axis in (0, 1):
        x = q[:, axis].astype(np.uint64)
        x = (x | (x << np.uint64(8))) & np.uint64(0x00FF00FF)
        x = (x | (x << np.uint64(4))) & np.uint64(0x0F0F0F0F)
        x = (x | (x << np.uint64(2))) & np.uint64(0x33333333)
        x = (x | (x << np.uint64(1))) & np.uint64(0x55555555)
        out |= x << np.uint64(axis)
    return out


def _spatial_order(P, PS, PV, PN, tri_poly):
    """The polygons renumbered along a Z-order curve of their centroids, so that neighbours lie close in
    memory (a search walks from polygon to neighbouring polygon; about a quarter faster on random512
    than the triangulation's order). Only the numbering changes: the searches are the same."""
    npoly = len(PS) - 1
    if npoly == 0:
        return PS, PV, PN, tri_poly
    sizes = np.diff(PS)
    c = np.add.reduceat(P[PV], PS[:-1], axis=0) / sizes[:, None]
    lo = c.min(axis=0)
    span = max(float((c.max(axis=0) - lo).max()), 1e-300)
    q = np.clip((c - lo) / span * 65535.0, 0.0, 65535.0).astype(np.int64)
    perm = np.argsort(_morton(q), kind="stable")
    inv = np.empty(npoly, dtype=np.int64)
    inv[perm] = np.arange(npoly)
    new_sizes = sizes[perm]
    NPS = np.concatenate([[0], np.cumsum(new_sizes)]).astype(np.int64)
    idx = np.repeat(PS[perm] - NPS[:-1], new_sizes) + np.arange(NPS[-1])
    NPN = PN[idx]
    NPN = np.where(NPN >= 0, inv[np.maximum(NPN, 0)], -1)
    NT = np.where(tri_poly >= 0, inv[np.maximum(tri_poly, 0)], -1)
    return NPS, np.ascontiguousarray(PV[idx]), np.ascontiguousarray(NPN), NT


class NavMesh(_Geometry):
    """Exact shortest paths among a set of obstacles by Polyanya over a triangulation of the free space.

    ``NavMesh(scene)`` (or a :class:`World`, or a sequence of :class:`Obstacle`) prepares the geometry
    of :class:`~bugnav.optimal.visibility.VisibilityGraph` (vertex arrays, wedges, the edge grid for the
    exact segment test) and a constrained Delaunay triangulation of the obstacles' edges inside a box
    around them (:data:`BOX_MARGIN`), its free triangles merged into convex polygons (``merge=False``:
    one polygon per triangle); :meth:`query` searches them (module docstring). Nothing is kept
    between queries: each costs what its own search expands, and the answers do not depend on the
    order of the queries.

    Where the mesh cannot be built (obstacles that share a vertex or cross, which a validated scene
    never has) or S or T lies outside its box, the query is the lazy visibility graph's
    (``VisibilityGraph``, built on first need); ``mesh`` says whether the mesh exists.

    Attributes
    ----------
    tol : the Tolerance used for every comparison
    nodes : (m, 2) array, the convex vertices (the reduced visibility graph's nodes)
    mesh : whether the triangulation was built
    triangles : the number of free triangles
    polygons : the number of convex polygons they were merged into
    last_expanded : how many search nodes the last query expanded
    """

    def __init__(self, source: Scene | World | Sequence[Obstacle], tol: Tolerance | None = None, *,
                 merge: bool = True):
        super().__init__(source, tol)
        self._source = source
        self._merge = merge
        self._fallback: VisibilityGraph | None = None
        self._lock = threading.Lock()
        self.last_expanded = 0
        self.mesh = self._build_mesh()
        self.triangles = int(self._free.sum()) if self.mesh else 0
        self.polygons = len(self._PS) - 1 if self.mesh else 0

    def _build_mesh(self) -> bool:
        import pythoncdt as cdt

        verts = self._verts
        n = len(verts)
        if n == 0:
            return False
        lo = verts.min(axis=0)
        hi = verts.max(axis=0)
        margin = BOX_MARGIN * float(max(hi - lo)) + 1e3 * self.tol.length
        x0, y0 = float(lo[0]) - margin, float(lo[1]) - margin
        x1, y1 = float(hi[0]) + margin, float(hi[1]) + margin
        box = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        V = np.ascontiguousarray(np.vstack([verts, box]))
        ring = np.arange(n, dtype=np.int64)
        E = np.vstack([np.stack([ring, self._nxt], axis=1),
                       np.array([[n, n + 1], [n + 1, n + 2], [n + 2, n + 3], [n + 3, n]])]).astype(np.uint32)
        try:
            tr = cdt.Triangulation(cdt.VertexInsertionOrder.AUTO, cdt.IntersectingConstraintEdges.NOT_ALLOWED, 0.0)
            tr.insert_vertices(V)
            tr.insert_edges(np.ascontiguousarray(E))
            depth = np.asarray(tr.calculate_triangle_depths(), dtype=np.int64)
        except RuntimeError:  # duplicate vertices, crossing edges: not a valid scene's obstacles
            return False
        pv = tr.vertices_array()
        P = np.ascontiguousarray(np.stack([pv["x"], pv["y"]], axis=1).astype(np.float64))
        if len(P) != n + 7 or not np.array_equal(P[3:], V):
            return False  # the triangulation added or moved a vertex
        ta = tr.triangles_array()
        TV = ta["vertices"].astype(np.int64)
        TN = ta["neighbors"].astype(np.int64)
        TN[TN == cdt.NO_NEIGHBOR] = -1
        free = depth % 2 == 1  # inside the box (one constraint crossed), not inside an obstacle
        nb_depth = np.where(TN >= 0, depth[np.maximum(TN, 0)], -1)
        NB = np.where(free[:, None] & (TN >= 0) & (nb_depth == depth[:, None]), TN, -1)
        # the free triangles merged into convex polygons, across the longest diagonals first
        e = P[np.roll(TV, -1, axis=1)] - P[TV]
        length = np.hypot(e[..., 0], e[..., 1]).ravel()
        inner = np.flatnonzero((NB >= 0).ravel())
        order = inner[np.argsort(-length[inner], kind="stable")]
        min_sin = max(MERGE_MIN_SIN, 1e3 * self.tol.angle)
        PS, PV, PN, tri_poly = _polygons(P, TV, np.ascontiguousarray(NB), free, order, self._merge, min_sin)
        PS, PV, PN, tri_poly = _spatial_order(P, PS, PV, PN, tri_poly)
        kind = np.concatenate([np.full(3, -9), self._kind, np.full(4, -9)])
        self._P, self._TV, self._TN, self._free = P, TV, TN, free
        self._PS, self._PV, self._PN, self._tri_poly = PS, PV, PN, tri_poly
        self._corner = (kind == KIND_CONVEX) | (kind == KIND_STRAIGHT)
        self._straight = kind == KIND_STRAIGHT
        self._W = np.ascontiguousarray(np.vstack([np.zeros((3, 4)), self._wedge, np.zeros((4, 4))]))
        # dead ends: polygons with one free neighbour; and the search's scratch, kept reset
        npoly = len(PS) - 1
        free_nb = np.add.reduceat((PN >= 0).astype(np.int64), PS[:-1]) if npoly else np.zeros(0, dtype=np.int64)
        self._dead = free_nb == 1
        self._skip = self._dead.copy()
        nv = len(P)
        self._best = np.full(nv, np.inf)
        self._turn_from = np.full(2 * nv, -2, dtype=np.int64)
        self._turn_g = np.full(2 * nv, np.inf)
        self._is_t = np.zeros(npoly, dtype=np.bool_)
        self._mbox = (x0, y0, x1, y1)
        # point location seeds: the lowest-numbered triangle whose centroid falls in each coarse cell
        c = P[TV].mean(axis=1)
        cw = (x1 - x0) / SEED_CELLS
        ch = (y1 - y0) / SEED_CELLS
        ix = np.clip(((c[:, 0] - x0) / cw).astype(np.int64), 0, SEED_CELLS - 1)
        iy = np.clip(((c[:, 1] - y0) / ch).astype(np.int64), 0, SEED_CELLS - 1)
        seed = np.full(SEED_CELLS * SEED_CELLS, len(TV), dtype=np.int64)
        np.minimum.at(seed, iy * SEED_CELLS + ix, np.arange(len(TV), dtype=np.int64))
        seed[seed == len(TV)] = 0
        self._seed = seed
        return True

    def _in_box(self, p: Point) -> bool:
        x0, y0, x1, y1 = self._mbox
        return x0 < p[0] < x1 and y0 < p[1] < y1

    def _near(self, p: Point) -> np.ndarray:
        """The polygons of the free triangles within tol of p (each once, in the walk's order)."""
        x0, y0, x1, y1 = self._mbox
        ix = min(max(int((p[0] - x0) / (x1 - x0) * SEED_CELLS), 0), SEED_CELLS - 1)
        iy = min(max(int((p[1] - y0) / (y1 - y0) * SEED_CELLS), 0), SEED_CELLS - 1)
        t0 = _locate(p[0], p[1], int(self._seed[iy * SEED_CELLS + ix]), self._P, self._TV, self._TN)
        if t0 < 0:
            return np.zeros(0, dtype=np.int64)
        tris = np.array(_near_tris(p[0], p[1], t0, self._P, self._TV, self._TN, self.tol.length), dtype=np.int64)
        polys = self._tri_poly[tris[self._free[tris]]]
        _, first = np.unique(polys, return_index=True)
        return polys[np.sort(first)]

    def _graph(self) -> VisibilityGraph:
        with self._lock:
            if self._fallback is None:
                self._fallback = VisibilityGraph(self._source, self.tol)
        return self._fallback

    def query(self, s: Point, t: Point) -> tuple[float, list[Point]]:
        """The shortest path from s to t: ``(length, [s, ..., t])``, or ``(math.inf, [])``."""
        s = (float(s[0]), float(s[1]))
        t = (float(t[0]), float(t[1]))
        done = self._trivial(s, t)
        if done is not None:
            return done
        if not self.mesh or not self._in_box(s) or not self._in_box(t):
            return self._graph().query(s, t)
        s_tris = self._near(s)
        t_tris = self._near(t)
        if not len(s_tris) or not len(t_tris):
            return self._graph().query(s, t)
        with self._lock:  # the scratch arrays are shared
            _, ni, u, pops = _search(s[0], s[1], t[0], t[1], s_tris, t_tris, self._P, self._PS, self._PV, self._PN,
                                     self._corner, self._W, self.tol.length, self.tol.angle,
                                     MAX_NODES_PER_TRIANGLE * len(self._TV) + 100_000, self._best, self._turn_from,
                                     self._turn_g, self._is_t, self._skip, self._dead)
        self.last_expanded = int(pops)
        if u == -2:
            return self._graph().query(s, t)
        if u < 0:
            return math.inf, []
        P = self._P
        path = [s] + [(float(P[r, 0]), float(P[r, 1])) for r in _roots(ni, u) if not self._straight[r]] + [t]
        return _polyline_length(path), path


def prepare_shortest_paths(source: Scene | World | Sequence[Obstacle], tol: Tolerance | None = None) -> NavMesh:
    """The prepared shortest-path structure of a scene (or World, or obstacles): an object whose
    ``.query(start, goal) -> (length, path)`` answers any number of queries on those obstacles.

    It is a :class:`NavMesh`: the free space triangulated once (O(n log n)) and merged into convex
    polygons, then each query a Polyanya search over the polygons, whose answers are the reduced
    visibility graph's shortest paths (:mod:`bugnav.optimal.visibility`; see ``docs/optimal.md``).
    The stable entry point for prepared scenes.

    >>> from bugnav.world.scene import Scene
    >>> sp = prepare_shortest_paths(Scene((0, 0), (4, 0), [[(1, -1), (3, -1), (3, 1), (1, 1)]]))
    >>> sp.query((0, 0), (4, 0))[0], sp.query((0, 0), (0, 5))[0]
    (4.82842712474619, 5.0)
    """
    return NavMesh(source, tol)


def shortest_path(scene: Scene | World) -> tuple[float, list[Point]]:
    """The exact Euclidean shortest path from ``scene.start`` to ``scene.goal``.

    Returns ``(length, path)`` with ``path`` a list of (x, y) from S to T (S and T included; the
    length is the polyline's), or ``(math.inf, [])`` when T cannot be reached (or S or T lies
    strictly inside an obstacle). The path may run along edges and touch vertices. A World is
    accepted as well (its scene's S and T). One query of :func:`prepare_shortest_paths`.

    >>> from bugnav.world.scene import Scene
    >>> shortest_path(Scene((0, 0), (4, 0), [[(1, -1), (3, -1), (3, 1), (1, 1)]]))[0]  # 2 + 2*sqrt(2)
    4.82842712474619
    """
    sc = scene.scene if isinstance(scene, World) else scene
    return prepare_shortest_paths(scene).query(sc.start, sc.goal)
