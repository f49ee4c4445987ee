"""The point automaton with a range sensor (Kamon & Rivlin's model for DistBug and TangentBug).

A :class:`RangingPointAutomaton` is a :class:`~bugnav.robots.point.PointAutomaton` that also carries an
ideal range sensor of maximum range ``R`` (``max_range``; ``inf`` = full visibility in line of sight, the
default; ``0`` = tactile): a continuum of rays around the robot, each returning the distance to the
first obstacle point it meets, up to ``R``. It holds the world's ray caster
(:class:`~bugnav.geometry.raycast.RayCaster`) privately; planners receive only what such a sensor
reports:

* :meth:`scan` - a sampled :class:`~bugnav.sensing.range.RangeReading` (``resolution`` rays over
  ``fov``), as a real sensor returns it;
* :meth:`free_range` - ``F``, the free distance along the ray toward a point, capped at ``R``;
* :meth:`sees` - is a point in line of sight and within ``R``;
* :meth:`endpoints` - the *endpoints of the intervals of continuity* of the range function
  (Kamon, Rivlin & Rimon; Choset et al. ch. 2): the obstacle vertices at which a ray grazes the
  boundary and the range jumps ("tangent vertices"), and, for finite ``R``, the visible points where
  an obstacle boundary leaves the range circle. With an ideal (infinitesimal angular resolution) sensor
  on polygons these are exactly the discontinuity points of the reading;
* :meth:`probe` - the same readings taken at a point of the boundary piece being walked (the sensor
  is read continuously while the robot walks; a watcher asks for the reading where it needs it);
* :meth:`sweep_events` - where, along the piece being walked, the ray toward a fixed point sweeps over
  an obstacle vertex, i.e. where a reading such as ``F`` toward T can jump.

Motion is the engine's (exact). After a free straight motion ends on an obstacle boundary (a tangent
vertex, a point on the range circle) the robot registers the contact, so that every later motion is
checked against the obstacle it stands on.

Semantics of the rays are those of the ray caster with oriented rings: a ray grazing a vertex meets it
there, a ray sliding along an edge it starts on is free, a ray from a boundary point into the obstacle
is blocked at distance 0.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from bugnav.robots.point import Contact, Piece, PointAutomaton, Watcher
from bugnav.sensing.endpoints import RANGE, VERTEX, Endpoint
from bugnav.sensing.range import RangeReading, RangeSensor, RangeSensorSpec
from bugnav.types import Point
from bugnav.world.world import BoundaryPoint, World

TWO_PI = 2.0 * math.pi

#: a ranking of candidate points: (N, 2) array -> (N,) scores (lower is better; inf excludes)
Rank = Callable[[np.ndarray], np.ndarray]


class _Tracking:
    """Wraps a watcher so the robot knows which piece is being walked (for :meth:`probe`)."""

    __slots__ = ("inner", "robot")

    def __init__(self, robot: RangingPointAutomaton, inner: Watcher):
        self.robot, self.inner = robot, inner

    def scan(self, piece: Piece) -> float | None:
        self.robot._walking = piece
        return self.inner.scan(piece)


def sensor_range(planner: str, max_range: float, tactile_ok: bool = False) -> float:
    """A planner's sensor range R, checked: R > 0 (R >= 0 if ``tactile_ok``; inf = unlimited)."""
    R = float(max_range)
    if not (R >= 0.0 if tactile_ok else R > 0.0):
        need = ">= 0" if tactile_ok else "> 0"
        raise ValueError(f"{planner} needs a range sensor: max_range must be {need} (inf for unlimited), "
                         f"got {max_range!r}")
    return R

