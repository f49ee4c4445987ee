"""bugnav.io.scene_file: scene files: round trip, every invalid input of the issue's list, safe YAML, atomic save."""

from __future__ import annotations

import math
import os
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bugnav.errors import BugnavError, SceneError
from bugnav.io import scene_file
from bugnav.io.scene_file import load_scene, parse_scene_text, save_scene, scene_from_data
from bugnav.scenes.library import builtin_scenes
from bugnav.world.scene import CIRCLE_VERTICES, Obstacle, Scene
from tests.io.scene_files import GOOD, HEAD, write
from tests.strategies import random_scene

ISSUE_EXAMPLE = """\
name: square
start: [0, 0]
goal: [10, 0]
obstacles:
  - [[4, -1], [6, -1], [6, 1], [4, 1]]                  # a polygon, vertices in either orientation
  - {shell: [[-20, -20], [30, -20], [30, 20], [-20, 20]],
     holes: [[[-10, -10], [20, -10], [20, 10], [-10, 10]]]}   # walls around the robot
  - {circle: {center: [3, 4], radius: 1.5}}
"""


def error_of(path: Path) -> str:
    with pytest.raises(SceneError) as ei:
        load_scene(path)
    msg = str(ei.value)
    assert "\n" not in msg, msg
    assert msg.startswith(f"{path}: "), msg
    return msg


def test_issue_example_loads_with_every_obstacle_kind(tmp_path):
    sc = load_scene(write(tmp_path, "square.yaml", ISSUE_EXAMPLE))
    assert sc.name == "square" and sc.start == (0.0, 0.0) and sc.goal == (10.0, 0.0)
    assert sc.obstacles[0] == Obstacle(((4.0, -1.0), (6.0, -1.0), (6.0, 1.0), (4.0, 1.0)))
    room = sc.obstacles[1]
    assert room.shell == ((-20.0, -20.0), (30.0, -20.0), (30.0, 20.0), (-20.0, 20.0))
    assert room.holes == (((-10.0, -10.0), (20.0, -10.0), (20.0, 10.0), (-10.0, 10.0)),)
    circle = sc.obstacles[2]
    assert len(circle.shell) == CIRCLE_VERTICES == 32 and not circle.holes
    assert circle.shell[0] == pytest.approx((4.5, 4.0), abs=1e-15)  # first vertex at angle 0
    for x, y in circle.shell:  # inscribed: every vertex on the circle
        assert math.hypot(x - 3, y - 4) == pytest.approx(1.5, abs=1e-12)


def test_name_defaults_to_file_stem_and_closing_repeat_is_dropped(tmp_path):
    text = HEAD + "obstacles:\n  - [[4, -1], [6, -1], [6, 1], [4, 1], [4, -1]]\n"
    sc = load_scene(write(tmp_path, "my_scene.yml", text))
    assert sc.name == "my_scene"
    assert sc.obstacles[0].shell == ((4.0, -1.0), (6.0, -1.0), (6.0, 1.0), (4.0, 1.0))


def test_json_and_tuples_and_meta(tmp_path):
    p = write(tmp_path, "s.json",
              '{"start": [0, 0], "goal": [10, 0], "obstacles": [[[4, -1], [6, -1], [5, 1]]], '
              '"meta": {"reachable": true, "description": "x", "anything": [1, {"a": 2}]}}')
    sc = load_scene(p)
    assert sc.meta == {"reachable": True, "description": "x", "anything": [1, {"a": 2}]}
    # Python users may pass tuples where the files have lists
    sc2 = scene_from_data({"start": (0, 0), "goal": (10, 0), "obstacles": [((4, -1), (6, -1), (5, 1))]})
    assert sc2.obstacles == sc.obstacles


