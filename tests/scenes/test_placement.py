"""bugnav.scenes.placement: the shapes and placements the generators build from (values by hand)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import Polygon

from bugnav.scenes import placement as P


def test_rotation_and_placement():
    R = P.rotation(math.pi / 2)
    assert np.allclose(R @ [1.0, 0.0], [0.0, 1.0])
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    placed = P.place_shape(sq, (10.0, 5.0), math.pi)
    assert np.allclose(placed[2], [9.0, 4.0])  # (1, 1) turned half round, then moved to (10, 5)


def test_u_and_l_shapes_have_their_areas():
    u = Polygon(P.u_shape(4.0, 3.0, 0.5))
    l_ = Polygon(P.l_shape(4.0, 3.0, 0.5))
    assert u.is_valid and l_.is_valid and u.area > 0 and l_.area == pytest.approx(0.5 * (4 + 3 - 0.5))


def test_seeded_shapes_are_deterministic_and_convex():
    a = P.convex_shape(P.as_rng(3), 2.0)
    b = P.convex_shape(P.as_rng(3), 2.0)
    assert np.array_equal(a, b)
    poly = Polygon(a)
    assert poly.is_valid and poly.convex_hull.area == pytest.approx(poly.area)


def test_spread_angles_keep_their_gap():
    ang = np.sort(P.spread_angles(P.as_rng(1), 8, 0.3))
    gaps = np.diff(np.concatenate([ang, [ang[0] + 2 * math.pi]]))
    assert len(ang) == 8 and gaps.min() >= 0.3 - 1e-12


# ------------------------------------------------------------ the placement rule: kernel vs shapely

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from bugnav.scenes.generators import GENERATORS  # noqa: E402


def _square(x, y, w, h=None):
    h = w if h is None else h
    return np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]], dtype=float)


class Checked(P.Field):
    """A Field whose every answer is compared with the shapely rule; counts the kernel's verdicts."""

    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self.verdicts = {P._FITS: 0, P._NOT: 0, P._UNSURE: 0}

    def fits(self, xy, holes=()):
        got = super().fits(xy, holes)
        assert got == self.fits_shapely(np.asarray(xy, dtype=float), holes), (xy, holes)
        return got

    def kernel(self, xy, holes=()):
        """The kernel's own verdict (no fallback)."""
        rings = [np.asarray(xy, float), *(np.asarray(h, float) for h in holes)]
        new = np.ascontiguousarray(np.concatenate(rings))
        starts = np.cumsum([0] + [len(r) for r in rings])
        keep = np.array([(k[0], k[1], r) for k, r in self.keep_out], dtype=float).reshape(-1, 3)
        return int(P._certify(new, starts, self._pts[:self._npts], self._ring_start[:self._nrings + 1],
                              self._ring_owner[:self._nrings], self._circ[:len(self.circles)], keep,
                              float(self.gap), self._scale))


@pytest.mark.parametrize("kind", list(GENERATORS))
def test_every_attempt_of_the_generators_is_the_shapely_rule(kind, monkeypatch):
    """Every placement attempt of three scenes per generator: the answer is the shapely rule's, and the
    kernel answered it alone (no attempt was close enough to a threshold to need shapely)."""
    made: list[Checked] = []

    def field(*a, **k):
        made.append(Checked(*a, **k))
        return made[-1]

    import bugnav.scenes.polygon_fields as F

    monkeypatch.setattr(F, "Field", field)
    unsure = []
    orig = P._certify
    monkeypatch.setattr(P, "_certify", lambda *a: unsure.append(orig(*a)) or unsure[-1])
    for i in range(3):
        GENERATORS[kind](np.random.default_rng([5, i]))
    if kind in ("maze", "rooms", "spiral"):
        assert not made  # grid worlds place nothing
        return
    assert made and len(unsure) > 20
    assert unsure.count(P._UNSURE) == 0 and P._FITS in unsure and P._NOT in unsure


def test_exactly_gap_apart_is_left_to_shapely():
    """Two squares exactly ``gap`` apart (the distance is exact in floats): the kernel cannot tell
    ``distance < gap`` from its own float error, so it hands the case to shapely, which says they fit;
    a hair closer they do not, a hair farther they do - the kernel answers those alone."""
    f = Checked(0.5)
    assert f.add(_square(0.0, 0.0, 1.0))
    assert f.kernel(_square(1.5, 0.0, 1.0)) == P._UNSURE and f.fits(_square(1.5, 0.0, 1.0))
    assert f.kernel(_square(1.5 - 1e-6, 0.0, 1.0)) == P._NOT and not f.fits(_square(1.5 - 1e-6, 0.0, 1.0))
    assert f.kernel(_square(1.5 + 1e-6, 0.0, 1.0)) == P._FITS and f.fits(_square(1.5 + 1e-6, 0.0, 1.0))


