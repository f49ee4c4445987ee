"""The vehicle's LIDAR: beams in the robot frame, finite range, seeded Gaussian noise.

A :class:`Lidar` scans from a pose ``(x, y, theta)`` through the shared ray kernel
(:class:`~bugnav.geometry.raycast.RayCaster`, held privately) and returns a
:class:`~bugnav.sensing.range.RangeReading` (alias :data:`LidarScan`): world-frame beam angles,
ranges (``inf`` = no return within ``max_range``), the pose's position and heading. It contains no
planner logic.

Noise (:class:`~bugnav.sensing.noise.NoisySensor`): each return gets ``N(0, noise_std)`` added and is
clipped to ``[0, max_range]``; beams with no return stay ``inf``. The generator
(``numpy.random.default_rng(seed)``) belongs to the instance, so the n-th scan of a Lidar built with a
given seed is the same in every run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bugnav.geometry.raycast import TWO_PI, RayCaster, scan_angles
from bugnav.sensing.noise import NoisySensor
from bugnav.sensing.range import RangeReading, SensorSpecError

#: A LIDAR scan is a range reading taken from a pose.
LidarScan = RangeReading


@dataclass(frozen=True, slots=True)
class LidarSpec:
    """LIDAR parameters.

    beams : number of beams over ``fov`` (same layout as :func:`~bugnav.geometry.raycast.scan_angles`:
        a full circle has a beam every ``2 pi / beams`` starting straight ahead; a narrower fan is
        centred on the heading with beams at both ends).
    fov : field of view (radians), default 2 pi.
    max_range : metres (scene units); default 10 m, finite and > 0.
    noise_std : standard deviation of the Gaussian range noise; 0 = exact.
    seed : seed of the instance's noise generator.
    """

    beams: int = 360
    fov: float = TWO_PI
    max_range: float = 10.0
    noise_std: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        if not (isinstance(self.beams, int | np.integer) and self.beams >= 1):
            raise SensorSpecError(f"lidar: beams must be an integer >= 1, got {self.beams!r}")
        if not (0.0 < self.fov <= TWO_PI + 1e-12):
            raise SensorSpecError(f"lidar: fov must be in (0, 2 pi], got {self.fov}")
        if not (self.max_range > 0.0):
            raise SensorSpecError(f"lidar: max_range must be > 0, got {self.max_range}")
        if not (math.isfinite(self.noise_std) and self.noise_std >= 0.0):
            raise SensorSpecError(f"lidar: noise_std must be a finite number >= 0, got {self.noise_std}")

    @property
    def beam_angles(self) -> np.ndarray:
        """Beam angles in the robot frame (0 = straight ahead), increasing."""
        return scan_angles(self.beams, self.fov, 0.0)


class Lidar(NoisySensor):
    """A simulated LIDAR on a world (or on a prepared, shareable ``caster``)."""

    def __init__(self, world=None, spec: LidarSpec | None = None, *, caster: RayCaster | None = None):
        if caster is None:
            if world is None:
                raise ValueError("Lidar needs a world or a caster")
            caster = world.ray_caster
        self._caster = caster
        self._spec = spec if spec is not None else LidarSpec()
        self._beams = self._spec.beam_angles
        super().__init__(self._spec.noise_std, self._spec.max_range, self._spec.seed)

    @property
    def spec(self) -> LidarSpec:
        return self._spec

    def scan(self, pose) -> RangeReading:
        """One scan from ``pose = (x, y, theta)``."""
        x, y, theta = float(pose[0]), float(pose[1]), float(pose[2])
        spec = self._spec
        ang = self._beams + theta
        d = self.add_noise(self._caster.cast((x, y), ang, spec.max_range))
        return RangeReading((x, y), ang, d, spec.max_range, theta, spec.fov)
