"""bugnav.world.arrays: one pass over a scene's vertices, in scene order, with the scene's tolerance."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings

from bugnav.geometry.tolerance import Tolerance
from bugnav.world.arrays import SceneArrays, tolerance_of
from bugnav.world.scene import Scene
from tests.scene_variants import variant_scenes


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(variant_scenes())
def test_the_arrays_are_the_scene_points_and_its_tolerance(scene):
    a = SceneArrays.of(scene)
    assert [tuple(p) for p in a.points.tolist()] == scene.points()[2:]
    assert a.tol == Tolerance.for_points(scene.points())
    rings = [(oi, ri, r) for oi, o in enumerate(scene.obstacles) for ri, r in enumerate(o.rings)]
    assert a.ring_owner.tolist() == [oi for oi, _, _ in rings]
    assert a.ring_index.tolist() == [ri for _, ri, _ in rings]
    assert a.ring_count.tolist() == [len(r) for _, _, r in rings]
    for k, (_, _, r) in enumerate(rings):
        s = int(a.ring_start[k])
        assert [tuple(p) for p in a.points[s:s + len(r)].tolist()] == list(r)
    assert a.vertex_ring().tolist() == [k for k, (_, _, r) in enumerate(rings) for _ in r]


def test_non_finite_and_empty_scenes_take_the_list_rule():
    for pts in ([(0.0, 0.0), (math.nan, 1.0), (2.0, 2.0)], [(math.inf, 0.0), (1.0, 1.0), (0.0, 2.0)]):
        got = tolerance_of((0.0, 0.0), (1.0, 0.0), np.array(pts))
        assert got == Tolerance.for_points([(0.0, 0.0), (1.0, 0.0), *pts])
    empty = SceneArrays.of(Scene((0, 0), (3, 4)))
    assert empty.points.shape == (0, 2) and empty.tol == Tolerance.for_points([(0, 0), (3, 4)])
    assert empty.n_obstacles == 0 and empty.vertex_ring().size == 0


def test_far_from_the_origin_the_float_spacing_sets_the_tolerance():
    a = SceneArrays.of(Scene((1e9, 1e9), (1e9 + 10, 1e9), [[(1e9 + 4, 1e9 - 1), (1e9 + 6, 1e9 - 1),
                                                                (1e9 + 5, 1e9 + 1)]]))
    assert a.tol.length == Tolerance.for_points([(1e9, 1e9), (1e9 + 10, 1e9)]).length > 1e-10 * 10


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(variant_scenes())
def test_the_extent_is_the_list_rules(scene):
    """finite, scale and magnitude (compiled pass) are what Tolerance.for_points reads from the points."""
    a = SceneArrays.of(scene)
    pts = scene.points()
    assert a.finite == all(math.isfinite(v) for p in pts for v in p)
    if a.finite:
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        assert a.scale == max(1.0, math.hypot(max(xs) - min(xs), max(ys) - min(ys)))
        assert a.magnitude == max(abs(v) for v in xs + ys)


def test_non_finite_points_anywhere_are_seen():
    for bad in ((math.nan, 0.0), (0.0, math.inf), (-math.inf, 1.0)):
        for where in ("start", "goal", "vertex"):
            S, T, ring = (0.0, 0.0), (5.0, 0.0), [(1.0, 1.0), (2.0, 1.0), (2.0, 2.0)]
            if where == "start":
                S = bad
            elif where == "goal":
                T = bad
            else:
                ring[1] = bad
            a = SceneArrays.of(Scene(S, T, [ring]))
            assert not a.finite and a.tol == Tolerance.for_points([S, T, *ring])
