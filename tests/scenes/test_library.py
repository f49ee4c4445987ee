"""bugnav.scenes.library: the built-in scene library: every scene valid, documented, and its meta.reachable true
to geometry; the M-Bug paper's five environments."""

from __future__ import annotations

from importlib import resources

import pytest
import shapely
from shapely.geometry import LineString, Point, Polygon, box
from shapely.ops import unary_union

import bugnav
from bugnav.errors import SceneError
from bugnav.io.scene_file import load_scene, save_scene
from bugnav.scenes.library import builtin_names, builtin_scenes, load_builtin, resolve_scene
from bugnav.world.scene import Scene
from bugnav.world.validate import validate_scene
from tests.hand_scenes import ENVS

REQUIRED = ["block", "u_trap", "spiral", "comb", "maze", "room", "cluttered", "bug2_worst", "goal_enclosed",
            "start_enclosed", "empty", "two_blocks", "m_line_vertex", "concave_pocket", "circles"]


def polygons(sc: Scene) -> list[Polygon]:
    return [Polygon(o.shell, o.holes) for o in sc.obstacles]


def free_space_connects(sc: Scene) -> bool:
    """Independent ground truth: S and T in one connected component of (big box minus obstacles)."""
    xs = [p[0] for p in sc.points()]
    ys = [p[1] for p in sc.points()]
    big = box(min(xs) - 5, min(ys) - 5, max(xs) + 5, max(ys) + 5)
    free = big.difference(unary_union(polygons(sc)))
    parts = list(getattr(free, "geoms", [free]))
    with_s = [c for c in parts if c.contains(Point(sc.start))]
    assert len(with_s) == 1  # S is strictly in free space
    return with_s[0].contains(Point(sc.goal))


def m_line(sc: Scene) -> LineString:
    return LineString([sc.start, sc.goal])


def first_contact(sc: Scene, poly: Polygon) -> Point:
    """The point of the obstacle closest to S along the M-line (where a robot on it first touches)."""
    inter = m_line(sc).intersection(poly)
    s = Point(sc.start)
    return min((Point(c) for c in shapely.get_coordinates(inter)), key=s.distance)


@pytest.fixture(scope="module")
def scenes() -> dict[str, Scene]:
    return {sc.name: sc for sc in builtin_scenes()}


def test_names_sorted_and_required_present(scenes):
    names = builtin_names()
    assert names == sorted(names)
    assert len(names) >= 14
    assert set(REQUIRED) <= set(names)
    assert list(scenes) == names  # builtin_scenes in builtin_names order, each named after its file


def test_every_scene_valid_documented_and_modest(scenes):
    for name, sc in scenes.items():
        validate_scene(sc, source=name)
        assert isinstance(sc.meta.get("description"), str) and len(sc.meta["description"]) > 20, name
        assert isinstance(sc.meta.get("reachable"), bool), name
        for x, y in sc.points():
            assert -20 <= x <= 40 and -20 <= y <= 40, (name, x, y)


def test_meta_reachable_agrees_with_free_space_components(scenes):
    for name, sc in scenes.items():
        assert free_space_connects(sc) is sc.meta["reachable"], name


def test_meta_reachable_agrees_with_bugnav_reachable(scenes):
    for name, sc in scenes.items():
        assert bugnav.reachable(sc) is sc.meta["reachable"], name


def test_reachable_false_only_for_the_enclosed_ones(scenes):
    assert {n for n, sc in scenes.items() if not sc.meta["reachable"]} == {"goal_enclosed", "start_enclosed"}


def test_files_parse_from_package_resources():
    folder = resources.files("bugnav.scenes").joinpath("library")
    files = sorted(f.name for f in folder.iterdir() if f.name.endswith(".yaml"))
    assert files == [n + ".yaml" for n in builtin_names()]


