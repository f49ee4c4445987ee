"""Range sensing for the point automaton: a spec, the sensor, and the reading planners receive.

* :class:`RangeSensorSpec` - maximum range R (``0`` = tactile: no rays; ``inf`` = full visibility,
  the default), field of view, resolution (the number of rays), Gaussian noise.
* :class:`RangeSensor` - holds the world's :class:`~bugnav.geometry.raycast.RayCaster` privately and
  answers with plain data. It contains no planner logic.
* :class:`RangeReading` - plain data: origin, ray angles (world frame), distances (``inf`` where no
  obstacle lies within R), R; methods for hit points and for the endpoints of the continuous
  intervals of visible boundary (:meth:`RangeReading.discontinuities`), which TangentBug needs.

Semantics of a ray starting on the boundary (the robot touching an obstacle) are those of the kernel
with ``oriented=True``: a ray pointing strictly into the obstacle reads 0, a ray pointing into free
space or sliding along the boundary is not stopped by the boundary it starts on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from bugnav.errors import BugnavError
from bugnav.geometry.raycast import TWO_PI, RayCaster, is_full_circle, scan_angles
from bugnav.sensing.endpoints import END, FOV, JUMP, RANGE, START, Endpoint
from bugnav.sensing.noise import NoisySensor

#: Default largest angle of incidence (from the surface normal) at which a flat wall still reads as
#: one continuous boundary in :meth:`RangeReading.discontinuities`.
MAX_INCIDENCE = math.radians(80.0)


class SensorSpecError(BugnavError, ValueError):
    """An invalid sensor parameter (one line naming the parameter and the reason)."""


def _check(cond: bool, msg: str) -> None:
    if not cond:
        raise SensorSpecError(msg)


@dataclass(frozen=True, slots=True)
class RangeSensorSpec:
    """Parameters of a range sensor.

    max_range : R, in scene units. ``0`` is a tactile sensor (a reading has no rays; only contact can
        be felt, see :meth:`RangeSensor.free_range`); ``inf`` (default) sees everything in line of sight.
    fov : field of view in radians, centred on the heading; ``2 pi`` (default) is all around.
    resolution : the NUMBER OF RAYS spread over ``fov`` (see :func:`~bugnav.geometry.raycast.scan_angles`:
        a full circle has a ray every ``2 pi / resolution``; a narrower fan has rays at both of its ends,
        ``fov / (resolution - 1)`` apart). :attr:`angular_step` gives the spacing.
    noise_std : standard deviation of additive Gaussian noise on each hit distance (clipped to
        [0, R]); 0 (default) gives exact distances.
    seed : seed of the noise generator (used only when ``noise_std > 0``).
    """

    max_range: float = math.inf
    fov: float = TWO_PI
    resolution: int = 360
    noise_std: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        _check(not math.isnan(self.max_range) and self.max_range >= 0.0,
               f"range sensor: max_range must be >= 0 (0 = tactile, inf = unlimited), got {self.max_range}")
        _check(0.0 < self.fov <= TWO_PI + 1e-12, f"range sensor: fov must be in (0, 2 pi], got {self.fov}")
        _check(isinstance(self.resolution, int | np.integer) and self.resolution >= 1,
               f"range sensor: resolution is the number of rays, an integer >= 1, got {self.resolution!r}")
        _check(math.isfinite(self.noise_std) and self.noise_std >= 0.0,
               f"range sensor: noise_std must be a finite number >= 0, got {self.noise_std}")

    @property
    def is_tactile(self) -> bool:
        """R = 0: no rays, contact only."""
        return self.max_range == 0.0

    @property
    def angular_step(self) -> float:
        """Angle between adjacent rays (the whole fov for a single ray)."""
        if is_full_circle(self.fov):
            return TWO_PI / self.resolution
        return self.fov / (self.resolution - 1) if self.resolution > 1 else self.fov

    def angles(self, heading: float = 0.0) -> np.ndarray:
        """World-frame ray angles for a robot facing ``heading`` (empty for a tactile sensor)."""
        if self.is_tactile:
            return np.zeros(0)
        return scan_angles(self.resolution, self.fov, heading)


@dataclass(frozen=True, eq=False)
class RangeReading:
    """What a range sensor or a LIDAR returns. Plain data; arrays are read-only.

    origin : where the rays start (the robot's position).
    angles : (n,) world-frame ray angles, increasing.
    distances : (n,) distance to the first obstacle along each ray; ``inf`` where there is none
        within ``max_range``; 0 where the ray points into an obstacle the robot touches.
    max_range : R of the sensor.
    heading : the robot's heading (0 for the point automaton); ``relative_angles = angles - heading``.
    fov : the field of view (2 pi = all around: the first and last rays are neighbours).
    edge_ids : optional (n,) opaque ids of the boundary piece each ray hit (-1: none); filled by the
        exact :class:`RangeSensor`, None for a LIDAR.
    """

    origin: tuple[float, float]
    angles: np.ndarray
    distances: np.ndarray
    max_range: float
    heading: float = 0.0
    fov: float = TWO_PI
    edge_ids: np.ndarray | None = field(default=None)

    def __post_init__(self) -> None:
        a = np.array(self.angles, dtype=np.float64).reshape(-1)
        d = np.array(self.distances, dtype=np.float64).reshape(-1)
        if a.shape != d.shape:
            raise ValueError(f"RangeReading: {a.size} angles but {d.size} distances")
        a.setflags(write=False)
        d.setflags(write=False)
        object.__setattr__(self, "angles", a)
        object.__setattr__(self, "distances", d)
        object.__setattr__(self, "origin", (float(self.origin[0]), float(self.origin[1])))
        if self.edge_ids is not None:
            e = np.array(self.edge_ids, dtype=np.int64).reshape(-1)
            e.setflags(write=False)
            object.__setattr__(self, "edge_ids", e)

    # ------------------------------------------------------------------ basics
    def __len__(self) -> int:
        return len(self.angles)

    @property
    def full_circle(self) -> bool:
        return is_full_circle(self.fov)

    @property
    def relative_angles(self) -> np.ndarray:
        """Ray angles relative to the heading (the robot frame)."""
        return self.angles - self.heading

    @property
    def hit(self) -> np.ndarray:
        """(n,) bool: the ray met an obstacle within R."""
        return np.isfinite(self.distances)

    def points(self, include_misses: bool = False) -> np.ndarray:
        """Hit points (k, 2) in ray order. With ``include_misses``, (n, 2) with every ray's end point:
        the hit, or the point at R for a miss (NaN if R is infinite)."""
        d = self.distances
        if include_misses:
            d = np.where(np.isfinite(d), d, self.max_range if math.isfinite(self.max_range) else np.nan)
        else:
            keep = np.isfinite(d)
            d = d[keep]
        a = self.angles if include_misses else self.angles[np.isfinite(self.distances)]
        return np.stack([self.origin[0] + d * np.cos(a), self.origin[1] + d * np.sin(a)], axis=1)

    def point(self, i: int) -> tuple[float, float]:
        """The hit point of ray ``i`` (its distance must be finite)."""
        d, a = float(self.distances[i]), float(self.angles[i])
        return (self.origin[0] + d * math.cos(a), self.origin[1] + d * math.sin(a))

    # ------------------------------------------------------------------ continuity
    def continuous(self, max_incidence: float = MAX_INCIDENCE, jump: float = 0.0) -> np.ndarray:
        """(n,) bool: ray i and its successor (i + 1; for a full circle ray n-1's successor is ray 0;
        for a fan the last entry is False) see one continuous piece of boundary.

        Both must hit, and their distances must be consistent with one flat wall seen at an incidence
        of at most ``max_incidence`` from its normal: ``max(d_i, d_j) <= min(d_i, d_j) * cos(phi - s) /
        cos(phi)``, where s is the angle between the two rays (exact for a wall: rays at incidence alpha
        and alpha + s read h / cos(alpha), h / cos(alpha + s)). ``jump`` adds an absolute slack:
        ``|d_i - d_j| <= jump`` is always continuous (use it with noisy readings).
        """
        _check(0.0 < max_incidence < math.pi / 2, f"max_incidence must be in (0, pi/2), got {max_incidence}")
        n = len(self.angles)
        out = np.zeros(n, dtype=bool)
        if n == 0:
            return out
        d = self.distances
        d_next = np.roll(d, -1)
        step = np.diff(self.angles, append=self.angles[0] + TWO_PI)
        ratio = np.cos(max_incidence - step) / math.cos(max_incidence)
        both = np.isfinite(d) & np.isfinite(d_next)
        hi, lo = np.maximum(d, d_next), np.minimum(d, d_next)
        with np.errstate(invalid="ignore"):
            same = (hi <= lo * ratio) | (np.abs(d - d_next) <= jump)
        out = both & same
        if not self.full_circle or n == 1:
            out[-1] = False
        return out

    def intervals(self, max_incidence: float = MAX_INCIDENCE, jump: float = 0.0) -> list[tuple[int, int]]:
        """Maximal runs of rays seeing one continuous piece of boundary, as (first, last) ray indices in
        increasing angle, inclusive. For a full circle a run may wrap (first > last). A closed loop
        (every ray of a full circle hits and every neighbour pair is continuous) is ``[(0, n - 1)]``
        and has no endpoints."""
        n = len(self.angles)
        if n == 0:
            return []
        cont = self.continuous(max_incidence, jump)
        hit = self.hit
        if self.full_circle and n > 1 and cont.all():
            return [(0, n - 1)]
        # start the sweep just after a break, so that no run is cut by the array's end
        breaks = np.nonzero(~cont)[0]
        first = int(breaks[-1] + 1) % n if self.full_circle else 0
        runs: list[tuple[int, int]] = []
        cur: int | None = None
        for step in range(n):
            i = (first + step) % n
            if hit[i] and cur is None:
                cur = i
            if cur is not None and not cont[i]:
                runs.append((cur, i))
                cur = None
        return runs

    def discontinuities(self, max_incidence: float = MAX_INCIDENCE, jump: float = 0.0) -> list[Endpoint]:
        """The endpoints of every interval of :meth:`intervals`, in interval order (start, then end).

        A run of one ray gives two endpoints with the same index (a START and an END). The cause names
        what lies beyond the endpoint: a ray that hits something at a different range (JUMP), a ray
        that sees nothing within R (RANGE), or the edge of a narrower field of view (FOV).
        """
        n = len(self.angles)
        runs = self.intervals(max_incidence, jump)
        if not runs or (self.full_circle and runs == [(0, n - 1)] and n > 1
                        and self.continuous(max_incidence, jump).all()):
            return []
        hit = self.hit
        full = self.full_circle
        out: list[Endpoint] = []

        def cause(nb: int) -> str:
            if not full and (nb < 0 or nb >= n):
                return FOV
            return JUMP if hit[nb % n] else RANGE

        for a, b in runs:
            out.append(self._endpoint(a, START, cause(a - 1)))
            out.append(self._endpoint(b, END, cause(b + 1)))
        return out

    def _endpoint(self, i: int, side: str, why: str) -> Endpoint:
        return Endpoint(self.point(i), why, float(self.distances[i]), float(self.angles[i]), index=i, side=side)


class RangeSensor(NoisySensor):
    """A range sensor on a world: exact distances by the shared ray kernel (plus optional noise).

    Built from the World (which it keeps private, through its RayCaster) or from a prepared
    ``caster`` shared with other sensors. The noise (:class:`~bugnav.sensing.noise.NoisySensor`,
    seeded with ``spec.seed``) belongs to the instance: the same sequence of calls gives the same
    readings.
    """

    def __init__(self, world=None, spec: RangeSensorSpec | None = None, *, caster: RayCaster | None = None):
        if caster is None:
            if world is None:
                raise ValueError("RangeSensor needs a world or a caster")
            caster = world.ray_caster
        self._caster = caster
        self._spec = spec if spec is not None else RangeSensorSpec()
        super().__init__(self._spec.noise_std, self._spec.max_range, self._spec.seed)

    @property
    def spec(self) -> RangeSensorSpec:
        return self._spec

    def read(self, origin, heading: float = 0.0) -> RangeReading:
        """A reading from ``origin`` for a robot facing ``heading`` (empty if the sensor is tactile)."""
        spec = self._spec
        ang = spec.angles(heading)
        o = (float(origin[0]), float(origin[1]))
        if ang.size == 0:
            d = np.zeros(0)
            e = np.zeros(0, dtype=np.int64)
        else:
            d, e = self._caster.cast_with_edges(o, ang, spec.max_range)
            d = self.add_noise(d)
        return RangeReading(o, ang, d, spec.max_range, float(heading), spec.fov, e)

    def free_range(self, origin, angle: float) -> float:
        """Distance from ``origin`` to the first obstacle in direction ``angle`` (DistBug's F): ``inf``
        if there is none within R. For R = 0 (tactile) it is 0 when that direction points into an
        obstacle the robot touches, else ``inf``."""
        d = self._caster.cast((float(origin[0]), float(origin[1])), np.array([float(angle)]),
                              self._spec.max_range)
        return float(self.add_noise(d)[0])