def test_yaml_exponent_numbers_without_a_dot_are_numbers(tmp_path):
    # PyYAML (YAML 1.1) alone would read 1e1 as the string '1e1'; scene files read numbers as JSON does
    sc = load_scene(write(tmp_path, "e.yaml", "start: [0, -2.5E-1]\ngoal: [1e1, 0]\n"
                                             "obstacles:\n  - {circle: {center: [5e0, 3], radius: 1e0}}\n"))
    assert sc.start == (0.0, -0.25) and sc.goal == (10.0, 0.0)
    assert sc.obstacles[0].shell[0] == (6.0, 3.0)
    assert "expected a number, got a string ('1e1')" in error_of(write(tmp_path, "q.yaml",
                                                                       "start: ['1e1', 0]\ngoal: [1, 1]\n"))


def test_unknown_extension_is_sniffed(tmp_path):
    assert load_scene(write(tmp_path, "a.scene", HEAD)).goal == (10.0, 0.0)
    assert load_scene(write(tmp_path, "b.txt", '{"start": [0, 0], "goal": [3, 4]}')).D == 5.0


def test_obstacle_inside_another_obstacles_hole_is_allowed(tmp_path):
    text = obs("{shell: [[-5, -5], [15, -5], [15, 5], [-5, 5]], "
               "holes: [[[-4, -4], [14, -4], [14, 4], [-4, 4]]]}",
               "[[4, -1], [6, -1], [6, 1], [4, 1]]")
    sc = load_scene(write(tmp_path, "room.yaml", text))
    assert len(sc.obstacles) == 2


@pytest.mark.parametrize("suffix", [".yaml", ".yml", ".json"])
def test_round_trip_of_every_builtin(tmp_path, suffix):
    for sc in builtin_scenes():
        p = tmp_path / f"{sc.name}{suffix}"
        save_scene(sc, p)
        back = load_scene(p)
        assert back == sc, sc.name  # exact: floats are written with repr
        assert back.meta == sc.meta


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), enclose=st.sampled_from([None, "start", "goal"]),
       suffix=st.sampled_from([".yaml", ".json"]))
def test_round_trip_random_scenes(tmp_path_factory, seed, enclose, suffix):
    sc = random_scene(seed, enclose=enclose)
    p = tmp_path_factory.mktemp("rt") / f"s{suffix}"
    save_scene(sc, p)
    assert load_scene(p) == sc


def test_saved_yaml_is_readable_flow_style(tmp_path):
    p = tmp_path / "s.yaml"
    save_scene(Scene((0, 0), (10, 0), [[(4, -1), (6, -1), (5, 1)]], name="t"), p)
    text = p.read_text()
    assert "- [[4.0, -1.0], [6.0, -1.0], [5.0, 1.0]]" in text
    assert "start: [0.0, 0.0]" in text


SQ = "[[4, 4], [6, 4], [6, 6], [4, 6]]"  # the square [4, 6]^2


FRAME = "[[2, 2], [9, 2], [9, 9], [2, 9]]"  # the square [2, 9]^2


def obs(*items: str, head: str = HEAD) -> str:
    """A YAML scene with these obstacle items (one per line)."""
    return head + "obstacles:\n" + "".join(f"  - {i}\n" for i in items)


def holed(*holes: str) -> str:
    return "{shell: " + FRAME + ", holes: [" + ", ".join(holes) + "]}"


