"""bugnav.bench.backend: a sweep names its backend by import path; the real one is bugnav itself."""

from __future__ import annotations

import pytest

from bugnav.bench.backend import DEFAULT_BACKEND, REAL, load_backend
from tests.bench.fake_backend import FAKE, FAKE_NAME
from tests.hand_scenes import BLOCK


def test_backends_are_resolved_by_name():
    assert load_backend(DEFAULT_BACKEND) is REAL
    assert load_backend(FAKE_NAME) is FAKE
    with pytest.raises(ValueError, match="expected 'module:attribute'"):
        load_backend("bugnav.bench.backend")
    with pytest.raises(ModuleNotFoundError):
        load_backend("bugnav.no_such_module:X")


def test_the_real_backend_is_the_library():
    assert "bug2" in REAL.registry().names("point") and "mbug" in REAL.registry().names("vehicle")
    REAL.validate(BLOCK)
    assert REAL.reachable(BLOCK) is True
    length, path = REAL.shortest_path(BLOCK)
    assert length == pytest.approx(2 * 17 ** 0.5 + 2) and path[0] == BLOCK.start and path[-1] == BLOCK.goal
    r = REAL.run_point(BLOCK, "bug2", direction="right")
    assert r.outcome == "reached" and r.path_length == 12.0


def test_reachable_on_a_prepared_scene_does_not_validate_again(monkeypatch):
    """The sweep prepares (and validates) a scene once; the ground truth then takes the prepared scene
    and gives the plain scene's answer without a second validation."""
    import bugnav
    from bugnav.scenes.polygon_fields import goal_walled, random_convex
    from bugnav.world import validate

    for scene in (random_convex(3), goal_walled(3)):
        prep = REAL.prepare(scene)
        calls = []
        orig = validate.validate_scene
        monkeypatch.setattr(validate, "validate_scene",
                            lambda *a, calls=calls, orig=orig, **k: calls.append(1) or orig(*a, **k))
        assert REAL.reachable(prep) == bugnav.reachable(scene) == scene.meta["reachable"]
        assert calls == [1]  # the plain scene's answer validated; the prepared one did not
        monkeypatch.undo()
