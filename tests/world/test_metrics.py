"""bugnav.world.metrics: what the bounds count."""

from __future__ import annotations

from tests.hand_scenes import ALONG_EDGE, BLOCK, GRAZE


def test_grazing_vertex_counts_twice_in_bug2_bound():
    from bugnav.world.metrics import scene_metrics

    assert scene_metrics(GRAZE).crossings == (2,)
    assert scene_metrics(ALONG_EDGE).crossings == (2,)
    assert scene_metrics(BLOCK).crossings == (2,)


# ---------------------------------------------------------------------------------------------------
# The vectorised metrics against one shapely polygon per obstacle (scene_metrics_reference)
# ---------------------------------------------------------------------------------------------------

import math  # noqa: E402

import numpy as np  # noqa: E402
import shapely  # noqa: E402
from hypothesis import HealthCheck, given, settings  # noqa: E402

from bugnav.world.metrics import scene_metrics, scene_metrics_reference  # noqa: E402
from bugnav.world.scene import Obstacle, Scene  # noqa: E402
from bugnav.world.shapes import scene_polygons  # noqa: E402
from tests.scene_variants import transformed, variant_scenes  # noqa: E402
from tests.strategies import random_scene  # noqa: E402


def _same(scene):
    a, b = scene_metrics(scene), scene_metrics_reference(scene)
    assert a == b and [v.hex() for v in a.perimeters] == [v.hex() for v in b.perimeters]
    return a


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(variant_scenes())
def test_the_vectorised_metrics_are_shapelys_bit_for_bit(scene):
    _same(scene)


def test_perimeters_are_shapelys_length_exactly_with_holes_and_far_away():
    for seed in range(10):
        for kw in ({}, {"shift": (1e9, -1e9)}, {"scale": 1e-6}, {"collinear": True, "angle": 2.0}):
            sc = transformed(random_scene(seed, enclose="both"), **kw)  # frames with holes around S and T
            m = _same(sc)
            assert list(m.perimeters) == shapely.length(np.array(scene_polygons(sc), dtype=object)).tolist()


def test_disc_and_crossings_at_the_thresholds():
    """An obstacle whose distance to T is exactly D (meets), just beyond D + tol (does not), T inside
    an obstacle's box but in its hole (a room), and ST along an edge, through a vertex and crossing
    many teeth: the screening hands the doubtful ones to shapely."""
    D = 10.0
    sq = [(4, -1), (6, -1), (6, 1), (4, 1)]
    touching_disc = [(10, 10), (11, 10), (11, 11), (10, 11)]  # nearest point (10, 10): distance 10 from T
    beyond = [(10, 10 + 1e-6), (11, 10 + 1e-6), (11, 11), (10, 11)]
    room = Obstacle.of([(8, -3), (13, -3), (13, 3), (8, 3)], [[(9, -2), (12, -2), (12, 2), (9, 2)]])
    comb = [(1, -2), (1.2, -2), (1.2, 1), (1.4, 1), (1.4, -2), (1.6, -2), (1.6, 1), (1.8, 1), (1.8, -2),
            (2, -2), (2, 2), (1, 2)]
    sc = Scene((0, 0), (D, 0), [sq, touching_disc, beyond, room, comb])
    m = _same(sc)
    assert m.meets_disc == (True, True, False, True, True)
    assert m.crossings == (2, 0, 0, 2, 6)  # the comb: x = 1, 1.2, 1.4, 1.6, 1.8, 2
    graze = Scene((0, 0), (10, 0), [[(4, 0), (5, -1), (6, -1), (6, -2), (3, -2)],  # ST touches a vertex
                                    [(7, 0), (8, 0), (8, 1), (7, 1)]])  # ST along an edge
    assert _same(graze).crossings == (2, 2)
    assert math.isclose(_same(graze).D, 10.0)


def test_a_repeated_vertex_is_one_vertex_in_the_local_minima():
    """A shell that repeats a vertex (or closes on its first) used to divide by the zero length of the
    edge between the copies (found by the range planners' property test): the count is the clean
    ring's (validation refuses such a file, but the metrics take any Scene)."""
    from bugnav.world.metrics import ring_local_minima

    clean = [(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0)]
    goal = (2.0, 6.0)
    want = ring_local_minima(clean, goal, 1e-9)
    assert want == 2  # the feet of T on the top and the bottom edge
    for repeated in ([clean[0], *clean], [*clean, clean[0]], [clean[0], clean[1], clean[1], clean[2], clean[3]]):
        assert ring_local_minima(repeated, goal, 1e-9) == want
    scene = Scene(start=(2.0, -3.0), goal=goal,
                  obstacles=[Obstacle(shell=[clean[0], clean[0], *clean[1:]])])
    assert scene_metrics(scene).crossings == scene_metrics(Scene(start=(2.0, -3.0), goal=goal,
                                                                 obstacles=[Obstacle(shell=clean)])).crossings


# ---------------------------------------------------------------------------------------------------
# The compiled pass (numba) against the numpy version: the same SceneMetrics, bit for bit
# ---------------------------------------------------------------------------------------------------

import pytest  # noqa: E402

from bugnav.world import metrics as M  # noqa: E402
from tests.strategies import random_hard_scene  # noqa: E402


def _compiled_is_numpy(scene, monkeypatch):
    fast = scene_metrics(scene)
    with monkeypatch.context() as m:
        m.setattr(M, "HAVE_KERNEL", False)
        slow = scene_metrics(scene)
    assert fast == slow and [v.hex() for v in fast.perimeters] == [v.hex() for v in slow.perimeters], scene.name
    return fast


@pytest.mark.skipif(not M.HAVE_KERNEL, reason="numba not installed")
def test_the_compiled_metrics_are_the_numpy_ones_bit_for_bit(monkeypatch):
    calls = []
    real = M._metrics_pass
    monkeypatch.setattr(M, "_metrics_pass", lambda *a: calls.append(1) or real(*a))
    seen_cross, seen_meets = set(), set()
    for seed in range(25):
        for sc in (random_scene(seed, enclose=[None, "start", "goal", "both"][seed % 4]), random_hard_scene(seed)):
            for kw in ({}, {"shift": (1e9, -1e9)}, {"scale": 1e-6, "angle": 1.0}, {"collinear": True}):
                t = transformed(sc, **kw)
                m = _compiled_is_numpy(t, monkeypatch)
                seen_cross |= set(m.crossings)
                seen_meets |= set(m.meets_disc)
                v = t.obstacles[0].shell[0]  # S placed so that ST passes through a vertex
                S = (2 * v[0] - t.goal[0], 2 * v[1] - t.goal[1])
                _compiled_is_numpy(Scene(S, t.goal, t.obstacles), monkeypatch)
                _compiled_is_numpy(Scene(t.start, t.start, t.obstacles), monkeypatch)  # D = 0
    assert calls and {0, 2} <= seen_cross and seen_meets == {True, False}


@pytest.mark.skipif(not M.HAVE_KERNEL, reason="numba not installed")
@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(variant_scenes())
def test_the_compiled_metrics_agree_on_transformed_scenes(monkeypatch, scene):
    _compiled_is_numpy(scene, monkeypatch)