INVALID = [
    # (case id, file name, content, substrings the message must contain after "<file>: ")
    ("yaml syntax", "s.yaml", "start: [0, 0\ngoal: [1, 1]\n", ["not valid YAML", "line 2"]),
    ("yaml tab", "s.yaml", "start:\n\t- 0\n", ["not valid YAML", "line 2"]),
    ("json syntax", "s.json", '{"start": [0, 0], ', ["not valid JSON", "line 1", "column"]),
    ("json trailing comma", "s.json", '{"start": [0, 0], "goal": [1, 1],}', ["not valid JSON"]),
    ("unknown key", "s.yaml", HEAD + "obstacle: []\n", ["unknown key 'obstacle' (did you mean 'obstacles'?)"]),
    ("unknown key, no close one", "s.yaml", HEAD + "colour: red\n",
     ["unknown key 'colour' (allowed: name, start, goal, obstacles, meta)"]),
    ("unknown key in polygon", "s.yaml", obs("{shell: [[4, -1], [6, -1], [5, 1]], hole: []}"),
     ["obstacle 0", "unknown key 'hole' (did you mean 'holes'?)"]),
    # a misspelt required key is named as the cause, not as its consequence ("missing key 'center'")
    ("misspelt circle key", "s.yaml", obs("{circle: {centre: [5, 5], radius: 1}}"),
     ["obstacle 0: circle: unknown key 'centre' (did you mean 'center'?)", "!missing", "!more problem"]),
    ("misspelt shell", "s.yaml", obs("{shel: [[4, -1], [6, -1], [5, 1]]}"),
     ["obstacle 0: unknown key 'shel' (did you mean 'shell'?)", "!missing", "!more problem"]),
    ("misspelt start", "s.yaml", "strat: [0, 0]\ngoal: [1, 1]\n",
     ["unknown key 'strat' (did you mean 'start'?)", "!missing", "!more problem"]),
    ("unknown key in circle", "s.yaml", obs("{circle: {center: [5, 5], radius: 1, n: 8}}"),
     ["obstacle 0: circle", "unknown key 'n'"]),
    ("missing goal", "s.yaml", "start: [0, 0]\n", ["missing key 'goal'"]),
    ("missing shell", "s.yaml", obs("{holes: []}"), ["obstacle 0", "missing key 'shell'"]),
    ("missing radius", "s.yaml", obs("{circle: {center: [5, 5]}}"),
     ["obstacle 0: circle", "missing key 'radius'"]),
    ("two vertices", "s.yaml", obs("[[4, 4], [5, 5]]"),
     ["obstacle 0", "fewer than 3 distinct vertices (got 2)"]),
    ("three with a repeat", "s.yaml", obs(SQ, "[[4, 8], [5, 9], [4, 8]]"),
     ["obstacle 1", "fewer than 3 distinct vertices"]),
    ("empty ring", "s.yaml", obs("[]"), ["obstacle 0", "fewer than 3 distinct vertices (got 0)"]),
    ("nan vertex", "s.yaml", obs("[[4, 4], [6, 4], [.nan, 6]]"), ["obstacle 0: vertex 2: x", "non-finite"]),
    ("inf start", "s.yaml", "start: [0, .inf]\ngoal: [1, 1]\n", ["start: y", "non-finite"]),
    ("json NaN", "s.json", '{"start": [0, 0], "goal": [NaN, 1]}', ["goal: x", "non-finite"]),
    ("inf radius", "s.yaml", obs("{circle: {center: [5, 5], radius: .inf}}"),
     ["obstacle 0: circle: radius", "non-finite"]),
    ("bowtie", "s.yaml", obs(SQ, "[[4, 8], [6, 10], [6, 8], [4, 10]]"),
     ["obstacle 1", "self-intersecting", "(5, 9)"]),
    ("hole self-intersecting", "s.yaml", obs(holed("[[3, 3], [8, 8], [8, 3], [3, 8]]")),
     ["obstacle 0: hole 0", "self-intersecting"]),
    ("pinched ring", "s.yaml", obs("[[2, 2], [6, 2], [4, 4], [6, 6], [2, 6], [4, 4]]"),
     ["obstacle 0", "self-intersecting"]),
    ("spike", "s.yaml", obs("[[2, 2], [6, 2], [8, 2], [6, 2.0000000000001], [6, 6], [2, 6]]"),
     ["obstacle 0", "self-intersecting", "doubles back", "vertex 2"]),
    ("collinear", "s.yaml", obs("[[2, 2], [3, 3], [4, 4]]"), ["obstacle 0", "zero area"]),
    ("zero-length edge", "s.yaml", obs("[[2, 2], [6, 2], [6, 2], [6, 6]]"),
     ["obstacle 0", "zero-length edge between vertices 1 and 2"]),
    ("touching obstacles", "s.yaml",
     obs("[[20, 4], [22, 4], [21, 5]]", SQ, "[[-9, 9], [-8, 9], [-8, 8]]", "[[6, 5], [8, 4], [8, 6]]"),
     ["obstacles 1 and 3 touch", "(6, 5)"]),
    ("overlapping obstacles", "s.yaml", obs(SQ, "[[5, 5], [8, 5], [8, 8], [5, 8]]"),
     ["obstacles 0 and 1 overlap"]),
    ("obstacle inside obstacle", "s.yaml", obs("[[5, 5], [6, 5], [6, 6]]", FRAME),
     ["obstacles 0 and 1 overlap", "obstacle 0 lies inside obstacle 1"]),
    ("obstacles closer than tolerance", "s.yaml", obs(SQ, "[[6.0000000000002, 4], [8, 4], [8, 6]]"),
     ["obstacles 0 and 1", "closer than the tolerance"]),
    ("hole outside shell", "s.yaml", obs(holed("[[12, 2], [14, 2], [14, 4]]")),
     ["obstacle 0", "hole 0 is not inside the shell"]),
    ("hole crossing shell", "s.yaml", obs(holed("[[8, 3], [12, 3], [12, 5], [8, 5]]")),
     ["obstacle 0", "hole 0 crosses the shell"]),
    ("hole touching shell", "s.yaml", obs(holed("[[2, 3], [5, 3], [5, 5]]")),
     ["obstacle 0", "hole 0 and the shell touch near (2, 3)"]),
    ("holes overlapping", "s.yaml",
     obs(holed("[[3, 3], [6, 3], [6, 6], [3, 6]]", "[[5, 5], [7, 5], [7, 7], [5, 7]]")),
     ["obstacle 0", "holes 0 and 1 overlap"]),
    ("holes touching", "s.yaml",
     obs(holed("[[3, 3], [5, 3], [5, 5], [3, 5]]", "[[5, 5], [7, 5], [7, 7], [5, 7]]")),
     ["obstacle 0", "holes 0 and 1 touch"]),
    ("hole in hole", "s.yaml", obs(holed("[[3, 3], [8, 3], [8, 8], [3, 8]]", "[[4, 4], [5, 4], [5, 5]]")),
     ["obstacle 0", "holes 0 and 1 overlap", "hole 1 lies inside hole 0"]),
    ("start inside", "s.yaml", obs("[[20, 20], [21, 20], [21, 21]]", SQ,
         head="start: [5, 5]\ngoal: [10, 0]\n"),
     ["start (5, 5) is inside obstacle 1"]),
    ("goal inside", "s.yaml", obs(SQ, head="start: [0, 0]\ngoal: [5, 5]\n"),
     ["goal (5, 5) is inside obstacle 0"]),
    ("start on boundary", "s.yaml", obs(SQ, head="start: [4, 5]\ngoal: [10, 0]\n"),
     ["start (4, 5) is on the boundary of obstacle 0"]),
    ("goal on vertex", "s.yaml", obs(SQ, head="start: [0, 0]\ngoal: [6, 6]\n"),
     ["goal (6, 6) is on the boundary of obstacle 0"]),
    ("goal within tolerance of boundary", "s.yaml", obs(SQ,
         head="start: [0, 0]\ngoal: [6.0000000000001, 5]\n"),
     ["goal", "is on the boundary of obstacle 0"]),
    ("start inside obstacle in a hole", "s.yaml",
     obs(holed("[[3, 3], [8, 3], [8, 8], [3, 8]]"), SQ, head="start: [5, 5]\ngoal: [0, 0]\n"),
     ["start (5, 5) is inside obstacle 1"]),
    ("string for number", "s.yaml", obs("[[4, 4], [6, '4'], [5, 6]]"),
     ["obstacle 0: vertex 1: y", "expected a number, got a string ('4')"]),
    ("string start", "s.yaml", "start: '0, 0'\ngoal: [1, 1]\n", ["start", "expected a list, got a string"]),
    ("bool for number", "s.yaml", "start: [true, 0]\ngoal: [1, 1]\n",
     ["start: x", "expected a number, got a boolean"]),
    ("null for number", "s.yaml", "start: [~, 0]\ngoal: [1, 1]\n",
     ["start: x", "expected a number, got null"]),
    ("list for mapping", "s.yaml", obs("{circle: [5, 5, 1]}"),
     ["obstacle 0: circle", "expected a mapping, got a list"]),
    ("mapping for list", "s.yaml", "start: {x: 0, y: 0}\ngoal: [1, 1]\n",
     ["start", "expected a list, got a mapping"]),
    ("mapping for obstacles", "s.yaml", HEAD + "obstacles: {a: 1}\n",
     ["obstacles", "expected a list, got a mapping"]),
    ("number for obstacle", "s.yaml", HEAD + "obstacles: [5]\n",
     ["obstacle 0", "an obstacle is a vertex list"]),
    ("string for name", "s.yaml", "name: 12\n" + HEAD, ["name", "expected a string, got a number"]),
    ("three coordinates", "s.yaml", "start: [0, 0, 0]\ngoal: [1, 1]\n",
     ["start", "a point is [x, y], got 3"]),
    ("meta reachable not bool", "s.yaml", HEAD + "meta: {reachable: 'yes'}\n",
     ["meta.reachable must be true or false"]),
    ("zero radius", "s.yaml", obs("{circle: {center: [5, 5], radius: 0}}"),
     ["obstacle 0: circle: radius", "must be > 0, got 0"]),
    ("negative radius", "s.yaml",
     obs("[[20, 4], [22, 4], [21, 5]]", "{circle: {center: [5, 5], radius: -1.5}}"),
     ["obstacle 1: circle: radius", "must be > 0, got -1.5"]),
    ("empty file", "s.yaml", "", ["empty file"]),
    ("whitespace only", "s.json", "  \n\n ", ["empty file"]),
    ("comments only", "s.yaml", "# nothing here\n", ["empty file"]),
    ("binary NUL", "s.yaml", b"PK\x03\x04\x00\x00binary", ["binary file", "NUL byte at offset 4"]),
    ("binary not utf-8", "s.yaml", b"\x89PNG\r\n\x1a\n", ["binary file", "0x89 at offset 0"]),
    ("utf-16 text", "s.yaml", "start: [0, 0]\ngoal: [1, 1]\n".encode("utf-16"),
     ["s.yaml: UTF-16 text; a scene file is UTF-8 (save it as UTF-8)", "!binary"]),
    ("utf-16-be text", "s.json", "\ufeff{}".encode("utf-16-be"), ["UTF-16 text", "!NUL"]),
    ("top level list", "s.yaml", "- [0, 0]\n- [1, 1]\n", ["top level must be a mapping", "not a list"]),
    ("top level scalar", "s.json", "42", ["top level must be a mapping", "not a number"]),
    ("duplicate key yaml", "s.yaml", HEAD + "start: [1, 1]\n", ["duplicate key 'start'", "line 3"]),
    ("integer key", "s.yaml", "1: 2\n" + HEAD, ["unknown key 1 (keys are strings)"]),
    ("meta key not a string", "s.yaml", HEAD + "meta: {1: a}\n", ["meta: keys must be strings"]),
    ("huge integer", "s.json", '{"start": [1' + "0" * 400 + ', 0], "goal": [1, 1]}',
     ["start: x", "too large for a coordinate"]),
    ("duplicate key json", "s.json", '{"start": [0, 0], "goal": [1, 1], "goal": [2, 2]}',
     ["duplicate key 'goal'"]),
]


