"""Path-length bounds of the planners, evaluated on a scene's metrics (:mod:`bugnav.world.metrics`).

Let D = |ST| and p_i the perimeter of obstacle i (every ring of it: shell and holes).

* Bug1 (Lumelsky & Stepanov 1987): P <= D + 1.5·Σ p_i over the obstacles that meet the closed disc of
  radius D centred at T.
* Bug2 (Lumelsky & Stepanov 1987): P <= D + ½·Σ n_i·p_i, n_i the number of times the segment ST
  meets obstacle i's boundary.
* TangentBug (Kamon, Rivlin & Rimon 1998, as quoted by LaValle): P <= D + Σ p_i + Σ m_i·p_i over the
  obstacles meeting the disc of radius D about T, m_i the number of local minima of d(., T) along
  obstacle i's boundary (every ring).
* Alg1 and Alg2 (Sankaranarayanan & Vidyasagar 1990; the slides: P <= D + 2·Σ p_i over the obstacles
  meeting the segment ST). What bugnav proves for its reading of rules (c) and (d)
  (docs/algorithms.md): a boundary on which the robot defined h hit points is walked at most
  h times its perimeter, so P <= D + Σ h_i·p_i, h_i the number of hit points on obstacle i. That is
  the slides' bound (and better) while no obstacle is hit more than twice.
  Alg1 hits only where the segment ST enters an obstacle, so h_i <= floor(n_i / 2) (n_i as for
  Bug2): P <= D + Σ floor(n_i / 2)·p_i, a bound on the scene. Alg2's hit points are not on ST and we
  have no count of them from the scene: its Result carries D + Σ h_i·p_i with the run's own h_i.
* Universal lower bound (Lumelsky & Stepanov): for any algorithm of the Bug model there are scenes
  on which its path is at least D + Σ p_i over the obstacles meeting the disc. It is a worst-case
  statement, reported for reference, not a lower bound on a particular run (that is the optimal
  length, >= D).

Each function takes the metrics (any object with ``D``, ``perimeters``, ``crossings``, ``meets_disc``,
``disc_perimeter`` and ``local_minima``) and returns the bound; :func:`alg2_bound` takes the run's hit
points per obstacle too.

>>> from types import SimpleNamespace
>>> m = SimpleNamespace(D=10.0, perimeters=(8.0,), crossings=(2,), disc_perimeter=8.0)
>>> bug1_bound(m), bug2_bound(m), alg1_bound(m), alg2_bound(m, (1,))
(22.0, 18.0, 18.0, 18.0)
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from typing import Any


def bug1_bound(m: Any) -> float:
    return m.D + 1.5 * m.disc_perimeter


def bug2_bound(m: Any) -> float:
    if len(m.crossings) != len(m.perimeters):
        raise ValueError("crossings and perimeters differ in length")
    return m.D + 0.5 * math.fsum(map(operator.mul, m.crossings, m.perimeters))


def tangentbug_bound(m: Any) -> float:
    return m.D + math.fsum((1 + k) * p for k, p, inside in zip(m.local_minima, m.perimeters, m.meets_disc,
                                                                 strict=True) if inside)


def alg1_bound(m: Any) -> float:
    """D + Σ floor(n_i / 2)·p_i: at most floor(n_i / 2) hit points on obstacle i (each where ST enters
    it), each walking the boundary at most once more (docs/algorithms.md)."""
    return m.D + math.fsum((n // 2) * p for n, p in zip(m.crossings, m.perimeters, strict=True))


def alg2_bound(m: Any, hits: Sequence[int]) -> float:
    """D + Σ h_i·p_i with h_i the number of hit points the run defined on obstacle i."""
    return m.D + math.fsum(h * p for h, p in zip(hits, m.perimeters, strict=True))


def universal_lower_bound(m: Any) -> float:
    """D + Σp_i over the obstacles meeting the disc: some scene forces any Bug algorithm this long
    (Lumelsky & Stepanov). Not a lower bound on a run on this scene (that is the optimal length)."""
    return m.D + m.disc_perimeter