def test_overlaps_whose_vertices_are_far_from_the_other_are_caught():
    """A cross of two long thin bars: no vertex of either is near the other's edges, the edges cross;
    a small square inside a big one (nested, far from its boundary); a square inside a ring's hole is
    not in the ring."""
    f = Checked(0.5)
    assert f.add(_square(0.0, 4.5, 10.0, 1.0))  # a horizontal bar
    assert f.kernel(_square(4.5, 0.0, 1.0, 10.0)) == P._NOT and not f.fits(_square(4.5, 0.0, 1.0, 10.0))
    g = Checked(0.5)
    assert g.add(_square(0.0, 0.0, 20.0))
    assert g.kernel(_square(9.0, 9.0, 1.0)) == P._NOT and not g.fits(_square(9.0, 9.0, 1.0))
    assert g.kernel(_square(-30.0, -30.0, 70.0)) == P._NOT  # the new one holds the placed one
    h = Checked(0.5)
    assert h.add(_square(0.0, 0.0, 20.0), [_square(5.0, 5.0, 10.0)])
    assert h.kernel(_square(9.0, 9.0, 1.0)) == P._FITS and h.fits(_square(9.0, 9.0, 1.0))  # in the hole
    assert not h.fits(_square(5.2, 9.0, 1.0))  # in the hole, closer than the gap to it


def test_keep_outs_and_invalid_shapes():
    f = Checked(0.5, [((0.0, 0.0), 1.5)])
    assert not f.fits(_square(-1.0, -1.0, 2.0))  # covers the keep-out centre
    assert not f.fits(_square(1.0, -1.0, 2.0))  # 1.0 from it
    assert f.fits(_square(1.6, -1.0, 2.0))  # 1.6 from it
    assert f.kernel(_square(0.0, -1.0, 2.0)) == P._UNSURE  # the centre on its boundary: shapely's call
    assert not f.fits(_square(0.0, -1.0, 2.0))
    bowtie = np.array([[3.0, 3.0], [5.0, 5.0], [5.0, 3.0], [3.0, 5.0]])
    assert f.kernel(bowtie) == P._UNSURE and not f.fits(bowtie)  # not a valid polygon
    f.keep_out.append((np.array([10.0, 10.0]), 1.0))  # a keep-out added later is seen
    assert not f.fits(_square(9.5, 9.5, 1.0)) and f.fits(_square(12.0, 12.0, 1.0))


@st.composite
def _shapes(draw):
    kind = draw(st.sampled_from(["convex", "star", "u", "l"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    r = draw(st.floats(0.5, 6.0))
    if kind == "convex":
        local = P.convex_shape(rng, r, draw(st.floats(1.0, 8.0)))
    elif kind == "star":
        local = P.star_shape(rng, r)
    elif kind == "u":
        local = P.u_shape(2 * r, 1.5 * r, 0.3 * r)
    else:
        local = P.l_shape(2 * r, 1.5 * r, 0.3 * r)
    return local


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(_shapes(), st.floats(0, 30), st.floats(0, 30), st.floats(0, 2 * math.pi)),
                min_size=2, max_size=12),
       st.sampled_from([0.0, 1e-9, 0.3, 0.8]), st.floats(0.0, 10.0))
def test_the_kernel_never_contradicts_shapely(shapes, gap, scale_shift):
    """Random convex, star, U and L shapes dropped into a field (many near each other, some
    overlapping, some at distances about the gap): every answer is the shapely rule's, the kernel's
    own verdict included whenever it gives one."""
    f = Checked(gap, [((15.0, 15.0), 1.5)])
    for local, x, y, a in shapes:
        xy = P.place_shape(local, (x + scale_shift, y), a)
        v = f.kernel(xy)
        if v != P._UNSURE:
            assert (v == P._FITS) == f.fits_shapely(xy)
        f.add(xy)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.3, 2.0), st.floats(-1e-7, 1e-7), st.floats(0, 2 * math.pi), st.integers(0, 3))
def test_near_the_gap_at_any_angle(gap, eps, angle, side):
    """A unit square, then a copy at gap + eps from it across one side, the pair turned by ``angle``:
    at distances within float error of the gap the answer is still shapely's."""
    sq = _square(-0.5, -0.5, 1.0)
    off = np.array([[1.0 + gap + eps, 0.0], [0.0, 1.0 + gap + eps], [-1.0 - gap - eps, 0.0],
                    [0.0, -1.0 - gap - eps]][side])
    f = Checked(gap)
    assert f.add(P.place_shape(sq, (50.0, 50.0), angle))
    f.add(P.place_shape(sq + off, (50.0, 50.0), angle))


@pytest.mark.parametrize("kind", ["random_convex", "random_nonconvex", "u_trap", "goal_walled", "start_walled"])
def test_the_reference_rule_builds_the_same_scenes(kind):
    """Under ``reference_rule()`` every placement is the shapely rule's alone: the scenes are the
    same, bit for bit, as with the kernel (and the rule is off again after the block)."""
    fast = [GENERATORS[kind](np.random.default_rng([2, i])) for i in range(3)]
    with P.reference_rule():
        ref = [GENERATORS[kind](np.random.default_rng([2, i])) for i in range(3)]
        assert P._REFERENCE.get()
    assert not P._REFERENCE.get()
    assert [s.to_data() for s in ref] == [s.to_data() for s in fast]