@pytest.mark.parametrize("fname, content, expect", [c[1:] for c in INVALID], ids=[c[0] for c in INVALID])
def test_invalid_input_gives_one_line_naming_file_item_reason(tmp_path, fname, content, expect):
    msg = error_of(write(tmp_path, fname, content))
    for part in expect:  # "!word": the message must NOT hold it
        if part.startswith("!"):
            assert part[1:] not in msg, (part, msg)
        else:
            assert part in msg, (part, msg)


def test_scene_error_is_a_value_error_and_a_bugnav_error(tmp_path):
    with pytest.raises(ValueError):
        load_scene(write(tmp_path, "s.yaml", "start: [0, 0]\n"))
    assert issubclass(SceneError, BugnavError)


def test_missing_file_and_directory(tmp_path):
    assert "no such file" in error_of(tmp_path / "nope.yaml")
    d = tmp_path / "dir.yaml"
    d.mkdir()
    assert "is a directory" in error_of(d)


def test_first_error_reported_with_count_of_the_rest(tmp_path):
    msg = error_of(write(tmp_path, "s.yaml", "start: ['a', 0]\ngoal: ['b', 0]\nfoo: 1\n"))
    expected = "start: x: expected a number, got a string ('a') (and 2 more problems)"
    assert msg == f"{tmp_path / 's.yaml'}: {expected}"


