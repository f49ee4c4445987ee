"""bugnav.viz.plot: static plots of runs and comparisons."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from PIL import Image

from bugnav.errors import BugnavError
from bugnav.sim.result import Result
from bugnav.viz.animate import plan_frames
from bugnav.viz.plot import (
    LINE_FRACTION,
    LINE_MAX,
    LINE_MIN,
    MAX_OVERLAID,
    OBSTACLE_FACE,
    corridor_width,
    free_area,
    grid_shape,
    obstacle_path,
    planner_color,
    plot_run,
    plot_scene,
    plot_scene_comparison,
    run_label,
    save,
)
from bugnav.world.reachability import reachable
from bugnav.world.scene import Obstacle, Scene
from tests.strategies import scenes
from tests.viz.readable import caption_names, check_readable
from tests.viz.runs_by_hand import BLOCK, SCENE, _near, _pixel, bug1_result, bug2_result, two_hit_result


def test_plot_run_writes_png_of_requested_size(tmp_path):
    out = tmp_path / "sub" / "run.png"
    plot_run(SCENE, bug2_result(), out=out, figsize=(6.0, 4.0), dpi=50)
    assert out.stat().st_size > 2000
    with Image.open(out) as im:
        assert im.format == "PNG"
        assert im.size == (300, 200)


def test_single_run_labels_each_hit_and_leave_point_at_its_position():
    fig = plot_run(SCENE, two_hit_result())
    ax = fig.axes[0]
    labels = {t.get_text(): tuple(t.xy) for t in ax.texts if t.get_text()[:1] in "HL"}
    assert labels == {"H1": (4.0, 0.0), "H2": (5.0, 0.5), "L1": (5.0, 1.0), "L2": (6.0, 0.0)}
    assert {t.get_text() for t in ax.texts} >= {"S", "T"}


def test_the_animation_leaves_out_crowded_labels_by_distance():
    # extent of scene + path: 16 x 10 -> the animation drops labels closer than 0.03 x 16 = 0.48 to an
    # earlier one (the static plots place labels by their size on the page instead, tests below)
    hits = [(4.0, 0.0), (4.1, 0.0), (4.3, 0.1), (4.6, 0.0), (8.0, 0.0)]
    path = [(0.0, 0.0), *hits, (10.0, 0.0)]
    r = Result("mbug", SCENE.name, "reached", path, 10.0, hits, [(4.2, 0.0)], 10.0, None, 10.0, 0.0)
    from bugnav.viz.animate import _Renderer

    rend = _Renderer(SCENE, r, plan_frames(r, frames=3), (320, 240), 100, None)
    assert [t is not None for t in rend.h_text] == [True, False, False, True, True]
    assert np.array_equal(rend.frame(2), rend.frame(2))


def test_title_carries_outcome_length_and_bound():
    ax = plot_run(SCENE, bug2_result()).axes[0]
    title = ax.get_title()
    assert "reached" in title and "12.000" in title and "bound 14.000" in title and "bug2 (left)" in title
    ax = plot_run(SCENE, two_hit_result()).axes[0]
    assert "unreachable" in ax.get_title()


def test_path_and_m_line_are_drawn_with_the_run_vertices():
    r = bug2_result()
    ax = plot_run(SCENE, r).axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    mline = lines["M-line"]
    assert list(mline.get_xdata()) == [0.0, 10.0] and list(mline.get_ydata()) == [0.0, 0.0]
    assert mline.get_linestyle() == "--"
    path_line = next(ln for lab, ln in lines.items() if lab.startswith("bug2"))
    assert np.array_equal(path_line.get_xydata(), np.asarray(r.path))
    assert ax.get_aspect() == 1.0


def test_obstacle_with_hole_is_filled_only_between_shell_and_hole():
    fig = plot_run(SCENE, bug2_result(), legend=False)
    ax = fig.axes[0]
    assert _near(_pixel(fig, ax, -2.5, 0.0), OBSTACLE_FACE)  # inside the wall
    assert _near(_pixel(fig, ax, 5.0, -0.5), OBSTACLE_FACE)  # inside the block
    assert _near(_pixel(fig, ax, 1.0, 2.0), "white")  # in the room's hole: free space
    assert _near(_pixel(fig, ax, 11.0, -3.0), "white")


def test_obstacle_path_orients_rings_for_any_input_orientation():
    for shell, hole in (([(0, 0), (10, 0), (10, 10), (0, 10)], [(2, 2), (8, 2), (8, 8), (2, 8)]),
                        ([(0, 0), (0, 10), (10, 10), (10, 0)], [(2, 2), (2, 8), (8, 8), (8, 2)])):
        # Agg fills by the non-zero winding rule: the hole is empty only if it winds opposite the shell
        rings = obstacle_path(Obstacle.of(shell, [hole])).to_polygons(closed_only=True)
        assert len(rings) == 2
        areas = [0.5 * float(np.dot(r[:, 0], np.roll(r[:, 1], -1)) - np.dot(np.roll(r[:, 0], -1), r[:, 1]))
                 for r in rings]
        assert areas == [100.0, -36.0]




# --- readable pictures: labels, legend, line widths, small multiples, the view ------------------------


def _events(ax) -> list[str]:
    return sorted((t.get_text() for t in ax.texts if t.get_text()[:1] in "HL"), key=lambda s: (s[0], int(s[1:])))


def _all_events(r) -> list[str]:
    return [f"H{i}" for i in range(1, len(r.hit_points) + 1)] + [f"L{i}" for i in range(1, len(r.leave_points) + 1)]


def _crowded_run(hits, leaves, planner="mbug"):
    path = [(0.0, 0.0), *hits, (10.0, 0.0)]
    return Result(planner, SCENE.name, "reached", path, 10.0, list(hits), list(leaves), 10.0, None, 10.0, 0.0)


def test_crowded_labels_are_left_out_listed_in_the_caption_and_every_marker_stays():
    # a vehicle circling one spot: 14 hit points within 0.05 of (4, 0) - on a 8 x 6 inch figure of a
    # 16 x 10 scene that is under 2 px, so their labels would print on top of each other (H2H5H8...)
    hits = [(4.0 + 0.05 * math.cos(k), 0.05 * math.sin(k)) for k in range(14)] + [(8.0, 0.0)]
    leaves = [(4.2, 0.0), (4.21, 0.01), (6.0, -0.5)]
    r = _crowded_run(hits, leaves)
    fig = plot_run(SCENE, r)
    ax = fig.axes[0]
    check_readable(fig)
    shown = _events(ax)
    listed = caption_names(ax.get_xlabel())
    assert sorted(shown + listed) == sorted(_all_events(r))  # each label either shown or listed, once
    assert not set(shown) & set(listed)
    assert 0 < len(listed) and {"H15", "L3"} <= set(shown)  # the isolated points keep their labels
    assert "H1" in shown  # the first of a crowd is labelled, in meeting order H1, L1, H2, ...
    markers = {ln.get_label(): ln for ln in ax.get_lines() if ln.get_marker() in ("v", "^")}
    assert len(markers["_H"].get_xdata()) == 15 and len(markers["_L"].get_xdata()) == 3


def test_uncrowded_run_labels_everything_and_has_no_caption():
    fig = plot_run(SCENE, two_hit_result())
    check_readable(fig)
    assert _events(fig.axes[0]) == ["H1", "H2", "L1", "L2"] and fig.axes[0].get_xlabel() == ""


point = st.tuples(st.floats(-1.9, 11.9), st.floats(-3.9, 3.9))


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(point, min_size=1, max_size=30), st.lists(point, max_size=20), st.floats(0.0, 1.0))
@example(  # once left the caption's second line under the legend (the layout did not settle)
    hits=[(4.8095344216483, 1.4164934844189356), (6.712128806129595, 0.14927365563304962),
          (7.623263462708092, -0.28911445398685975), (10.319523544243689, -0.2355315540119518),
          (11.899999999999999, 1.9626349596440797), (6.151088488330098, 1.2851574350589696),
          (11.447857925429368, -0.6087224995896219), (6.617964035785766, 3.4427842629253163),
          (-1.710577784592978e-191, -3.6442524458395087), (1.175494351e-38, -2.9),
          (2.5040218752055954, 2.900069897842535)],
    leaves=[(11.899999999999999, 0.0), (0.0, 0.0), (10.402142334497675, 2.545810551953679), (0.0, 0.0),
            (7.160070575781777, 0.0), (11.9, 0.0), (0.0, 0.0), (0.0, 0.0), (0.0, 0.0)],
    shrink=0.7831028202111865)
@example(  # the final layout needed no caption: only the blank lines reserved earlier remained (" ")
    hits=[(0.0, 3.376040550290321)],
    leaves=[(0.0, 0.0), (5.791586039711991, 0.0), (0.0, 0.0), (10.3500495844797, 0.0),
            (-0.11319511729053211, 1.387737585346779), (10.710109235228435, 0.0), (3.9213246112878744, 0.0),
            (3.9213246112878744, 0.0), (0.0, 0.0), (0.0, 0.0)],
    shrink=0.45242582368157136)
def test_any_events_give_a_readable_plot_that_names_every_label(hits, leaves, shrink):
    # clustered or spread: pull every point toward (5, 0) by ``shrink``
    def pull(p):
        return (5.0 + (p[0] - 5.0) * (1 - shrink), p[1] * (1 - shrink))

    r = _crowded_run([pull(p) for p in hits], [pull(p) for p in leaves])
    fig = plot_run(SCENE, r, figsize=(6.0, 4.5))
    check_readable(fig)
    ax = fig.axes[0]
    assert sorted(_events(ax) + caption_names(ax.get_xlabel())) == sorted(_all_events(r))


def test_legend_of_a_single_run_is_outside_the_map_and_names_the_markers():
    fig = plot_run(SCENE, two_hit_result())
    check_readable(fig)
    (leg,) = fig.legends
    texts = [t.get_text() for t in leg.get_texts()]
    assert texts == ["alg1 (left): unreachable, L=0.000", "run ended here (T not reached)", "H_i: hit point",
                     "L_i: leave point", "M-line", "S (start)", "T (goal)"]
    assert fig.axes[0].get_legend() is None


def test_up_to_three_runs_share_one_map_first_drawn_widest():
    fig = plot_scene_comparison(SCENE, [bug2_result(), bug1_result()])
    assert len(fig.axes) == 1
    ax = fig.axes[0]
    check_readable(fig)
    (leg,) = fig.legends
    assert [t.get_text() for t in leg.get_texts()][:2] == ["bug2 (left): reached, L=12.000",
                                                          "bug1 (right): reached, L=20.000"]
    paths = [ln for ln in ax.get_lines() if ln.get_label()[:3] == "bug"]
    assert [ln.get_color() for ln in paths] == [planner_color("bug2"), planner_color("bug1")]
    w2, w1 = (ln.get_linewidth() for ln in paths)
    assert w2 == pytest.approx(2 * w1) and LINE_MIN <= w1 <= LINE_MAX
    assert not _events(ax)  # a comparison labels S and T only
    assert "2 runs" in ax.get_title() and "reached x2" in ax.get_title()


def _nine_runs():
    return [bug2_result(planner=name, direction=None) for name in
            ("bug1", "bug2", "alg1", "alg2", "bug0", "distbug", "tangentbug", "kbug", "pointbug")]


def test_more_than_three_runs_get_one_panel_each(tmp_path):
    runs = _nine_runs()
    runs[4] = two_hit_result()  # an unreached one: ends with an X, the legend says what X means
    out = tmp_path / "cmp.png"
    fig = plot_scene_comparison(SCENE, runs, out=out)
    assert out.stat().st_size > 5000
    assert len(fig.axes) == 9 and MAX_OVERLAID == 3
    check_readable(fig)
    for ax, r in zip(fig.axes, runs, strict=True):
        paths = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-"]
        assert len(paths) == 1 and paths[0].get_color() == planner_color(r.planner)
        assert np.array_equal(paths[0].get_xydata(), np.asarray(r.path))
        assert ax.get_title().startswith(run_label(r))
        assert LINE_MIN <= paths[0].get_linewidth() <= LINE_MAX
        assert ax.get_xlim() == fig.axes[0].get_xlim() and ax.get_ylim() == fig.axes[0].get_ylim()
    assert "9 runs" in fig._suptitle.get_text()
    (leg,) = fig.legends
    assert "run ended here (T not reached)" in [t.get_text() for t in leg.get_texts()]
    for ax in fig.axes:  # panels big enough to read: at least 2.5 inches wide on the page
        assert ax.bbox.width >= 2.5 * fig.dpi
    with Image.open(out) as im:
        assert im.size == (round(fig.get_figwidth() * fig.dpi), round(fig.get_figheight() * fig.dpi))


def test_grid_shape_has_no_empty_row_and_is_about_square():
    assert grid_shape(9, 1.0) == (3, 3)
    assert grid_shape(4, 1.0) == (2, 2)
    assert grid_shape(9, 1.4) == (3, 3)  # bug2_worst's tall panels: 3 x 3, not 3 x 4 with 3 empty
    assert grid_shape(2, 0.5) == (2, 1)  # wide panels stack
    for n in range(1, 20):
        for aspect in (0.35, 0.7, 1.0, 1.6, 2.5):
            rows, cols = grid_shape(n, aspect)
            assert rows * cols >= n and (rows - 1) * cols < n


def _scaled(scene, k, dx, dy):
    def f(p):
        return (p[0] * k + dx, p[1] * k + dy)

    return scene.replace(start=f(scene.start), goal=f(scene.goal),
                         obstacles=[Obstacle.of([f(p) for p in o.shell], [[f(p) for p in h] for h in o.holes])
                                    for o in scene.obstacles]), f


def test_the_view_is_the_free_area_not_the_frame_around_it():
    # an imported map's shape: a 20 m square frame around a small free hexagon with one block in it
    hexagon = [(2 * math.cos(k * math.pi / 3), 2 * math.sin(k * math.pi / 3)) for k in range(6)]
    frame = Obstacle.of([(-10, -10), (10, -10), (10, 10), (-10, 10)], [hexagon])
    sc = Scene((-1.5, 0.0), (1.5, 0.0), [frame, [(-0.2, -0.2), (0.2, -0.2), (0.2, 0.2), (-0.2, 0.2)]], name="hex")
    fa = free_area(sc)
    assert fa.bounds == pytest.approx((-2.0, 2.0, -math.sqrt(3), math.sqrt(3)))
    assert fa.reachable
    path = [(-1.5, 0.0), (-0.2, 0.0), (-0.2, 0.2), (0.2, 0.2), (0.2, 0.0), (1.5, 0.0)]
    run = Result("bug2", "hex", "reached", path, 3.4, [(-0.2, 0.0)], [(0.2, 0.0)], 3.0, None, 3.0, 0.0)
    for fig in (plot_scene(sc), plot_run(sc, run)):
        ax = fig.axes[0]
        x0, x1 = ax.get_xlim()
        y0, y1 = ax.get_ylim()
        assert -2.5 < x0 < -2.0 and 2.0 < x1 < 2.5  # the hexagon, padded, not the 20 m square
        assert -2.3 < y0 <= -math.sqrt(3) and math.sqrt(3) <= y1 < 2.3
        check_readable(fig)
    # S and T in separate components: the view covers both (and not the frame's outside)
    walled = sc.replace(goal=(12.0, 0.0))  # T outside the frame
    b = free_area(walled).bounds
    assert not free_area(walled).reachable and b == pytest.approx((-10.0, 12.0, -10.0, 10.0))
    # a scene without a frame: the view is the box around everything
    assert free_area(Scene((0, 0), (10, 0), [BLOCK])).bounds == (0.0, 10.0, -1.0, 1.0)


def test_line_width_follows_the_corridor_and_a_scaled_shifted_copy_looks_the_same():
    from bugnav.scenes.library import load_builtin

    maze = load_builtin("maze")
    assert corridor_width(maze) == pytest.approx(2.0, rel=0.05)  # the maze's corridors are 2 wide
    path = [maze.start, (3.0, 5.0), (7.0, 5.0), (7.0, 9.0), maze.goal]
    r = Result("bug1", "maze", "reached", path, 30.0, [], [], maze.D, None, maze.D, 0.0)
    widths = []
    for k, dx, dy in ((1.0, 0.0, 0.0), (1e-3, 5.0, -7.0), (250.0, -1e4, 3e4)):
        sc, f = _scaled(maze, k, dx, dy)
        rk = Result("bug1", "maze", "reached", [f(p) for p in path], 30.0 * k, [], [], sc.D, None, sc.D, 0.0)
        fig = plot_run(sc, rk, figsize=(4.0, 3.0))  # small: the width is set by the corridor, not clamped
        ax = fig.axes[0]
        line = next(ln for ln in ax.get_lines() if ln.get_label().startswith("bug1"))
        px_per_unit = ax.bbox.width / (ax.get_xlim()[1] - ax.get_xlim()[0])
        corridor_pt = 2.0 * k * px_per_unit * 72 / fig.dpi
        assert LINE_MIN < line.get_linewidth() < LINE_MAX
        assert line.get_linewidth() == pytest.approx(LINE_FRACTION * corridor_pt, rel=0.05)
        widths.append(line.get_linewidth())
    assert widths == pytest.approx([widths[0]] * 3, rel=0.03)
    assert r.path == path


@pytest.mark.parametrize("name", ["maze", "bug2_worst"])
def test_demo_pictures_of_complex_scenes_are_readable(name, tmp_path):
    """Every point planner on the scenes the demo drew unreadably: one thin path per panel, S and T labelled
    in each, the legend under the panels; a path is at most 15 % of a corridor wide on the page."""
    import bugnav
    from bugnav.scenes.library import load_builtin

    sc = load_builtin(name)
    specs = [s for s in bugnav.planners() if s.robot == "point"]
    results = [bugnav.run(sc, s.name) for s in specs]
    fig = plot_scene_comparison(sc, results, out=tmp_path / f"{name}.png")
    assert len(fig.axes) == len(specs) > MAX_OVERLAID
    check_readable(fig)
    corridor = corridor_width(sc)
    for ax in fig.axes:
        (path,) = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-"]
        px_per_unit = ax.bbox.width / (ax.get_xlim()[1] - ax.get_xlim()[0])
        width_px = path.get_linewidth() * fig.dpi / 72
        assert width_px <= 0.15 * corridor * px_per_unit
        assert path.get_linewidth() <= LINE_MAX


def _imported(kind: str):
    from tests.real_data import map_files, ros_file

    if kind == "ros":
        from bugnav.io.rosmap import ros_scene

        return ros_scene(ros_file("tb3_sandbox.yaml"), (-2.0, -0.5), (1.5, 0.5))
    from bugnav.io.movingai import load_movingai

    m, s = map_files("arena")
    return load_movingai(m, s, limit=5)[3]


@pytest.mark.parametrize("kind", ["ros", "movingai"])
def test_imported_maps_single_runs_keep_the_legend_off_the_map_and_s_and_t_labelled(kind):
    import bugnav

    sc = _imported(kind)
    for planner in ("bug1", "tangentbug"):
        fig = plot_run(sc, bugnav.run(sc, planner))
        check_readable(fig)
        (leg,) = fig.legends
        s_px = fig.axes[0].transData.transform(sc.start)
        assert not leg.get_window_extent().contains(*s_px)  # the legend is not on S (tb3_sandbox)
    if kind == "ros":  # the 20 m map around a ~5.5 m free hexagon: the view is the hexagon
        x0, x1 = fig.axes[0].get_xlim()
        assert x1 - x0 < 7.0


def test_plot_scene_draws_the_scene_alone():
    from bugnav.scenes.library import load_builtin

    sc = load_builtin("start_enclosed")
    fig = plot_scene(sc)
    ax = fig.axes[0]
    check_readable(fig)
    assert [ln.get_label() for ln in ax.get_lines()] == ["M-line", "S (start)", "T (goal)"]
    n_vertices = sum(len(r) for o in sc.obstacles for r in o.rings)
    assert ax.get_title() == (f"start_enclosed: {len(sc.obstacles)} obstacle(s), {n_vertices} vertices, "
                              f"|ST| = {sc.D:.3f}, T not reachable")
    (patch,) = ax.patches  # every obstacle in one compound patch, each ring a closed polygon
    assert len(patch.get_path().to_polygons(closed_only=True)) == sum(len(o.rings) for o in sc.obstacles)


def test_save_names_a_file_in_the_way_of_the_folder(tmp_path):
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    fig = plot_scene(SCENE)
    with pytest.raises(BugnavError, match=r"afile/sub/x.png: cannot write there: .*afile is a file, not a folder"):
        save(fig, blocker / "sub" / "x.png")
    assert save(fig, tmp_path / "new" / "x.png") == str(tmp_path / "new" / "x.png")


def _square(c, h):
    return [(c[0] - h, c[1] - h), (c[0] + h, c[1] - h), (c[0] + h, c[1] + h), (c[0] - h, c[1] + h)]


def test_free_area_of_nested_rings_by_hand():
    # frame: shell 20 x 20, hole 16 x 16 (area 256, perimeter 64); in it A: shell 10 x 10, hole 6 x 6
    # (area 36, perimeter 24); in A's hole B: 2 x 2. S in the frame's hole, T in A's hole -> unreachable.
    frame = Obstacle.of(_square((0, 0), 10), [_square((0, 0), 8)])
    a = Obstacle.of(_square((0, 0), 5), [_square((0, 0), 3)])
    b = Obstacle.of(_square((0, 0), 1))
    sc = Scene((-6.5, 0.0), (2.0, 0.0), [frame, a, b])
    fa = free_area(sc)
    assert not fa.reachable
    assert fa.bounds == (-8.0, 8.0, -8.0, 8.0)
    area = (256 - 100) + (36 - 4)  # B is inside A's shell: subtracted once, from A's hole only
    perimeter = (64 + 40) + (24 + 8)
    assert fa.corridor == pytest.approx(2 * area / perimeter)
    # T next to S: one component; its area counts once
    near = free_area(sc.replace(goal=(6.5, 0.0)))
    assert near.reachable and near.corridor == pytest.approx(2 * (256 - 100) / (64 + 40))
    # T in A's hole, S outside the frame: the outside is cut to the box round every vertex and S, T
    out = free_area(sc.replace(start=(-12.0, 0.0)))
    assert not out.reachable and out.bounds == (-12.0, 10.0, -10.0, 10.0)


def _oracle(scene):
    """Reachability and the S/T components' bounds from shapely's overlay (the ground truth's way)."""
    import shapely
    from shapely.geometry import Point

    from bugnav.world.shapes import free_space

    free = free_space(scene)
    comps = list(getattr(free, "geoms", [free]))
    cs = next(c for c in comps if c.covers(Point(scene.start)))
    ct = next(c for c in comps if c.covers(Point(scene.goal)))
    pts = np.asarray(scene.points())
    box = shapely.box(*pts.min(axis=0), *pts.max(axis=0))
    x0, y0, x1, y1 = shapely.union_all([cs, ct]).intersection(box).bounds
    return cs.equals(ct), (x0, x1, y0, y1)


@settings(max_examples=60, deadline=None)
@given(scenes(enclose_probability=0.6))
def test_free_area_agrees_with_the_shapely_overlay(scene):
    reach, bounds = _oracle(scene)
    fa = free_area(scene)
    assert fa.reachable == reach == reachable(scene)
    assert fa.bounds == pytest.approx(bounds, abs=1e-9)
    assert fa.corridor > 0


def test_drawing_into_a_callers_axes_keeps_the_legend_under_it():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 7), dpi=100)  # no canvas, no layout engine: the caller's figure
    ax = fig.add_subplot(1, 1, 1)
    assert plot_run(SCENE, two_hit_result(), ax=ax) is fig
    assert ax.get_legend() is not None and not fig.legends
    check_readable(fig)
    assert _events(ax) == ["H1", "H2", "L1", "L2"]