def test_block_is_one_convex_block_across_the_m_line(scenes):
    sc = scenes["block"]
    (p,) = polygons(sc)
    assert p.convex_hull.area == pytest.approx(p.area, rel=1e-12)
    assert m_line(sc).crosses(p)


def test_u_trap_m_line_enters_the_u(scenes):
    sc = scenes["u_trap"]
    (p,) = polygons(sc)
    assert p.convex_hull.area > 1.5 * p.area  # really a U
    h = first_contact(sc, p)
    assert p.convex_hull.contains(h) and not p.convex_hull.exterior.intersects(h)  # first hit inside the U
    assert sc.goal[0] > p.bounds[2]  # T beyond the U's bottom


def test_comb_m_line_runs_between_teeth(scenes):
    sc = scenes["comb"]
    (p,) = polygons(sc)
    h = first_contact(sc, p)
    assert p.convex_hull.contains(h) and not p.convex_hull.exterior.intersects(h)
    assert len(p.exterior.coords) - 1 >= 20  # many teeth


def test_spiral_encloses_t_in_its_turns(scenes):
    sc = scenes["spiral"]
    (p,) = polygons(sc)
    assert p.convex_hull.contains(Point(sc.goal)) and not p.convex_hull.contains(Point(sc.start))
    assert sc.meta["reachable"]


def test_bug2_worst_m_line_crosses_one_obstacle_many_times(scenes):
    sc = scenes["bug2_worst"]
    (p,) = polygons(sc)
    inside = m_line(sc).intersection(p)
    assert len(getattr(inside, "geoms", [inside])) >= 6  # n_i / 2 pieces of the M-line inside the obstacle
    assert p.convex_hull.contains(Point(sc.start))  # S at the centre of the spiral


def test_bug2_worst_bug2_much_longer_than_bug1(scenes):
    sc = scenes["bug2_worst"]
    bug1 = bugnav.run(sc, planner="bug1", direction="left")
    bug2 = bugnav.run(sc, planner="bug2", direction="left")
    assert bug1.outcome == bug2.outcome == "reached"
    assert bug2.path_length > 2.0 * bug1.path_length


def test_room_walls_enclose_s_and_t_with_furniture_inside(scenes):
    sc = scenes["room"]
    rooms = [(i, Polygon(h)) for i, o in enumerate(sc.obstacles) for h in o.holes]
    (i, hole), = [(i, h) for i, h in rooms if h.contains(Point(sc.start)) and h.contains(Point(sc.goal))]
    furniture = [p for j, p in enumerate(polygons(sc)) if j != i and hole.contains(p)]
    assert len(furniture) >= 2
    assert m_line(sc).intersects(unary_union(furniture))


def test_maze_is_walled_with_reachable_goal(scenes):
    sc = scenes["maze"]
    assert any(Polygon(h).contains(Point(sc.start)) and Polygon(h).contains(Point(sc.goal))
               for o in sc.obstacles for h in o.holes)
    assert sum(len(r) for o in sc.obstacles for r in o.rings) >= 40


def test_cluttered_has_many_small_obstacles(scenes):
    sc = scenes["cluttered"]
    assert len(sc.obstacles) >= 20
    assert all(p.area < 10 for p in polygons(sc))
    assert m_line(sc).intersects(unary_union(polygons(sc)))


@pytest.mark.parametrize("name, inside, outside", [("goal_enclosed", "goal", "start"),
                                                   ("start_enclosed", "start", "goal")])
def test_enclosed_point_lies_in_a_hole(scenes, name, inside, outside):
    sc = scenes[name]
    holes = [Polygon(h) for o in sc.obstacles for h in o.holes]
    enclosing = [h for h in holes if h.contains(Point(getattr(sc, inside)))]
    assert enclosing and not any(h.contains(Point(getattr(sc, outside))) for h in enclosing)