def test_exact_message_for_touching_pair(tmp_path):
    p = write(tmp_path, "pair.yaml", HEAD + "obstacles:\n  - [[4, 4], [6, 4], [6, 6], [4, 6]]\n"
                                             "  - [[6, 4], [8, 4], [8, 6], [6, 6]]\n")
    assert error_of(p) == f"{p}: obstacles 0 and 1 touch near (6, 4)"


@pytest.mark.parametrize("tag", ["!!python/object/apply:os.system", "!!python/object/new:os.system",
                                 "!!python/name:os.system", "!!python/object:builtins.dict"])
def test_yaml_tags_cannot_build_objects(tmp_path, tag):
    marker = tmp_path / "pwned"
    text = f"start: {tag} ['touch {marker}']\ngoal: [1, 1]\n"
    msg = error_of(write(tmp_path, "evil.yaml", text))
    assert "not valid YAML" in msg and "is not allowed" in msg and "line 1" in msg
    assert tag.split(":")[0].lstrip("!") in msg
    assert not marker.exists()


def test_yaml_anchors_and_merge_keys_still_work(tmp_path):
    text = ("start: &p [0, 0]\ngoal: [10, 0]\nobstacles:\n  - &sq [[4, -1], [6, -1], [6, 1], [4, 1]]\n"
            "meta: {<<: {reachable: true, description: a}, description: b}\n")
    sc = load_scene(write(tmp_path, "a.yaml", text))
    assert sc.meta == {"reachable": True, "description": "b"}


