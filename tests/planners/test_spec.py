"""bugnav.planners.spec: a planner's parameters come from its constructor; build refuses what it lacks."""

from __future__ import annotations

import pytest

import bugnav
from bugnav.planners.registry import UnknownPlannerError
from bugnav.planners.spec import PlannerParameterError
from tests.hand_scenes import BOX
from tests.planner_lists import REG


def test_defaults_come_from_the_constructor_and_are_recorded():
    spec = REG.get("vfh")
    assert spec.parameters()["tie"] == 4.0 and spec.parameters()["guard"] is True
    r = bugnav.run(BOX, "vfh", tie=2.0, time_limit=30.0)
    assert r.params["tie"] == 2.0 and r.params["threshold"] == 15.0


@pytest.mark.parametrize("name", REG.names())
def test_unknown_parameter_is_one_clear_line(name):
    with pytest.raises(PlannerParameterError) as exc:
        bugnav.run(BOX, name, no_such_thing=1)
    msg = str(exc.value)
    assert "\n" not in msg and name in msg and "no_such_thing" in msg and "its parameters:" in msg


def test_bad_value_names_the_planner():
    with pytest.raises(PlannerParameterError, match="planner mbug: margin"):
        bugnav.run(BOX, "mbug", margin="x")


def test_typos_get_a_suggestion():
    with pytest.raises(PlannerParameterError, match=r"did you mean 'direction'"):
        REG.get("bug2").build(dirction="left")
    with pytest.raises(UnknownPlannerError, match=r"did you mean 'tangentbug'") as exc:
        bugnav.run(BOX, "tangent_bug")
    assert not str(exc.value).startswith('"')  # not a quoted KeyError


def test_bad_parameters_never_show_python_internals():
    """An unknown parameter or a word where a number belongs names the planner and the parameter, not
    ``Bug1.__init__() got an unexpected keyword argument`` or ``could not convert string to float``."""
    import pytest

    import bugnav
    from bugnav.planners.spec import PlannerParameterError

    for spec in bugnav.planners():
        with pytest.raises(PlannerParameterError) as e:
            spec.build(nosuch=1)
        assert str(e.value).startswith(f"planner {spec.name} has no parameter 'nosuch'")
        for key, default in spec.parameters().items():
            if isinstance(default, (int, float)) and not isinstance(default, bool):
                with pytest.raises(PlannerParameterError) as e:
                    spec.build(**{key: "abc"})
                assert str(e.value) == f"planner {spec.name}: {key} must be a number, got 'abc'"
    assert bugnav.planners().get("distbug").build(max_range="inf").max_range == float("inf")  # as results keep it
    with pytest.raises(PlannerParameterError) as e:
        bugnav.planners().get("distbug").build(step="abc")  # default None: the float() error, reworded
    assert str(e.value) == "planner distbug: step must be a number, got 'abc'"
    with pytest.raises(PlannerParameterError, match=r"has no parameter 'dirction' \(did you mean 'direction'\?\)"):
        bugnav.run("block", "bug2", dirction="left")


def test_parameters_are_a_fresh_copy_each_time():
    """The defaults are read from the signature once per spec; a caller changing its copy changes
    nothing for the next caller."""
    spec = REG.get("bug2")
    first = spec.parameters()
    first["direction"] = "right"
    first["extra"] = 1
    assert spec.parameters() == {"direction": "left"}
    assert spec.build().direction == "left"