def test_m_line_vertex_degeneracies(scenes):
    sc = scenes["m_line_vertex"]
    line = m_line(sc)
    (sx, sy), (tx, ty) = sc.start, sc.goal

    def on_line(p):
        return (tx - sx) * (p[1] - sy) - (ty - sy) * (p[0] - sx) == 0 and min(sx, tx) <= p[0] <= max(sx, tx)

    vertices_on = [p for o in sc.obstacles for p in o.shell if on_line(p)]
    edges_on = [(a, b) for o in sc.obstacles for a, b in zip(o.shell, o.shell[1:] + o.shell[:1], strict=True)
                if on_line(a) and on_line(b)]
    assert len(vertices_on) >= 4 and len(edges_on) >= 1
    grazed = [p for p in polygons(sc) if line.touches(p)]  # meets the boundary, never the interior
    assert len(grazed) >= 2  # the square along its edge and the triangle at its apex


def test_circles_use_the_circle_syntax(scenes):
    text = resources.files("bugnav.scenes").joinpath("library", "circles.yaml").read_text()
    assert text.count("circle:") == len(scenes["circles"].obstacles) >= 4
    assert all(len(o.shell) == 32 for o in scenes["circles"].obstacles)


def test_empty_and_two_blocks(scenes):
    assert scenes["empty"].obstacles == ()
    tb = scenes["two_blocks"]
    assert len(tb.obstacles) == 2 and all(m_line(tb).crosses(p) for p in polygons(tb))


def test_concave_pocket_is_non_convex_across_the_m_line(scenes):
    sc = scenes["concave_pocket"]
    (p,) = polygons(sc)
    assert p.convex_hull.area > 1.2 * p.area and m_line(sc).crosses(p)


def test_load_builtin_unknown_names_the_known_ones():
    with pytest.raises(SceneError) as ei:
        load_builtin("nope")
    msg = str(ei.value)
    assert msg.startswith("nope: no such built-in scene") and "u_trap" in msg and "maze" in msg


def test_resolve_scene_file_then_builtin_then_error(tmp_path, monkeypatch):
    assert resolve_scene("u_trap") == load_builtin("u_trap")
    other = Scene((0, 0), (1, 1), name="mine")
    p = tmp_path / "x.yaml"
    save_scene(other, p)
    assert resolve_scene(p) == other and resolve_scene(str(p)) == other
    assert resolve_scene(other) is other
    # a file named like a built-in wins over the built-in
    monkeypatch.chdir(tmp_path)
    save_scene(other, tmp_path / "block.yaml")
    (tmp_path / "block.yaml").rename(tmp_path / "block")
    assert resolve_scene("block").name == "mine"
    (tmp_path / "u_trap").mkdir()  # a directory does not shadow the built-in
    assert resolve_scene("u_trap").name == "u_trap"
    with pytest.raises(SceneError, match=r"^missing\.yaml: no such scene file and no built-in scene"):
        resolve_scene("missing.yaml")
    (tmp_path / "d.yaml").mkdir()
    with pytest.raises(SceneError, match=r"^d\.yaml: is a directory, not a scene file$"):
        resolve_scene("d.yaml")