def _siblings(p: Path) -> list[str]:
    return sorted(os.listdir(p.parent))


def test_save_invalid_scene_leaves_existing_file_untouched(tmp_path):
    p = tmp_path / "s.yaml"
    save_scene(GOOD, p)
    before = p.read_bytes()
    bad = GOOD.replace(start=(5, 0))  # start inside obstacle 0
    with pytest.raises(SceneError, match=r"s\.yaml: start \(5, 0\) is inside obstacle 0"):
        save_scene(bad, p)
    assert p.read_bytes() == before
    assert _siblings(p) == ["s.yaml"]


@pytest.mark.parametrize("failing", ["replace", "fsync", "write"])
def test_failed_write_leaves_existing_file_untouched(tmp_path, monkeypatch, failing):
    p = tmp_path / "s.json"
    save_scene(GOOD, p)
    before = p.read_bytes()

    def boom(*a, **k):
        raise OSError(28, "No space left on device")

    if failing == "write":
        real_fdopen = os.fdopen

        class Broken:
            def __init__(self, f):
                self.f = f

            def __enter__(self):
                return self

            def __exit__(self, *exc):
                self.f.close()

            def write(self, data):
                self.f.write(data[: len(data) // 2])
                boom()

        monkeypatch.setattr(scene_file.os, "fdopen", lambda fd, mode: Broken(real_fdopen(fd, mode)))
    else:
        monkeypatch.setattr(scene_file.os, failing, boom)
    with pytest.raises(BugnavError, match=r"s\.json: cannot write \(No space left on device\)"):
        save_scene(GOOD.replace(goal=(20, 0)), p)
    monkeypatch.undo()
    assert p.read_bytes() == before
    assert load_scene(p) == GOOD
    assert _siblings(p) == ["s.json"]


def test_save_keeps_permissions_and_replaces_content(tmp_path):
    p = tmp_path / "s.yaml"
    save_scene(GOOD, p)
    os.chmod(p, 0o640)
    save_scene(GOOD.replace(goal=(20, 0)), p)
    assert (os.stat(p).st_mode & 0o777) == 0o640
    assert load_scene(p).goal == (20.0, 0.0)


def test_save_writes_through_a_symlink(tmp_path):
    real = tmp_path / "real.yaml"
    save_scene(GOOD, real)
    link = tmp_path / "link.yaml"
    link.symlink_to(real)
    save_scene(GOOD.replace(goal=(30, 0)), link)
    assert link.is_symlink()
    assert load_scene(real).goal == (30.0, 0.0)


@pytest.mark.parametrize("suffix", [".json", ".yaml"])
def test_save_rejects_meta_that_cannot_be_written(tmp_path, suffix):
    p = tmp_path / f"s{suffix}"
    with pytest.raises(SceneError, match="good: cannot be written as"):
        save_scene(GOOD.replace(meta={"thing": object()}), p)
    assert not p.exists() and _siblings(p) == []


def test_save_rejects_unknown_extension_and_missing_folder(tmp_path):
    with pytest.raises(SceneError, match="unknown scene file extension '.txt'"):
        save_scene(GOOD, tmp_path / "s.txt")
    with pytest.raises(BugnavError, match="cannot write"):
        save_scene(GOOD, tmp_path / "no" / "such" / "s.yaml")


def test_parse_scene_text_with_explicit_format():
    sc = parse_scene_text('{"start": [0, 0], "goal": [1, 0]}', source="<stdin>", fmt="json")
    assert sc.goal == (1.0, 0.0)
    with pytest.raises(SceneError, match=r"^<stdin>: not valid JSON"):
        parse_scene_text("start: [0, 0]", source="<stdin>", fmt="json")


# -- JSON beside YAML: the same schema, the same validation, the same one-line messages


def _json_twin(content):
    """The JSON text of a YAML case's data, or None when JSON cannot say the same (a YAML error, NaN,
    a non-string key, a YAML 1.1/1.2 ambiguous number, nothing at all)."""
    import json

    from bugnav.io.yaml_load import AmbiguousNumber, load_yaml

    if isinstance(content, bytes):
        return None
    try:
        data = load_yaml(content, "x")
    except Exception:
        return None

    def plain(v):
        if isinstance(v, AmbiguousNumber):
            raise ValueError
        if isinstance(v, dict):
            if not all(isinstance(k, str) for k in v):
                raise ValueError
            return {k: plain(x) for k, x in v.items()}
        if isinstance(v, list):
            return [plain(x) for x in v]
        return v

    try:
        return None if data is None else json.dumps(plain(data), allow_nan=False)
    except ValueError:
        return None


def test_every_yaml_problem_written_as_json_gives_the_same_line(tmp_path):
    compared = 0
    for case, fname, content, _expect in INVALID:
        if not fname.endswith(".yaml"):
            continue
        twin = _json_twin(content)
        if twin is None:
            continue
        y = error_of(write(tmp_path, "s.yaml", content))
        j = error_of(write(tmp_path, "s.json", twin))
        assert y.split(": ", 1)[1] == j.split(": ", 1)[1], case
        assert j.startswith(str(tmp_path / "s.json") + ": ")
        compared += 1
    assert compared >= 45


# -- map scene files: a scenario that names its map instead of copying it

MAP_TEXT = "type octile\nheight 4\nwidth 6\nmap\n......\n.@@...\n.@@.@.\n......\n"


def _map_scene(tmp_path, body: str, suffix: str = ".yaml"):
    (tmp_path / "maps").mkdir(exist_ok=True)
    (tmp_path / "maps" / "m.map").write_text(MAP_TEXT)
    return write(tmp_path, f"sc{suffix}", body)


def test_a_map_scene_file_loads_the_map_s_polygons(tmp_path):
    from bugnav.io import movingai

    p = _map_scene(tmp_path, "name: a\nmap: maps/m.map\nstart: [0.5, 3.5]\ngoal: [5.5, 0.5]\nmeta: {k: 1}\n")
    sc = load_scene(p)
    m = movingai.read_map(tmp_path / "maps" / "m.map")
    assert sc.obstacles == tuple(m.obstacles()) and (sc.start, sc.goal, sc.name, sc.meta) == \
        ((0.5, 3.5), (5.5, 0.5), "a", {"k": 1})
    assert load_scene(_map_scene(tmp_path, "map: maps/m.map\nframe: false\nstart: [0.5, 3.5]\ngoal: [5.5, 0.5]\n")
                      ).obstacles == tuple(m.obstacles(frame=False))
    j = _map_scene(tmp_path, '{"map": "maps/m.map", "start": [0.5, 3.5], "goal": [5.5, 0.5]}', ".json")
    assert load_scene(j).obstacles == sc.obstacles and load_scene(j).name == "sc"
    absolute = _map_scene(tmp_path, f"map: {tmp_path / 'maps' / 'm.map'}\nstart: [0.5, 3.5]\ngoal: [5.5, 0.5]\n")
    assert load_scene(absolute).obstacles == sc.obstacles
    # one cache: the map is read once for every scene on it
    cache = movingai.MapCache()
    for _ in range(3):
        assert load_scene(p, maps=cache).obstacles == sc.obstacles
    assert cache.reads == 1


@pytest.mark.parametrize("body, expect", [
    ("map: maps/m.map\nstart: [0.5, 3.5]\ngoal: [5.5, 0.5]\nholes: 1\n",
     "unknown key 'holes' (allowed in a map scene file: name, map, frame, start, goal, meta)"),
    ("map: maps/m.map\nframe: 1\nstart: [0.5, 3.5]\ngoal: [5.5, 0.5]\n",
     "frame: expected true or false, got a number (1)"),
    ("map: maps/m.map\nstart: [0.5, x]\ngoal: [5.5, 0.5]\n", "start: y: expected a number, got a string ('x')"),
    ("map: maps/m.map\nstart: [0.5, 3.5]\n", "missing key 'goal'"),
    ("map: 3\nstart: [0.5, 3.5]\ngoal: [5.5, 0.5]\n", "map: expected the path of a map"),
    ("map: maps/none.map\nstart: [0.5, 3.5]\ngoal: [5.5, 0.5]\n", "map: "),
    ("map: maps/m.map\nstart: [1.5, 2.5]\ngoal: [5.5, 0.5]\n", "start (1.5, 2.5) is inside obstacle"),
    # a NUL in the path: os.path raised a bare `ValueError: embedded null byte` (no file, no item)
    ('map: "maps/m\\0.map"\nstart: [0.5, 3.5]\ngoal: [5.5, 0.5]\n',
     "map: 'maps/m\\x00.map': a path cannot contain a NUL"),
    ('map: "maps/m\\0.yaml"\nstart: [0.5, 3.5]\ngoal: [5.5, 0.5]\n', "map: 'maps/m\\x00.yaml': a path cannot contain"),
])
def test_map_scene_file_errors_are_one_line_naming_the_file(tmp_path, body, expect):
    for suffix in (".yaml", ".json"):
        if suffix == ".json":
            import yaml

            body = __import__("json").dumps(yaml.safe_load(body))
        msg = error_of(_map_scene(tmp_path, body, suffix))
        assert msg.startswith(str(tmp_path / f"sc{suffix}") + ": ") and expect in msg, msg
    if "none.map" in body:
        assert "none.map: no such file" in msg
