"""bugnav.geometry.polygons: signed area, orientation, ring cleaning."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from bugnav.geometry.polygons import (
    clean_ring,
    oriented,
    ring_neighbours,
    ring_signed_areas,
    signed_area,
    strip_closing_repeat,
)


def _star(rng, k=9, c=(0.0, 0.0)):
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    r = rng.uniform(0.5, 2.0, k)
    return np.stack([c[0] + r * np.cos(ang), c[1] + r * np.sin(ang)], axis=1)


@pytest.mark.parametrize("seed", range(20))
def test_signed_area_is_shapely_area_with_the_orientation_sign(seed):
    ring = _star(np.random.default_rng(seed))
    area = shapely.Polygon(ring).area
    assert signed_area(ring) == pytest.approx(area, rel=1e-12)
    assert signed_area(ring[::-1]) == pytest.approx(-area, rel=1e-12)


def test_signed_area_far_from_the_origin_keeps_its_precision():
    sq = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [0.0, 1.0]]) + 1e9  # exact coordinates
    assert signed_area(sq) == 3.0  # absolute products (~1e18) would lose the area in their rounding
    assert signed_area(sq[:2]) == 0.0


def test_ring_signed_areas_are_the_per_ring_areas_bit_for_bit():
    rng = np.random.default_rng(5)
    rings = [_star(rng, int(rng.integers(3, 12)), rng.uniform(-50, 50, 2)) for _ in range(12)]
    rings = [r if i % 2 else r[::-1] for i, r in enumerate(rings)]
    offsets = np.concatenate([[0], np.cumsum([len(r) for r in rings])])
    got = ring_signed_areas(np.vstack(rings), offsets)
    assert got.tolist() == [signed_area(r) for r in rings]


def test_oriented_makes_shells_ccw_and_holes_cw():
    ring = _star(np.random.default_rng(2))
    for r in (ring, ring[::-1]):
        assert signed_area(oriented(r, hole=False)) > 0
        assert signed_area(oriented(r, hole=True)) < 0
    assert oriented(ring, hole=False) is ring  # already counter-clockwise: not copied


def test_cleaning_and_closing_repeats():
    raw = [(0, 0), (1, 0), (1 + 1e-12, 0), (1, 1), (0, 1), (0, 1e-12), (0, 0)]
    assert clean_ring(raw, 1e-9).tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]]
    # validation keeps every vertex but the closing repeat, to report zero-length edges itself
    assert strip_closing_repeat(raw, 1e-9) == [(0.0, 0.0), (1.0, 0.0), (1 + 1e-12, 0.0), (1.0, 1.0),
                                               (0.0, 1.0), (0.0, 1e-12)]
    assert strip_closing_repeat([(2, 3)], 1.0) == [(2.0, 3.0)]


def test_ring_neighbours_walk_each_ring_in_a_loop():
    nxt, prv = ring_neighbours([4, 3, 5])
    assert nxt.tolist() == [1, 2, 3, 0, 5, 6, 4, 8, 9, 10, 11, 7]
    assert np.array_equal(prv[nxt], np.arange(12))
    assert [a.size for a in ring_neighbours([])] == [0, 0]


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from bugnav.geometry.polygons import ring_fsums  # noqa: E402


@settings(max_examples=300, deadline=None)
@given(st.lists(st.lists(st.floats(-1e250, 1e250, allow_nan=False) | st.sampled_from([0.0, -0.0, 1e-16, 1.0, 1e16]),
                         max_size=30), max_size=8))
def test_ring_fsums_is_math_fsum_bit_for_bit(groups):
    """The compiled fsum (partials and the half-even correction) is math.fsum's, value by value:
    cancellations, huge and tiny terms, signed zeros, empty rings."""
    import math

    values = np.array([v for g in groups for v in g], dtype=float)
    sizes = np.array([len(g) for g in groups], dtype=np.int64)
    first = np.cumsum(sizes) - sizes
    got = ring_fsums(values, first, sizes).tolist()
    assert [v.hex() for v in got] == [math.fsum(g).hex() for g in groups]


def test_ring_fsums_on_edge_lengths_and_the_classic_cases():
    import math

    rng = np.random.default_rng(0)
    v = rng.uniform(0, 1, 1000) * 10.0 ** rng.integers(-8, 8, 1000)
    sizes = np.array([1, 2, 3, 10, 100, 884])
    first = np.cumsum(sizes) - sizes
    assert ring_fsums(v, first, sizes).tolist() == [math.fsum(v[a:a + b]) for a, b in zip(first, sizes, strict=True)]
    assert ring_fsums(np.array([1e-16, 1.0, 1e16]), np.array([0]), np.array([3]))[0] == math.fsum([1e-16, 1.0, 1e16])