class RangingPointAutomaton(PointAutomaton):
    """The point automaton with an ideal range sensor of maximum range ``max_range`` (``R``)."""

    def __init__(self, world: World, start: Point, goal: Point, max_length: float, max_pieces: int,
                 max_range: float = math.inf, fov: float = TWO_PI, resolution: int = 360):
        super().__init__(world, start, goal, max_length=max_length, max_pieces=max_pieces)
        R = float(max_range)
        if not (R >= 0.0):
            raise ValueError(f"max_range must be >= 0 (inf for unlimited), got {max_range!r}")
        self.max_range = R
        self.__world = world
        self.__caster = world.ray_caster  # built once per world, shared by every robot on it
        self.__sensor = RangeSensor(spec=RangeSensorSpec(max_range=R, fov=fov, resolution=resolution),
                                    caster=self.__caster)
        e = world.edges
        self.__verts = np.ascontiguousarray(e[:, :2]) if len(e) else np.zeros((0, 2))
        self.__tl = world.tol.length
        self._walking: Piece | None = None
        self._cand_cache = None

    # ------------------------------------------------------------------ engine glue
    def _set_contact(self, bp: BoundaryPoint | None) -> None:
        # The engine keeps the contact in a private register; a free motion that ends on a boundary
        # point must register it, or the next motion from there would not be checked at that point.
        self._contact = bp

    def _locate(self, p: Point) -> BoundaryPoint | None:
        """The boundary point at p (within the tolerance), or None if p is in free space."""
        w = self.__world
        e = w.edges
        if len(e) == 0:
            return None
        ax, ay = e[:, 0], e[:, 1]
        ux, uy = w.edge_u[:, 0], w.edge_u[:, 1]
        wx, wy = p[0] - ax, p[1] - ay
        s = np.clip(wx * ux + wy * uy, 0.0, w.edge_len)
        dist = np.hypot(wx - s * ux, wy - s * uy)
        j = int(np.argmin(dist))
        if dist[j] > self.__tl:
            return None
        ring = int(w.edge_ring[j])
        return w.snap(ring, j - w.ring_info[ring].first_edge, float(s[j]))

    def move_toward(self, q: Point) -> Contact | None:
        got = super().move_toward(q)
        if got is None and not self.touching:
            bp = self._locate(self.position)
            if bp is not None:
                self._set_contact(bp)
        return got

    def follow(self, direction, watcher: Watcher) -> float:
        try:
            return super().follow(direction, _Tracking(self, watcher))
        finally:
            self._walking = None

    def advance_toward(self, q: Point) -> str:
        """Move straight toward q until q is reached (``"reached"``), an obstacle stops the motion
        (``"contact"``), or the first obstacle point on the ray toward q comes within range R
        (``"in_range"``: the sensor sees it; the robot stops there - or does not move at all if it
        is within range already)."""
        p = self.position
        d = math.hypot(q[0] - p[0], q[1] - p[1])
        t = self._ray_distance(p, q)
        if t >= d - max(self.__tl, 1e-9 * d):  # nothing before q: the whole way is in sight
            return "reached" if self.move_toward(q) is None else "contact"
        stop = t - self.max_range
        if stop > self.__tl:
            f = stop / d
            if self.move_toward((p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1]))) is not None:
                return "contact"
        return "in_range"

    # ------------------------------------------------------------------ sensing (at a point)
    def _cast(self, origin: Point, angles, max_range: float) -> np.ndarray:
        return self.__caster.cast(np.asarray(origin, dtype=float), np.asarray(angles, dtype=float),
                                  max_range=max_range)

    def _free_range_at(self, p: Point, q: Point, followed: int | None = None) -> float:
        dx, dy = q[0] - p[0], q[1] - p[1]
        if dx == 0.0 and dy == 0.0:
            return math.inf
        if followed is not None:
            return float(self._free_ranges([p], q, followed)[0])
        t = float(self._cast(p, [math.atan2(dy, dx)], self.max_range)[0])
        return min(t, self.max_range)

    def _free_ranges(self, points, q: Point, followed: int | None = None) -> np.ndarray:
        """F toward q from each point; with ``followed`` (a ring index), a ray whose first obstacle
        point, before q and within R, lies on that ring reads 0."""
        P = np.asarray(points, dtype=float).reshape(-1, 2)
        if len(P) == 0:
            return np.zeros(0)
        ang = np.arctan2(q[1] - P[:, 1], q[0] - P[:, 0])
        if followed is None:
            t = self.__caster.cast(P, ang, max_range=self.max_range)
            return np.minimum(t, self.max_range)
        t, edge = self.__caster.cast_with_edges(P, ang, max_range=self.max_range)
        on = (edge >= 0) & (self.__world.edge_ring[np.maximum(edge, 0)] == followed)
        before = t < np.minimum(np.hypot(q[0] - P[:, 0], q[1] - P[:, 1]), self.max_range)
        return np.where(on & before, 0.0, np.minimum(t, self.max_range))

    def _followed_ring(self, piece: Piece | None = None) -> int:
        if piece is not None:
            return piece._ring
        if self._contact is None:
            raise RuntimeError("past_followed needs contact with an obstacle")
        return self._contact.ring

    def free_ranges_along(self, piece: Piece, taus, q: Point, past_followed: bool = False) -> np.ndarray:
        """F toward q at several distances along the piece being walked (one batch of rays).

        ``past_followed=True``: a ray whose first obstacle point lies on the boundary being walked
        reads 0 - that point belongs to the followed obstacle's sensed boundary, not to a place
        beyond it (TangentBug's d_reach)."""
        if piece is None or piece is not self._walking:
            raise RuntimeError("free_ranges_along() reads the sensor along the piece being walked")
        ring = self._followed_ring(piece) if past_followed else None
        return self._free_ranges([piece.point_at(float(t)) for t in taus], q, ring)

    def _sees_at(self, p: Point, q: Point) -> bool:
        d = math.hypot(q[0] - p[0], q[1] - p[1])
        if d <= self.__tl:
            return True
        if d > self.max_range + self.__tl:
            return False
        t = float(self._cast(p, [math.atan2(q[1] - p[1], q[0] - p[0])], math.inf)[0])
        return t >= d - max(self.__tl, 1e-9 * d)

    def _tangent_candidates(self, p: Point) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[Endpoint]]:
        """Vertices within R of p at which the sight line from p could graze the boundary (index,
        direction, distance), and the range endpoints; cached for the last position asked."""
        key = (float(p[0]), float(p[1]))
        if self._cand_cache is not None and self._cand_cache[0] == key:
            return self._cand_cache[1]
        w = self.__world
        R = self.max_range
        tl = self.__tl
        V = self.__verts
        rng = self._range_endpoints(p) if math.isfinite(R) and R > tl and len(V) else []
        dvx, dvy = V[:, 0] - p[0], V[:, 1] - p[1]
        dist = np.hypot(dvx, dvy)
        cand = np.flatnonzero((dist > tl) & (dist <= R + tl))
        ang = np.arctan2(dvy[cand], dvx[cand])
        # tangent vertices only: the sight line can be continued past the vertex (it grazes there)
        rho = np.mod(ang - w.vert_out_angle[cand], TWO_PI)
        a = w.tol.angle
        keep = ~((rho > a) & (rho < w.vert_wedge[cand] - a))
        out = (cand[keep], ang[keep], dist[cand[keep]], rng)
        self._cand_cache = (key, out)
        return out

    def _endpoints_at(self, p: Point, rank: Rank | None = None, below: float = math.inf,
                      ties: float = 0.0) -> list[Endpoint]:
        """The endpoints seen from p; with ``rank``, only the best ones (see :meth:`endpoints`)."""
        tl = self.__tl
        V = self.__verts
        if len(V) == 0:
            return []
        cand, ang, dist, rng = self._tangent_candidates(p)

        def visible(sel: np.ndarray) -> np.ndarray:
            t = self._cast(p, ang[sel], math.inf)
            return t >= dist[sel] - np.maximum(tl, 1e-9 * dist[sel])

        def endpoint(i: int) -> Endpoint:
            j = cand[i]
            return Endpoint((float(V[j, 0]), float(V[j, 1])), VERTEX, float(dist[i]), float(ang[i]))

        if rank is None:
            sel = np.arange(len(cand))
            return [endpoint(i) for i in sel[visible(sel)]] + list(rng)
        sr = np.asarray(rank(np.array([e.point for e in rng], dtype=float).reshape(-1, 2)), dtype=float)
        items = [(float(v), e) for v, e in zip(sr, rng, strict=True) if v < below]
        best = min((v for v, _ in items), default=math.inf)
        scores = np.asarray(rank(V[cand]), dtype=float)
        idx = np.flatnonzero(scores < below)
        n = len(idx)
        done = 0
        k = 64
        while done < n:
            # the next candidates in order of score: a partial sort first, a full one if needed
            if k < n:
                part = idx[np.argpartition(scores[idx], k - 1)[:k]]
                part = part[np.argsort(scores[part], kind="stable")]
            else:
                part = idx[np.argsort(scores[idx], kind="stable")]
            sel = part[done:]
            if len(sel) == 0 or scores[sel[0]] > best + ties:
                break
            for i in sel[visible(sel)]:
                items.append((float(scores[i]), endpoint(int(i))))
                best = min(best, float(scores[i]))
            done = len(part)
            if done >= n or scores[part[-1]] > best + ties:
                break
            k *= 4
        if not items:
            return []
        items.sort(key=lambda se: (se[0], se[1].distance, se[1].point))  # ties: the nearer first
        least = items[0][0]
        return [e for v, e in items if v <= least + ties]

    def _range_endpoints(self, p: Point) -> list[Endpoint]:
        """Visible points where an edge crosses the circle of radius R about p."""
        w = self.__world
        R = self.max_range
        e = w.edges
        ax, ay = e[:, 0] - p[0], e[:, 1] - p[1]
        ex, ey = e[:, 2] - e[:, 0], e[:, 3] - e[:, 1]
        # |a + s e|^2 = R^2, s in [0, 1]
        A = ex * ex + ey * ey
        B = ax * ex + ay * ey
        C = ax * ax + ay * ay - R * R
        disc = B * B - A * C
        out: list[Endpoint] = []
        ok = np.flatnonzero((disc > 0.0) & (A > 0.0))
        if len(ok) == 0:
            return out
        r = np.sqrt(disc[ok])
        pts = []
        for sgn in (-1.0, 1.0):
            s = (-B[ok] + sgn * r) / A[ok]
            m = (s >= 0.0) & (s <= 1.0)
            for i in np.flatnonzero(m):
                j = ok[i]
                pts.append((float(e[j, 0] + s[i] * ex[j]), float(e[j, 1] + s[i] * ey[j])))
        if not pts:
            return out
        P = np.asarray(pts)
        ang = np.arctan2(P[:, 1] - p[1], P[:, 0] - p[0])
        t = self._cast(p, ang, math.inf)
        seen = t >= R - max(self.__tl, 1e-9 * R)
        for i in np.flatnonzero(seen):
            out.append(Endpoint((float(P[i, 0]), float(P[i, 1])), RANGE, R, float(ang[i])))
        return out

    def _followed_min_at(self, p: Point, q: Point) -> float:
        """The least distance to q over the vertices of the obstacle ring touched at p and the feet of
        q on its edges that are in sight within R (a subset of the sensed boundary: inf if free)."""
        bp = self._locate(p)
        if bp is None:
            return math.inf
        w = self.__world
        info = w.ring_info[bp.ring]
        e = w.edges[info.first_edge:info.first_edge + info.n]
        ax, ay = e[:, 0], e[:, 1]
        ux = w.edge_u[info.first_edge:info.first_edge + info.n]
        ln = w.edge_len[info.first_edge:info.first_edge + info.n]
        s = np.clip((q[0] - ax) * ux[:, 0] + (q[1] - ay) * ux[:, 1], 0.0, ln)
        cand = np.vstack([e[:, :2], np.stack([ax + s * ux[:, 0], ay + s * ux[:, 1]], axis=1)])
        dq = np.hypot(cand[:, 0] - q[0], cand[:, 1] - q[1])
        order = np.argsort(dq, kind="stable")
        dp = np.hypot(cand[:, 0] - p[0], cand[:, 1] - p[1])
        tl = self.__tl
        near = order[dp[order] <= tl]
        if len(near):
            return float(dq[near[0]])
        order = order[dp[order] <= self.max_range + tl]
        if len(order) == 0:
            return math.inf
        ang = np.arctan2(cand[order, 1] - p[1], cand[order, 0] - p[0])
        t = self._cast(p, ang, math.inf)
        seen = t >= dp[order] - np.maximum(tl, 1e-9 * dp[order])
        hit = np.flatnonzero(seen)
        return float(dq[order[hit[0]]]) if len(hit) else math.inf

    def _ray_distance(self, p: Point, q: Point) -> float:
        """Uncapped distance along the ray from p toward q to the first obstacle point (motion use)."""
        dx, dy = q[0] - p[0], q[1] - p[1]
        return float(self._cast(p, [math.atan2(dy, dx)], math.inf)[0])

    # ------------------------------------------------------------------ sensing (public)
    def scan(self, heading: float = 0.0) -> RangeReading:
        """A sampled reading (``resolution`` rays over ``fov`` about ``heading``) from the current
        position - what a real range sensor returns; the planners here use the exact readings below."""
        return self.__sensor.read(self.position, heading)

    def free_range(self, toward: Point, past_followed: bool = False) -> float:
        """F: the free distance from the robot along the ray toward ``toward``, capped at R.

        ``past_followed=True`` (at a contact): 0 if the ray's first obstacle point lies on the
        boundary the robot touches (see :meth:`free_ranges_along`)."""
        ring = self._followed_ring() if past_followed else None
        return self._free_range_at(self.position, toward, ring)

    def sees(self, q: Point) -> bool:
        """Is q in line of sight (grazing corners and sliding along edges allowed) and within R."""
        return self._sees_at(self.position, q)

    def endpoints(self, rank: Rank | None = None, below: float = math.inf, ties: float = 0.0
                  ) -> list[Endpoint]:
        """The endpoints O_i of the intervals of continuity of the range reading, within R.

        With ``rank`` (a function from an (N, 2) array of points to N scores) only the endpoints with
        a score below ``below`` and within ``ties`` of the least such score are returned - the sensor
        then checks the candidate points in order of their score and stops early (a large map holds
        many vertices, few of which matter to a decision)."""
        return self._endpoints_at(self.position, rank, below, ties)

    def followed_boundary_min(self, q: Point) -> float:
        """The least distance to q over the sensed points (vertices, feet of q on edges) of the
        obstacle boundary the robot touches; inf if it touches none."""
        return self._followed_min_at(self.position, q)

    def boundary_directions(self) -> dict[str, tuple[float, float]] | None:
        """At a contact, the unit directions in which following the boundary in the local direction
        ``"left"`` and ``"right"`` starts (what the robot feels of the wall it touches); None if free."""
        bp = self._contact
        if bp is None:
            return None
        w = self.__world
        fwd = w.edge_dir(bp.ring, bp.k)
        if bp.s > 0.0:
            back = (-fwd[0], -fwd[1])
        else:
            px, py = w.edge_dir(bp.ring, bp.k - 1)
            back = (-px, -py)
        return {"right": fwd, "left": back}

    def probe(self, piece: Piece, tau: float) -> Probe:
        """The readings at distance ``tau`` along the boundary piece being walked."""
        if piece is None or piece is not self._walking:
            raise RuntimeError("probe() reads the sensor along the piece being walked, and only there")
        return Probe(self, piece.point_at(tau), piece._ring)

    def sweep_events(self, piece: Piece, q: Point) -> list[float]:
        """Distances along the piece being walked at which the ray toward q passes over an obstacle
        vertex within R (where a reading along that ray, such as F, can jump), sorted."""
        if piece is None or piece is not self._walking:
            raise RuntimeError("sweep_events() concerns the piece being walked")
        L = piece.length
        V = self.__verts
        if L <= 0.0 or len(V) == 0:
            return []
        a, b = piece.a, piece.b
        ux, uy = (b[0] - a[0]) / L, (b[1] - a[1]) / L
        wx, wy = V[:, 0] - q[0], V[:, 1] - q[1]
        aqx, aqy = a[0] - q[0], a[1] - q[1]
        den = wx * uy - wy * ux  # cross(w - q, u)
        num = wx * aqy - wy * aqx  # cross(w - q, a - q)
        with np.errstate(divide="ignore", invalid="ignore"):
            tau = -num / den
        m = np.isfinite(tau) & (tau > 0.0) & (tau < L)
        if not m.any():
            return []
        idx = np.flatnonzero(m)
        tau = tau[idx]
        px, py = a[0] + tau * ux, a[1] + tau * uy
        # the vertex must lie between p(tau) and q, within R of p(tau)
        qx, qy = q[0] - px, q[1] - py
        vx, vy = V[idx, 0] - px, V[idx, 1] - py
        qq = qx * qx + qy * qy
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = (vx * qx + vy * qy) / qq
        keep = (lam > 0.0) & (lam < 1.0) & (np.hypot(vx, vy) <= self.max_range)
        return sorted(set(float(t) for t in tau[keep]))


class Probe:
    """Range readings at one point (the robot's position or a point of the piece being walked)."""

    __slots__ = ("point", "_robot", "_ring")

    def __init__(self, robot: RangingPointAutomaton, point: Point, ring: int | None = None):
        self._robot = robot
        self.point = point
        self._ring = ring  # the boundary being walked there

    @property
    def max_range(self) -> float:
        return self._robot.max_range

    def free_range(self, toward: Point, past_followed: bool = False) -> float:
        ring = self._ring if past_followed else None
        if past_followed and ring is None:
            raise RuntimeError("past_followed needs a point of the boundary being walked")
        return self._robot._free_range_at(self.point, toward, ring)

    def sees(self, q: Point) -> bool:
        return self._robot._sees_at(self.point, q)

    def endpoints(self, rank: Rank | None = None, below: float = math.inf, ties: float = 0.0
                  ) -> list[Endpoint]:
        return self._robot._endpoints_at(self.point, rank, below, ties)

    def free_ranges(self, points, q: Point) -> np.ndarray:
        """F toward q from several points (for one batch of samples)."""
        return self._robot._free_ranges(points, q)

    def followed_boundary_min(self, q: Point) -> float:
        return self._robot._followed_min_at(self.point, q)