def test_a_missing_scene_file_names_the_close_one_beside_it(tmp_path, monkeypatch):
    """`my_scene.yml` for `my_scene.yaml` (a newcomer's typo) names the file that is there; a name
    close to nothing keeps the built-in list; a folder that cannot be listed is no hint."""
    (tmp_path / "my_scene.yaml").write_text("start: [0, 0]\ngoal: [1, 0]\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "maze-s1-000.yaml").write_text("start: [0, 0]\ngoal: [1, 0]\n")
    monkeypatch.chdir(tmp_path)
    for typo, near in (("my_scene.yml", "my_scene.yaml"), ("my_scen.yaml", "my_scene.yaml"),
                       ("sub/maze-s1-00.yaml", "sub/maze-s1-000.yaml"),
                       (str(tmp_path / "my_scene.yam"), str(tmp_path / "my_scene.yaml"))):
        with pytest.raises(SceneError) as e:
            resolve_scene(typo)
        assert str(e.value) == f"{typo}: no such scene file (did you mean '{near}'?)"
    for far in ("other.yaml", "nowhere/my_scene.yml", "spirl"):
        with pytest.raises(SceneError, match="no such scene file and no built-in scene of that name"):
            resolve_scene(far)


def test_builtin_files_load_through_load_scene_too():
    folder = resources.files("bugnav.scenes").joinpath("library")
    with resources.as_file(folder.joinpath("block.yaml")) as path:
        assert load_scene(path) == load_builtin("block")


@pytest.mark.parametrize("env", ENVS + ["mbug_env1_walls"])
def test_environment_is_a_navigable_10_by_10_world(env):
    from bugnav.scenes.library import load_builtin

    sc = load_builtin(env)
    assert sc.start == (1.0, 1.0) and sc.goal == (9.0, 9.0)
    assert sc.meta["reachable"] is True and sc.meta["description"]
    border = sc.obstacles[0]
    assert Polygon(border.shell).contains(Polygon([(0, 0), (10, 0), (10, 10), (0, 10)]))
    free = Polygon(border.holes[0])
    assert free.bounds == (0.0, 0.0, 10.0, 10.0)
    others = [Polygon(o.shell, o.holes) for o in sc.obstacles[1:]]
    for o in others:
        free = free.difference(o)
    # the disk (r = 0.25) with a margin fits everywhere it must: shrinking the free space by 0.3
    # leaves S and T connected
    core = free.buffer(-0.3)
    parts = list(core.geoms) if hasattr(core, "geoms") else [core]
    part_s = [p for p in parts if p.contains(Point(sc.start))]
    assert part_s and part_s[0].contains(Point(sc.goal))
    gaps = sorted(a.distance(b) for i, a in enumerate(others) for b in others[i + 1:])
    gaps += [o.distance(Polygon(border.holes[0]).exterior) for o in others]
    if env == "mbug_env3":
        assert gaps[0] == pytest.approx(0.4, abs=1e-3) and gaps[1] >= 1.0  # the one deliberately narrow gap
    else:
        assert not gaps or gaps[0] >= 1.0
    assert bugnav.reachable(sc)


def test_environment_1_channels_are_formed_by_free_standing_obstacles():
    """mbug_env1: no obstacle touches the room's walls or another obstacle; the free space between them
    has long and narrow channels - in each row of blocks one 1.2 m wide and 2 m long, and 1 m wide ones at
    the rows' ends - and the M-line runs through both rows' blocks and channels. mbug_env1_walls (the
    first version) is the room alone, its walls notches of the outline."""
    from bugnav.scenes.library import load_builtin

    sc = load_builtin("mbug_env1")
    room = Polygon(sc.obstacles[0].holes[0])
    blocks = [Polygon(o.shell) for o in sc.obstacles[1:]]
    assert len(blocks) == 4
    for i, b in enumerate(blocks):
        assert room.contains(b) and b.distance(room.exterior) >= 1.0 - 1e-12
        assert all(b.distance(o) >= 1.0 - 1e-12 for o in blocks[i + 1:])
    rows = {}
    for b in blocks:
        rows.setdefault(b.bounds[1::2], []).append(b)
    assert sorted(rows) == [(2.5, 4.5), (5.5, 7.5)]  # two rows 2 m deep
    for row in rows.values():
        left, right = sorted(row, key=lambda b: b.bounds[0])
        assert right.bounds[0] - left.bounds[2] == pytest.approx(1.2)  # the channel between the blocks
        assert left.bounds[0] == pytest.approx(1.0) and right.bounds[2] == pytest.approx(9.0)
    line = LineString([sc.start, sc.goal])
    assert all(line.crosses(b) for b in blocks)
    walls = load_builtin("mbug_env1_walls")
    assert len(walls.obstacles) == 1 and len(walls.obstacles[0].holes[0]) == 20
