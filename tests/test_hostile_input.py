"""Hostile and huge input (issue 9): every file here is built in tmp_path by the test itself.

Huge ROS images and PGM headers, FIFOs in place of files, YAML 1.1 surprises, size limits, the
Python API's obstacle shapes, the supported coordinate range, and where the shared data is found.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

import bugnav
import bugnav.cli  # noqa: F401  (registers the commands)
from bugnav.bench import suites
from bugnav.errors import SceneError
from bugnav.io import movingai, rosmap
from bugnav.io.grid import grid_to_obstacles
from bugnav.io.scene_file import load_scene, parse_scene_text
from bugnav.world.scene import Obstacle, Scene
from bugnav.world.validate import MAX_COORDINATE, validate_scene

ROOT = Path(__file__).resolve().parents[1]
SQUARE = "[[4, -1], [6, -1], [6, 1], [4, 1]]"


def one_line(exc: BaseException) -> str:
    text = str(exc)
    assert "\n" not in text and text, text
    return text


def run_cli(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    """The real command line in a subprocess (a hang fails the test instead of hanging the suite)."""
    return subprocess.run([sys.executable, "-c", "from bugnav.cli import main; main()", *args],
                          capture_output=True, text=True, timeout=timeout)


def map_yaml(folder: Path, image: str, name: str = "m.yaml", **extra) -> Path:
    text = (f"image: {image}\nresolution: 5e-2\norigin: [-1e1, 0, 0]\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n")
    text += "".join(f"{k}: {v}\n" for k, v in extra.items())
    p = folder / name
    p.write_text(text)
    return p


def returns_within(fn, seconds: float = 10.0):
    """Call ``fn`` in a thread; fail (instead of hanging) if it does not return in time."""
    box: dict = {}

    def target():
        try:
            box["value"] = fn()
        except BaseException as exc:  # noqa: BLE001 - handed to the test
            box["error"] = exc

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), f"{fn} did not return within {seconds} s (blocked on a FIFO?)"
    if "error" in box:
        raise box["error"]
    return box.get("value")


# ----------------------------------------------------------------------------- ROS: huge images


def test_pgm_header_declaring_a_huge_image_is_refused_in_one_line(tmp_path):
    (tmp_path / "big.pgm").write_bytes(b"P5\n100000 100000\n255\n")  # a header, no pixels
    y = map_yaml(tmp_path, "big.pgm")
    with pytest.raises(SceneError) as e:
        rosmap.load_ros_map(y)
    msg = one_line(e.value)
    assert "big.pgm: image is 100000 x 100000 = 10,000,000,000 pixels, more than the limit of 25,000,000" in msg
    assert "--max-pixels" in msg
    out = tmp_path / "out.yaml"
    res = run_cli("import", "ros", str(y), "--start", "1", "1", "--goal", "2", "2", "--out", str(out))
    assert res.returncode == 2, res.stderr
    assert res.stderr.count("\n") == 1 and res.stderr.startswith("error: ") and "Traceback" not in res.stderr
    assert not out.exists()
    out.write_text("name: keep\n")  # an existing output file is left exactly as it was
    res = run_cli("import", "ros", str(y), "--start", "1", "1", "--goal", "2", "2", "--out", str(out))
    assert res.returncode == 2 and out.read_text() == "name: keep\n"


def test_raised_pixel_limit_then_a_truncated_image_is_one_line(tmp_path):
    (tmp_path / "t.pgm").write_bytes(b"P5\n3000 3000\n255\n" + b"\xfe" * 1000)
    y = map_yaml(tmp_path, "t.pgm")
    with pytest.raises(SceneError, match="more than the limit of 1,000,000 pixels"):
        rosmap.load_ros_map(y, max_pixels=1_000_000)
    with pytest.raises(SceneError) as e:
        rosmap.load_ros_map(y, max_pixels=10_000_000)
    assert "t.pgm: cannot read image" in one_line(e.value)


def test_big_png_accepted_with_a_raised_limit_in_bounded_memory(tmp_path):
    a = np.full((4000, 4000), 254, np.uint8)  # free, one wall across the middle
    a[1000:1010, 500:3500] = 0
    Image.fromarray(a).save(tmp_path / "big.png")
    assert (tmp_path / "big.png").stat().st_size < 200_000
    y = map_yaml(tmp_path, "big.png")
    with pytest.raises(SceneError, match="more than the limit"):
        rosmap.load_ros_map(y, max_pixels=10_000_000)
    tracemalloc.start()
    try:
        m = rosmap.load_ros_map(y, max_pixels=16_000_000)
        obs = m.obstacles()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    # 16 M pixels: the image (1 byte each), the occupancy (1 byte), the blocked grid and its padded
    # copy (1 byte each) and a few bool temporaries; a per-pixel float64 or int64 array would be 128 MB.
    assert peak < 120e6, f"peak {peak / 1e6:.0f} MB"
    assert len(obs) == 2 and m.shape == (4000, 4000)


def test_strip_decoding_equals_whole_image_decoding(tmp_path, monkeypatch):
    rng = np.random.default_rng(3)
    monkeypatch.setattr(rosmap, "_STRIP_PIXELS", 97)  # many strips, not aligned with anything
    images = {
        "l.png": Image.fromarray(rng.integers(0, 256, (37, 23), dtype=np.uint8)),
        "la.png": Image.fromarray(rng.integers(0, 256, (37, 23, 2), dtype=np.uint8), "LA"),
        "rgb.png": Image.fromarray(rng.integers(0, 256, (37, 23, 3), dtype=np.uint8)),
        "rgba.png": Image.fromarray(rng.integers(0, 256, (37, 23, 4), dtype=np.uint8)),
        "p.png": Image.fromarray(rng.integers(0, 256, (37, 23, 3), dtype=np.uint8)).convert("P"),
        "i16.png": Image.fromarray(rng.integers(0, 65536, (37, 23), dtype=np.uint16)),
        "g.pgm": Image.fromarray(rng.integers(0, 256, (37, 23), dtype=np.uint8)),
    }
    for name, im in images.items():
        im.save(tmp_path / name)
        for mode in rosmap.MODES:
            for negate in (False, True):
                px, alpha = rosmap.read_image(str(tmp_path / name))
                whole = rosmap.decode_occupancy(px, mode=mode, negate=negate, alpha=alpha)
                strips = rosmap.decode_image(str(tmp_path / name), mode=mode, negate=negate)
                assert np.array_equal(whole, strips), (name, mode, negate)


def test_downsample_is_conservative_and_aligned_at_the_lower_left(tmp_path):
    a = np.full((5, 7), 254, np.uint8)
    a[0, 6] = 0        # occupied, top-right pixel: in the partial top row and partial right column
    a[4, 0] = 128      # unknown, bottom-left
    a[2, 3] = 0        # occupied
    Image.fromarray(a).save(tmp_path / "d.png")
    y = map_yaml(tmp_path, "d.png")
    full = rosmap.load_ros_map(y)
    m = rosmap.load_ros_map(y, downsample=2)
    assert m.shape == (3, 4) and m.resolution == pytest.approx(0.1) and m.downsample == 2
    expect = np.zeros((3, 4), np.int8)
    expect[0, 3] = 100  # top row (image row 0 alone), right column (image column 6 alone)
    expect[2, 0] = -1   # image rows 3-4, columns 0-1
    expect[1, 1] = 100  # image rows 1-2, columns 2-3
    assert np.array_equal(m.occupancy, expect)
    # every blocked pixel of the full map lies in a blocked block
    rows_up = (full.shape[0] - 1 - np.arange(full.shape[0])) // 2
    cols = np.arange(full.shape[1]) // 2
    blocked_full = full.blocked()
    blocked_down = m.blocked()[::-1][rows_up[:, None], cols[None, :]]
    assert not (blocked_full & ~blocked_down).any()
    sc = rosmap.ros_scene(y, (-9.75, 0.05), (-9.65, 0.05), downsample=2)
    assert sc.meta["downsample"] == 2
    res = run_cli("import", "ros", str(y), "--start", "-9.75", "0.05", "--goal", "-9.65", "0.05",
                  "--downsample", "2", "--out", str(tmp_path / "o.yaml"))
    assert res.returncode == 0, res.stderr


def test_grid_tracing_memory_grows_with_the_boundary_not_the_cells():
    grid = np.zeros((4000, 4000), dtype=bool)
    grid[2000, 2000] = True
    tracemalloc.start()
    try:
        obs = grid_to_obstacles(grid, frame=False)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(obs) == 1 and len(obs[0].shell) == 4
    assert peak < 100e6, f"peak {peak / 1e6:.0f} MB"  # a per-cell int64 table would be 512 MB


# ----------------------------------------------------------------------------- size limits


def test_file_size_limit(tmp_path, monkeypatch):
    p = tmp_path / "s.yaml"
    p.write_text("start: [0, 0]\ngoal: [10, 0]\n" + "# padding\n" * 300)
    monkeypatch.setenv("BUGNAV_MAX_FILE_MB", "0.001")
    with pytest.raises(SceneError) as e:
        load_scene(p)
    msg = one_line(e.value)
    assert "s.yaml: the scene file is" in msg and "larger than the limit of 1000 bytes" in msg
    assert "BUGNAV_MAX_FILE_MB" in msg
    monkeypatch.delenv("BUGNAV_MAX_FILE_MB")
    assert load_scene(p).goal == (10.0, 0.0)


def test_vertex_limit_everywhere(tmp_path, monkeypatch):
    monkeypatch.setenv("BUGNAV_MAX_VERTICES", "7")
    text = f"start: [0, 0]\ngoal: [10, 0]\nobstacles:\n  - {SQUARE}\n  - [[4, 3], [6, 3], [6, 5], [4, 5]]\n"
    with pytest.raises(SceneError, match=r"^s.yaml: obstacles: 8 vertices in all, more than the limit of 7"):
        parse_scene_text(text, "s.yaml")
    scene = Scene((0, 0), (10, 0), [[(4, -1), (6, -1), (6, 1), (4, 1)]] * 2)
    with pytest.raises(SceneError, match="BUGNAV_MAX_VERTICES"):
        validate_scene(scene)
    with pytest.raises(SceneError, match="obstacles: 8 vertices in all, more than the limit of 5"):
        validate_scene(scene, max_vertices=5)
    grid = np.zeros((6, 6), bool)
    grid[1, 1] = grid[4, 4] = True
    with pytest.raises(SceneError, match="^x.map: its obstacles have 8 vertices in all"):
        grid_to_obstacles(grid, frame=False, max_vertices=7, source="x.map")


def test_movingai_cell_limit_before_the_rows_are_read(tmp_path):
    p = tmp_path / "huge.map"
    p.write_text("type octile\nheight 100000\nwidth 100000\nmap\n....\n")
    with pytest.raises(SceneError) as e:
        movingai.read_map(p)
    assert "huge.map: map is 100000 x 100000 = 10,000,000,000 cells, more than the limit of 25,000,000" \
        in one_line(e.value)
    small = tmp_path / "s.map"
    small.write_text("type octile\nheight 2\nwidth 3\nmap\n...\n.@.\n")
    with pytest.raises(SceneError, match="more than the limit of 5 cells"):
        movingai.read_map(small, max_cells=5)
    assert movingai.read_map(small).blocked.tolist() == [[False, False, False], [False, True, False]]
    res = run_cli("import", "movingai", str(small), "--max-cells", "5", "--out", str(tmp_path / "o"))
    assert res.returncode == 2 and "--max-cells" in res.stderr and "Traceback" not in res.stderr


def test_movingai_bad_terrain_is_still_named(tmp_path):
    p = tmp_path / "b.map"
    p.write_text("type octile\nheight 2\nwidth 3\nmap\n...\n.?.\n")
    with pytest.raises(SceneError, match=r"b.map:6: unknown terrain character '\?' at column 1"):
        movingai.read_map(p)
    p.write_text("type octile\nheight 2\nwidth 3\nmap\n...\n.é.\n", encoding="utf-8")
    with pytest.raises(SceneError, match=r"b.map:6: unknown terrain character 'é' at column 1"):
        movingai.read_map(p)


# ----------------------------------------------------------------------------- YAML numbers


def test_ros_yaml_reads_numbers_like_scene_files(tmp_path):
    Image.fromarray(np.full((4, 4), 254, np.uint8)).save(tmp_path / "f.png")
    m = rosmap.load_ros_map(map_yaml(tmp_path, "f.png"))  # resolution: 5e-2, origin: [-1e1, 0, 0]
    assert m.resolution == 0.05 and m.origin == (-10.0, 0.0, 0.0)
    sc = parse_scene_text("start: [5e-2, -1e1]\ngoal: [1.5E+1, 2e0]\n", "s.yaml")
    assert sc.start == (0.05, -10.0) and sc.goal == (15.0, 2.0)


@pytest.mark.parametrize("text, why", [
    ("1:20", "'1:20' is a YAML 1.1 sexagesimal (base 60) number (80 in YAML 1.1"),
    ("0x10", "'0x10' is a hexadecimal number (16 in YAML 1.1)"),
    ("0o17", "'0o17' is a YAML 1.2 octal number (15 in YAML 1.2"),
    ("017", "'017' has a leading zero (15 in YAML 1.1, 17 in YAML 1.2)"),
    ("1_000", "'1_000' has digit separators (1000 in YAML 1.1"),
    ("0b11", "'0b11' is a binary number (3 in YAML 1.1"),
])
def test_yaml_11_surprises_in_coordinates_are_refused_with_the_reason(tmp_path, text, why):
    with pytest.raises(SceneError) as e:
        parse_scene_text(f"start: [0, {text}]\ngoal: [10, 0]\n", "s.yaml")
    assert one_line(e.value) == f"s.yaml: start: y: {why}" + one_line(e.value).split(why, 1)[1]
    assert "write the number in decimal" in str(e.value)
    with pytest.raises(SceneError, match=r"s.yaml: obstacle 0: vertex 2: x: "):
        parse_scene_text(f"start: [0, 0]\ngoal: [10, 0]\nobstacles:\n  - [[4, -1], [6, -1], [{text}, 1]]\n",
                         "s.yaml")
    Image.fromarray(np.full((4, 4), 254, np.uint8)).save(tmp_path / "f.png")
    y = tmp_path / "m.yaml"
    y.write_text(f"image: f.png\nresolution: 0.05\norigin: [0, {text}, 0]\n"
                 "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    with pytest.raises(SceneError, match=rf"m.yaml: 'origin' y \(item 1\) must be a finite number: {why[:10]}"):
        rosmap.load_ros_map(y)
    f = tmp_path / "scene.yaml"
    f.write_text(f"map: m.yaml\nstart: [{text}, 0]\ngoal: [0.1, 0.1]\n")
    with pytest.raises(SceneError, match=rf"scene.yaml: start: x: {why[:10]}"):
        rosmap.read_ros_scene_file(f)


def test_yaml_non_finite_and_free_form_values(tmp_path):
    with pytest.raises(SceneError, match=r"start: y: non-finite coordinate inf"):
        parse_scene_text("start: [0, .inf]\ngoal: [10, 0]\n", "s.yaml")
    sc = parse_scene_text("name: 0x10\nstart: [0, 0]\ngoal: [10, 0]\nmeta: {when: 1:20, n: [017]}\n", "s.yaml")
    assert sc.name == "0x10" and type(sc.name) is str
    assert sc.meta == {"when": "1:20", "n": ["017"]} and type(sc.meta["when"]) is str
    yaml.safe_dump(sc.to_data())  # plain strings: any YAML dumper writes them
    import pickle

    assert pickle.loads(pickle.dumps(sc)).meta == sc.meta


# ----------------------------------------------------------------------------- FIFOs

needs_fifo = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this platform")


@needs_fifo
def test_fifo_paths_are_refused_at_once_everywhere(tmp_path):
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    for fn in (lambda: load_scene(fifo), lambda: rosmap.load_ros_map(fifo), lambda: rosmap.load_ros_scene(fifo),
               lambda: movingai.read_map(fifo), lambda: movingai.read_scen(fifo),
               lambda: rosmap.decode_image(str(fifo))):
        with pytest.raises(SceneError) as e:
            returns_within(fn)
        assert one_line(e.value).endswith("is a FIFO (named pipe), not a regular file"
                                          + one_line(e.value).split("not a regular file", 1)[1])
        assert str(fifo) in str(e.value)
    # a map YAML whose image is a FIFO
    img = tmp_path / "img.pgm"
    os.mkfifo(img)
    y = map_yaml(tmp_path, "img.pgm")
    with pytest.raises(SceneError, match=r"img.pgm: is a FIFO \(named pipe\), not a regular file"):
        returns_within(lambda: rosmap.load_ros_map(y))
    # a MovingAI map with a FIFO as its scenario file
    m = tmp_path / "a.map"
    m.write_text("type octile\nheight 1\nwidth 2\nmap\n..\n")
    os.mkfifo(tmp_path / "a.map.scen")
    with pytest.raises(SceneError, match="a.map.scen: is a FIFO"):
        returns_within(lambda: movingai.load_movingai(m))


@needs_fifo
def test_fifo_on_the_command_line_exits_2_without_hanging(tmp_path):
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    for args in (["validate", str(fifo)], ["run", str(fifo), "-p", "bug1"],
                 ["import", "ros", str(fifo), "--start", "0", "0", "--goal", "1", "1",
                  "--out", str(tmp_path / "o.yaml")],
                 ["import", "movingai", str(fifo), "--out", str(tmp_path / "o")]):
        res = run_cli(*args, timeout=60)
        assert res.returncode == 2, (args, res.stderr)
        assert res.stderr.startswith("error: ") and "Traceback" not in res.stderr, res.stderr
    with pytest.raises(suites.SuiteError, match="is a FIFO"):
        suites.resolve_suite(str(fifo))
    # a FIFO as the results file of `bugnav report` was 'No such file'
    res = _cli("report", fifo, "-o", tmp_path / "rep")
    assert res.exit_code == 2 and res.stderr == f"error: {fifo}: is a FIFO (named pipe), not a results file\n"


# ----------------------------------------------------------------------------- the Python API


def test_scene_takes_every_shape_of_the_file_format():
    from shapely.geometry import Polygon

    file_text = ("start: [0, 0]\ngoal: [10, 0]\nobstacles:\n"
                 "  - {shell: [[-20, -20], [30, -20], [30, 20], [-20, 20]], "
                 "holes: [[[-10, -10], [20, -10], [20, 10], [-10, 10]]]}\n"
                 "  - {circle: {center: [5, 5], radius: 1}}\n"
                 f"  - {SQUARE}\n")
    from_file = parse_scene_text(file_text, "s.yaml")
    api = bugnav.Scene(start=(0, 0), goal=(10, 0), obstacles=[
        {"shell": [(-20, -20), (30, -20), (30, 20), (-20, 20)],
         "holes": [[(-10, -10), (20, -10), (20, 10), (-10, 10)]]},
        {"circle": {"center": (5, 5), "radius": 1}},
        np.array([[4, -1], [6, -1], [6, 1], [4, 1]]),
    ])
    assert api.obstacles == from_file.obstacles
    bugnav.validate_scene(api)
    poly = Polygon([(4, -1), (6, -1), (6, 1), (4, 1)])
    assert bugnav.Scene((0, 0), (10, 0), [poly]).obstacles[0] == Obstacle.of([(4, -1), (6, -1), (6, 1), (4, 1)])
    assert bugnav.run(api, "bug1").outcome == "reached"


@pytest.mark.parametrize("obstacles, message", [
    ([{"shell": "s"}], "obstacle 0: shell: expected a vertex list [(x, y), ...], got a string ('s')"),
    ([{"shell": [(0, 0), (1, 0), (1, 1)], "hole": []}],
     "obstacle 0: unknown key 'hole' (did you mean 'holes'?)"),
    ([{"holes": []}], "obstacle 0: missing key 'shell'"),
    ([[(0, 0), (1, 0), (1, 1)], [(1, 2), (3, "x")]], "obstacle 1: vertex 1: y: expected a number, got a string ('x')"),
    ([{"circle": {"center": (1, 2)}}], "obstacle 0: circle: missing key 'radius'"),
    ([{"circle": {"center": (1, 2), "radius": -1}}], "obstacle 0: circle: radius: must be a finite number > 0"),
    ([{"circle": {"centre": (1, 2), "radius": 1}}], "obstacle 0: circle: unknown key 'centre'"),
    ([[(1, 2, 3)]], "obstacle 0: vertex 0: a point is (x, y), got 3 numbers"),
    ([{"shell": [(0, 0), (1, 0), (1, 1)], "holes": [[(0.2, 0.1), True]]}],
     "obstacle 0: hole 0: vertex 1: expected a point (x, y), got a boolean (True)"),
    ("abc", "obstacles: expected a list of obstacles, got a string ('abc')"),
    ([None], "obstacle 0: expected a vertex list [(x, y), ...], got None"),
])
def test_scene_api_errors_are_one_line_naming_the_item(obstacles, message):
    with pytest.raises(SceneError) as e:
        bugnav.Scene((0, 0), (1, 0), obstacles)
    assert one_line(e.value).startswith(message)


def test_scene_api_start_and_goal_errors():
    with pytest.raises(SceneError, match=r"^start: a point is \(x, y\), got 3 numbers$"):
        bugnav.Scene((0, 0, 0), (1, 0))
    with pytest.raises(SceneError, match=r"^goal: x: expected a number, got a string \('1'\)$"):
        bugnav.Scene((0, 0), ("1", 0))


# ----------------------------------------------------------------------------- coordinate range


def test_coordinates_beyond_the_supported_range_are_refused_naming_the_item():
    big = 1e156
    sq = [(big, big), (big + 1e146, big), (big + 1e146, big + 1e146), (big, big + 1e146)]
    with pytest.raises(SceneError) as e:
        validate_scene(Scene((0, 0), (1, 0), [sq]), "far.yaml")
    msg = one_line(e.value)
    assert msg.startswith("far.yaml: obstacle 0: vertex ") and msg.endswith(
        "outside the supported range |x|, |y| <= 1e+50")
    with pytest.raises(SceneError, match=r"^s: goal: coordinate \(1.7e\+307, 0\) outside the supported range"):
        validate_scene(Scene((0, 0), (1.7e307, 0)), "s")


def test_a_small_scene_far_from_the_origin_is_refused_naming_the_item():
    with pytest.raises(SceneError, match=r"^s: goal: coordinate \(1e\+12, 0\) too far from the origin"):
        validate_scene(Scene((1e12 - 10, 0), (1e12, 0)), "s")


def test_a_scene_at_the_edge_of_the_range_validates_and_stays_finite():
    s = 1e49
    scene = Scene((0, 0), (9 * s, 0), [[(4 * s, -s), (6 * s, -s), (6 * s, s), (4 * s, s)]])
    validate_scene(scene)
    assert max(abs(c) for p in scene.points() for c in p) <= MAX_COORDINATE
    # squared lengths and squared cross products of coordinate differences stay finite
    d = 10 * s
    assert np.isfinite(d * d * d * d)
    text = f"start: [0, 0]\ngoal: [{9 * s!r}, 0]\nobstacles:\n  - [[1e80, 0], [1e80, 1], [2e80, 1]]\n"
    with pytest.raises(SceneError, match=r"s.yaml: obstacle 0: vertex .*outside the supported range"):
        parse_scene_text(text, "s.yaml")


# ----------------------------------------------------------------------------- shared data folder


def fake_checkout(root: Path, with_data: bool = True) -> Path:
    (root / "src" / "bugnav").mkdir(parents=True)
    (root / "pyproject.toml").write_text('[project]\nname = "bugnav"\n')
    if with_data:
        (root.parent / "shared" / "data" / "movingai").mkdir(parents=True)
    return root


def test_data_dir_search_order(tmp_path, monkeypatch):
    monkeypatch.delenv("BUGNAV_DATA", raising=False)
    venv_file = str(tmp_path / "venv/lib/python3.11/site-packages/bugnav/bench/suites.py")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    d, why = suites.find_data_dir(package_file=venv_file, cwd=str(elsewhere))
    assert d is None and "not run from a checkout" in why
    clone = fake_checkout(tmp_path / "work" / "clone")
    (clone / "docs").mkdir()
    d, why = suites.find_data_dir(package_file=venv_file, cwd=str(clone / "docs"))  # pip install ., run in clone
    assert d == clone.parent / "shared" / "data" and "beside the checkout" in why
    editable = fake_checkout(tmp_path / "ed" / "repo", with_data=True)
    d, _ = suites.find_data_dir(package_file=str(editable / "src/bugnav/bench/suites.py"), cwd=str(clone))
    assert d == editable.parent / "shared" / "data"  # the package's own checkout comes first
    monkeypatch.setenv("BUGNAV_DATA", str(tmp_path / "env"))
    assert suites.find_data_dir(package_file=venv_file, cwd=str(clone))[0] == tmp_path / "env"
    assert suites.find_data_dir(tmp_path / "explicit", package_file=venv_file)[0] == tmp_path / "explicit"
    assert not hasattr(suites, "set_data_dir")  # no module-level state: the folder is passed explicitly
    mapdir = tmp_path / "explicit" / "movingai"
    mapdir.mkdir(parents=True)
    (mapdir / "m.map").write_text("type octile\nheight 1\nwidth 2\nmap\n..\n")
    (mapdir / "m.map.scen").write_text("version 1\n0\tm.map\t2\t1\t0\t0\t1\t0\t1\n")
    s = suites.resolve_suite("movingai:$BUGNAV_DATA/movingai/m.map", data_dir=tmp_path / "explicit")
    assert len(s) == 1  # the explicit folder wins over $BUGNAV_DATA (tmp_path/env, which does not exist)


def test_missing_data_says_how_to_point_at_it(tmp_path, monkeypatch):
    monkeypatch.delenv("BUGNAV_DATA", raising=False)
    monkeypatch.setattr(suites, "_checkout_roots", lambda package_file, cwd: [])
    with pytest.raises(suites.DataNotFound) as e:
        suites.resolve_suite("movingai:$BUGNAV_DATA/movingai/arena.map:limit=2")
    msg = one_line(e.value)
    assert "shared data folder not found" in msg and "set BUGNAV_DATA=" in msg
    notes = suites.resolve_suite("builtin+movingai:$BUGNAV_DATA/movingai:missing=skip").notes
    assert len(notes) == 1 and "set BUGNAV_DATA=" in notes[0]
    monkeypatch.setenv("BUGNAV_DATA", str(tmp_path / "nothing"))
    with pytest.raises(suites.SuiteError, match="does not exist .*set BUGNAV_DATA="):
        suites.resolve_suite("movingai:$BUGNAV_DATA/movingai/arena.map")


def test_data_found_from_this_checkout():
    d, _ = suites.find_data_dir()
    if d is None or not (d / "movingai").is_dir():
        pytest.skip("no shared data folder beside this checkout (set BUGNAV_DATA)")
    assert (d / "movingai" / "arena.map").is_file()


# ----------------------------------------------------------------------------- big YAML scene files


def test_big_yaml_scene_reads_fast_and_the_same(tmp_path, monkeypatch):
    from bugnav.io import scene_file
    from bugnav.io.yaml_load import load_yaml

    rng = np.random.default_rng(4)
    grid = rng.random((160, 160)) < 0.15
    grid[0, 0] = grid[-1, -1] = False
    obs = grid_to_obstacles(grid, cell_size=0.05, origin=(-3.3, 1e-3))
    scene = Scene((0.025 - 3.3, 160 * 0.05 - 0.025 + 1e-3), (160 * 0.05 - 0.025 - 3.3, 0.025 + 1e-3), obs,
                  name="big", meta={"note": "x", "n": 3})
    p = tmp_path / "big.yaml"
    scene_file.save_scene(scene, p)
    text = p.read_text()
    assert len(text) > scene_file._FAST_MIN_CHARS
    fast = scene_file._fast_yaml(text)
    assert fast is not None and fast == load_yaml(text, "x")
    back = load_scene(p)
    assert back == scene and back.meta == scene.meta


@pytest.mark.parametrize("change, message", [
    ("017", "'017' has a leading zero"),
    ("NaN", "expected a number, got a string ('NaN')"),
    (".inf", "non-finite coordinate inf"),
    ("1:20", "'1:20' is a YAML 1.1 sexagesimal"),
])
def test_fast_yaml_gives_up_to_the_yaml_loader_on_anything_else(monkeypatch, change, message):
    from bugnav.io import scene_file

    monkeypatch.setattr(scene_file, "_FAST_MIN_CHARS", 0)
    good = "start: [0, 0]\ngoal: [10, 0]\nobstacles:\n- [[4.0, -1.0], [6.0, -1.0], [6.0, 1.0],\n  [4.0, 1.0]]\n"
    assert scene_file._fast_yaml(good) is not None
    assert parse_scene_text(good, "s.yaml").obstacles[0].shell[3] == (4.0, 1.0)
    bad = good.replace("[6.0, 1.0]", f"[6.0, {change}]")
    assert scene_file._fast_yaml(bad) is None
    with pytest.raises(SceneError, match=r"^s.yaml: obstacle 0: vertex 2: y: " + message.replace("(", r"\(")
                       .replace(")", r"\)")):
        parse_scene_text(bad, "s.yaml")
    others = (good.replace("- [[4.0", "- [[4.0  # c\n", 1), good + "---\n", good.replace("obstacles:", "obstacles: &a"))
    for other in others:
        assert scene_file._fast_yaml(other) is None


# ----------------------------------------------------------------------------- the adversarial review
# Each case below failed before its fix: a traceback, a hang, or a file silently read as something else.


def test_an_alias_cycle_is_one_line_not_a_recursion_error():
    for text in ("start: [0, 0]\ngoal: [1, 0]\nmeta: &m {self: *m}\n",  # RecursionError in plain()
                 "start: &s [0, *s]\ngoal: [1, 0]\n",
                 "start: [0, 0]\ngoal: [9, 0]\nobstacles: &o [[[4, -1], [6, -1], [6, 1]], *o]\n"):
        with pytest.raises(SceneError) as e:
            parse_scene_text(text, "c.yaml")
        assert one_line(e.value) == ("c.yaml: not valid YAML: an alias refers to the mapping or list that "
                                     "contains it (a cycle)")


def _alias_bomb(levels: int, width: int = 10, where: str = "meta") -> str:
    names = [f"l{i}" for i in range(levels)]
    rows = [f"  {names[0]}: &{names[0]} [{', '.join(['x'] * width)}]"]
    rows += [f"  {n}: &{n} [{', '.join(['*' + p] * width)}]" for p, n in zip(names, names[1:], strict=False)]
    return f"start: [0, 0]\ngoal: [1, 0]\n{where}:\n" + "\n".join(rows) + "\n"


def test_an_alias_bomb_is_refused_at_once():
    """10 levels of 10 aliases: 1e10 values in 11 lines (it ran for minutes, growing, before)."""
    with pytest.raises(SceneError) as e:
        returns_within(lambda: parse_scene_text(_alias_bomb(10), "b.yaml"), 10.0)
    assert "b.yaml: not valid YAML: its aliases expand 131 values to 12,345,679,018" in one_line(e.value)
    assert parse_scene_text(_alias_bomb(3), "ok.yaml").meta["l2"][0][0][0] == "x"  # 1,111 values: fine
    # an obstacle written once and reused by alias is fine too
    sc = parse_scene_text(f"start: [0, 0]\ngoal: [20, 0]\nobstacles: [&a {SQUARE}]\nmeta: {{again: *a}}\n", "a.yaml")
    assert len(sc.obstacles) == 1


@pytest.mark.parametrize("tag, text", [("!!set", "!!set {0, 1}"), ("!!omap", "!!omap [{a: 0}, {b: 1}]"),
                                       ("!!pairs", "!!pairs [{a: 0}, {b: 1}]")])
def test_yaml_set_omap_and_pairs_are_not_scene_data(tag, text):
    """`start: !!set {0, 1}` was read as the point (0, 1); JSON has no such types."""
    for where in (f"start: {text}\ngoal: [1, 0]\n", f"start: [0, 0]\ngoal: [1, 0]\nmeta: {{x: {text}}}\n"):
        with pytest.raises(SceneError) as e:
            parse_scene_text(where, "t.yaml")
        assert "t.yaml: not valid YAML: line " in one_line(e.value)
        assert f"tag '{tag}' is not allowed" in str(e.value)


@pytest.mark.parametrize("word, value", [("yes", "true"), ("No", "false"), ("on", "true"), ("OFF", "false")])
def test_yaml_11_booleans_are_refused_where_a_boolean_belongs(tmp_path, word, value):
    """`reachable: yes` was read as true (YAML 1.1); in YAML 1.2 (JSON's reading) it is a string."""
    why = f"{word!r} is a YAML 1.1 boolean ({value} in YAML 1.1, a string in YAML 1.2)"
    with pytest.raises(SceneError) as e:
        parse_scene_text(f"start: [0, 0]\ngoal: [1, 0]\nmeta: {{reachable: {word}}}\n", "r.yaml")
    assert one_line(e.value) == f"r.yaml: meta.reachable must be true or false: {why}"
    sc = parse_scene_text(f"name: {word}\nstart: [0, 0]\ngoal: [1, 0]\nmeta: {{flag: {word}, r: true}}\n", "n.yaml")
    assert sc.name == word and sc.meta == {"flag": word, "r": True}  # a string where strings are allowed
    (tmp_path / "m.map").write_text("type octile\nheight 2\nwidth 2\nmap\n..\n..\n")
    (tmp_path / "s.yaml").write_text(f"map: m.map\nframe: {word}\nstart: [0.5, 0.5]\ngoal: [1.5, 1.5]\n")
    with pytest.raises(SceneError) as e:
        load_scene(tmp_path / "s.yaml")
    assert one_line(e.value) == f"{tmp_path / 's.yaml'}: frame: expected true or false: {why}"
    Image.fromarray(np.full((4, 4), 254, np.uint8)).save(tmp_path / "f.png")
    y = map_yaml(tmp_path, "f.png")
    y.write_text(y.read_text().replace("negate: 0", f"negate: {word}"))
    with pytest.raises(SceneError, match=rf"'negate' must be 0, 1, true or false, got '{word}'"):
        rosmap.load_ros_map(y)


def test_control_characters_in_a_name_or_description_are_refused():
    """A name is printed in every summary and table: an escape sequence there drove the terminal."""
    with pytest.raises(SceneError) as e:
        parse_scene_text('name: "a\\x1b[31mred"\nstart: [0, 0]\ngoal: [1, 0]\n', "e.yaml")
    assert one_line(e.value).startswith("e.yaml: name: control character U+001B at position 1")
    with pytest.raises(SceneError, match=r"name: control character U\+000A at position 1"):
        parse_scene_text('name: "a\\nb"\nstart: [0, 0]\ngoal: [1, 0]\n', "e.yaml")
    with pytest.raises(SceneError, match=r"meta.description: control character U\+009B at position 1"):
        parse_scene_text('start: [0, 0]\ngoal: [1, 0]\nmeta: {description: "a\\x9bb"}\n', "e.yaml")
    sc = parse_scene_text('name: "Zoë – 1"\nstart: [0, 0]\ngoal: [1, 0]\nmeta: {description: "two\\nlines\\t"}\n',
                          "e.yaml")
    assert sc.name == "Zoë – 1"


@pytest.mark.parametrize("field, value, message", [
    ("origin", "[1e300, 0, 0]", "reaches coordinate 1e+300, outside the supported range |x|, |y| <= 1e+50"),
    ("resolution", "1e300", "reaches coordinate 5.66e+300, outside the supported range"),
    ("resolution", "1e-300", "'resolution' 1e-300 is too fine for a map of extent 5.66e-300 m"),
    ("origin", "[1e13, 0, 0]", "'origin' [1e+13, 0] is too far from the origin for a map of extent 0.283 m"),
])
def test_ros_maps_outside_the_supported_range_are_one_line(tmp_path, field, value, message):
    """These were a GEOSException (inf coordinates) or an AssertionError from the grid tracer."""
    Image.fromarray(np.full((4, 4), 254, np.uint8)).save(tmp_path / "f.png")
    text = map_yaml(tmp_path, "f.png").read_text()
    text = "\n".join(f"{field}: {value}" if ln.startswith(f"{field}:") else ln for ln in text.splitlines())
    (tmp_path / "m.yaml").write_text(text + "\n")
    with pytest.raises(SceneError) as e:
        rosmap.load_ros_map(tmp_path / "m.yaml")
    assert one_line(e.value).startswith(f"{tmp_path / 'm.yaml'}: ") and message in str(e.value)
    r = run_cli("import", "ros", str(tmp_path / "m.yaml"), "--start", "0.01", "0.01", "--goal", "0.1", "0.1",
                "-o", str(tmp_path / "o.yaml"))
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and r.stderr.startswith("error: ") and message in r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "o.yaml").exists()


def test_map_references_name_the_scene_file_and_the_item(tmp_path):
    """`map: .` or `map: /dev/null` named only the map path; a missing image named only the image."""
    for target, why in ((".", f"{tmp_path}/.: is a directory"),
                        (os.devnull, f"{os.devnull}: is a character device"),
                        ("s.yaml", f"{tmp_path / 's.yaml'} is this file itself")):
        (tmp_path / "s.yaml").write_text(f"map: {target}\nstart: [0, 0]\ngoal: [1, 0]\n")
        with pytest.raises(SceneError) as e:
            load_scene(tmp_path / "s.yaml")
        assert one_line(e.value).startswith(f"{tmp_path / 's.yaml'}: map: {why}"), str(e.value)
    map_yaml(tmp_path, "gone.png")
    with pytest.raises(SceneError) as e:
        rosmap.load_ros_map(tmp_path / "m.yaml")
    assert one_line(e.value) == f"{tmp_path / 'm.yaml'}: image: {tmp_path / 'gone.png'}: no such file"


# ------------------------------------------------------------------ the newcomer/adversary review (round 3)
@pytest.mark.parametrize("meta, message", [
    ("[" * 900 + "1" + "]" * 900, "meta.k[0]: nested more than 64 levels deep"),  # was a RecursionError traceback
    ('"\\ud800"', "meta.k: a lone surrogate U+D800 at position 0"),  # was a bare UnicodeEncodeError later
    ('{"a": ["x\\udfff"]}', "meta.k.a: a lone surrogate U+DFFF at position 1"),
])
def test_free_form_meta_is_bounded_and_text(tmp_path, meta, message):
    for head in ('"start": [0, 0], "goal": [1, 1]', '"map": "m.map", "start": [0.5, 0.5], "goal": [1.5, 0.5]'):
        body = "{" + head + ', "meta": {"k": ' + meta + "}}"
        (tmp_path / "m.map").write_text("type octile\nheight 1\nwidth 2\nmap\n..\n")
        p = tmp_path / "s.json"
        p.write_text(body)
        with pytest.raises(SceneError) as e:
            load_scene(p)
        assert one_line(e.value).startswith(f"{p}: ") and message in str(e.value), str(e.value)
    assert len(str(e.value)) < 300  # the item is named, not a path of 900 indices


def test_a_lone_surrogate_in_a_name_is_refused_not_crashing_every_later_write(tmp_path):
    """`"name": "\\ud800"` loaded; then `bugnav run` failed with `error: 'utf-8' codec can't encode ...`
    (no file named) and `bugnav bench` stopped the whole sweep on it."""
    p = tmp_path / "s.json"
    p.write_text('{"name": "a\\ud800", "start": [0, 0], "goal": [1, 1]}')
    with pytest.raises(SceneError, match=r"s\.json: name: control character U\+D800 at position 1 \(a lone surrogate"):
        load_scene(p)
    r = run_cli("bench", str(p), "-p", "bug2", "-j", "1", "--no-progress", "-o", str(tmp_path / "r.jsonl"))
    assert r.returncode == 0, r.stderr  # the sweep goes on: the file's runs are `invalid scene`
    assert "invalid scene" in (tmp_path / "r.jsonl").read_text() and "U+D800" in (tmp_path / "r.jsonl").read_text()


# --- the benchmark scripts' arguments ---
BENCH = Path(__file__).resolve().parents[1] / "benchmarks"  # scripts: usage errors (exit 2), no traceback

CASES = [
    ("bench_core.py", ["--repeat", "0"], "--repeat"),
    ("bench_core.py", ["--only", "nosuch"], "--only"),
    ("bench_sweep.py", ["--count", "0"], "--count"),
    ("bench_cold.py", ["--processes", "0"], "--processes"),
    ("bench_peer_maps.py", ["--timeout", "-1"], "--timeout"),
    ("bench_maps.py", ["--repeat", "-3"], "--repeat"),
    ("check_vehicle_families.py", ["--count", "0"], "--count"),
    ("check_vehicle_families.py", ["--planners", "bug9"], "--planners"),
    ("check_vehicle_families.py", ["--families", "gapp"], "--families"),
]


@pytest.mark.parametrize("script,args,option", CASES, ids=[f"{c[0]} {' '.join(c[1])}" for c in CASES])
def test_a_bad_argument_is_a_usage_error_naming_the_option(script, args, option):
    p = subprocess.run([sys.executable, str(BENCH / script), *args], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, (p.stdout, p.stderr)
    assert "Traceback" not in p.stderr and p.stdout == ""
    last = p.stderr.strip().splitlines()[-1]
    assert last.startswith(f"{script}: error:") and option in last, last


# ----------------------------------------------------------------- paths that cannot be used


def _cli(*args):
    from tests.cli.invoke import _cli as invoke

    return invoke(*args)


def _path_commands(p, tmp_path):
    """Every command that reads a path the user gives: (kind, argv), kind the key of its message."""
    out = tmp_path / "out"
    return [
        ("bench movingai", ["bench", f"movingai:{p}", "-o", out / "r.jsonl"]),
        ("bench", ["bench", str(p), "-o", out / "r.jsonl"]), ("bench", ["bench", f"s=dir:{p}", "-o", out / "r.jsonl"]),
        ("run", ["run", p, "-p", "bug2"]), ("validate", ["validate", p]), ("show", ["show", p, "-o", out / "x.png"]),
        ("animate", ["animate", p, "-p", "bug2", "-o", out / "x.gif"]),
        ("view", ["view", p, "-p", "bug2", "-o", out / "x.html"]),
        ("import", ["import", "movingai", p, "-o", out / "m"]),
        ("import", ["import", "ros", p, "--start", "0", "0", "--goal", "1", "1", "-o", out / "o.yaml"]),
        ("report", ["report", p, "-o", out / "rep"]),
        ("serve", ["serve", p, "--root", tmp_path, "--port", "1"]),  # refused before it binds
    ]


@pytest.mark.skipif(not hasattr(os, "symlink"), reason="no symbolic links")
@pytest.mark.parametrize("kind", ["loop", "dangling", "directory"])
def test_every_path_taking_command_says_what_is_wrong_with_the_path(tmp_path, kind):
    """A symlink loop is 'cannot be resolved: symlink loop' (it was 'does not exist' / 'no such
    file'), a link to nothing says so, a folder where a file belongs is 'a directory' / 'a folder';
    one line, exit 2, nothing written."""
    if kind == "loop":
        p = tmp_path / "loop1.map"
        os.symlink(tmp_path / "loop2.map", p)
        os.symlink(p, tmp_path / "loop2.map")
        want = {"*": "cannot be resolved: symlink loop"}
    elif kind == "dangling":
        p = tmp_path / "gone.yaml"
        os.symlink(tmp_path / "nothing", p)
        want = {"*": f"is a broken symbolic link (to '{tmp_path / 'nothing'}', which does not exist)"}
    else:
        p = tmp_path / "folder.yaml"
        p.mkdir()
        # for bench a folder is a directory suite or a folder of maps: this one has no scene files, no maps
        want = {"*": "is a directory, not a", "report": "is a folder, not a results file",
                "bench movingai": "no .map files in", "bench": "no scene files (*.yaml, *.yml, *.json) in"}
    for key, argv in _path_commands(p, tmp_path):
        res = _cli(*argv)
        assert res.exit_code == 2, (argv, res.output)
        assert res.stderr.count("\n") == 1 and res.stderr.startswith("error: "), (argv, res.stderr)
        shown = p.name if key == "serve" else str(p)  # serve names a file by its path in the served folder
        assert want.get(key, want["*"]) in res.stderr and shown in res.stderr, (argv, res.stderr)
        assert "does not exist" not in res.stderr.replace("which does not exist", ""), (argv, res.stderr)
        assert not (tmp_path / "out").exists() or not any((tmp_path / "out").rglob("*.*")), argv


def test_a_file_without_read_permission_is_one_line_naming_it(tmp_path, monkeypatch):
    """chmod 000 (real when not root; as root, where every file is readable, the refusal is mocked at
    os.open, where the kernel would refuse it)."""
    import errno

    scene = tmp_path / "locked.yaml"
    scene.write_text(f"start: [0, 0]\ngoal: [10, 0]\nobstacles: [{SQUARE}]\n")
    results = tmp_path / "r.jsonl"
    results.write_text('{"key": "k", "suite": "s", "scene": "x", "planner": "bug2", "outcome": "reached"}\n')
    scene.chmod(0)
    results.chmod(0)
    if os.geteuid() == 0:
        real_open = os.open

        def refusing_open(path, flags, *args, **kw):
            if os.fspath(path) in (str(scene), str(results)) and not flags & (os.O_WRONLY | os.O_RDWR):
                raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), os.fspath(path))
            return real_open(path, flags, *args, **kw)

        monkeypatch.setattr(os, "open", refusing_open)  # how bugnav opens the files a user names
        import builtins
        import io

        real_builtin_open = builtins.open

        def refusing_builtin_open(file, mode="r", *args, **kw):
            if isinstance(file, str | os.PathLike) and os.fspath(file) in (str(scene), str(results)) \
                    and not any(c in mode for c in "wa+"):
                raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), os.fspath(file))
            return real_builtin_open(file, mode, *args, **kw)

        monkeypatch.setattr(builtins, "open", refusing_builtin_open)
        monkeypatch.setattr(io, "open", refusing_builtin_open)  # Path.read_bytes
    try:
        for argv, want in ((["validate", scene], f"error: {scene}: cannot open the scene file (Permission denied)"),
                           (["run", scene, "-p", "bug2"], f"error: {scene}: cannot open the scene file "
                                                          "(Permission denied)"),
                           (["report", results, "-o", tmp_path / "rep"], f"error: {results}: Permission denied")):
            res = _cli(*argv)
            assert res.exit_code == 2, (argv, res.output)
            assert res.stderr == want + "\n", (argv, res.stderr)
    finally:
        scene.chmod(0o644)
        results.chmod(0o644)


@needs_fifo
def test_bench_on_a_folder_with_a_fifo_and_a_folder_named_like_scenes_warns_and_never_hangs(tmp_path):
    d = tmp_path / "scenes"
    d.mkdir()
    (d / "ok.yaml").write_text(f"start: [0, 0]\ngoal: [10, 0]\nobstacles: [{SQUARE}]\n")
    (d / "sub.yaml").mkdir()
    os.mkfifo(d / "pipe.yaml")
    out = tmp_path / "r.jsonl"
    res = run_cli("bench", str(d), "-p", "bug2", "-j", "1", "--no-progress", "-o", str(out), timeout=120)
    assert res.returncode == 0, res.stderr
    notes = [line for line in res.stderr.splitlines() if "skipped" in line]
    assert notes == [f"note: suite '{d}': skipped {d}/pipe.yaml: is a FIFO (named pipe), not a scene file "
                     "(not opened)",
                     f"note: suite '{d}': skipped {d}/sub.yaml: is a directory, not a scene file"], res.stderr
    assert "1 runs planned" in res.stdout and len(out.read_text().splitlines()) == 1
    (d / "ok.yaml").unlink()  # nothing left but the FIFO and the folder: one error line, exit 2
    res = run_cli("bench", str(d), "-p", "bug2", "-o", str(tmp_path / "r2.jsonl"), timeout=120)
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and "skipped 2: " in res.stderr, res.stderr


# the scripts of benchmarks/ whose parser is benchmarks/common.ArgumentParser (every one that takes arguments)
ONE_LINE_SCRIPTS = ["bench_animate.py", "bench_cold.py", "bench_core.py", "bench_cores.py", "bench_maps.py",
                    "bench_optimal.py", "bench_sweep.py",
                    "bench_peer_maps.py", "bench_plots.py", "bench_raycast.py", "bench_validate.py",
                    "bench_vehicle.py", "bench_vfhstar.py", "check_correctness.py", "check_vehicle_families.py",
                    "check_walled.py", "experiment_mbug_doc.py"]

_USAGE_PROBE = r"""
import contextlib, io, json, runpy, sys
out = []
for script, args in json.loads(sys.argv[1]):
    err = io.StringIO()
    sys.argv = [script, *args]
    code = None
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            runpy.run_path(script, run_name="__main__")
        except SystemExit as exc:
            code = exc.code
    out.append([code, err.getvalue()])
print(json.dumps(out))
"""


def test_every_owned_benchmark_script_s_usage_error_is_one_line():
    """A usage error of a benchmark script is one line, `prog: error: ... (see prog --help)`, exit 2:
    an unknown option, a missing value, a bad value of a typed option, the script's own ap.error()."""
    import json

    cases = [(s, ["--nosuch-option"]) for s in ONE_LINE_SCRIPTS]
    cases += [(s, a) for s, a, _ in CASES if s in ONE_LINE_SCRIPTS]
    cases += [("check_correctness.py", ["0"]), ("check_walled.py", ["-5"]), ("bench_cold.py", ["--processes"]),
              ("bench_vehicle.py", ["--nosuch", "--other"])]
    # counts and sizes that used to be any int (0 or -1 reached the measuring code: a traceback there)
    bad = [("bench_optimal.py", ["--runs", "0"], "--runs"), ("bench_optimal.py", ["--sizes", "5", "-1"], "--sizes"),
           ("bench_optimal.py", ["--queries", "-1"], "--queries"), ("bench_raycast.py", ["--edges", "0"], "--edges"),
           ("bench_cores.py", ["--work", "nan"], "--work"), ("bench_cores.py", ["--memory", "-1"], "--memory"),
           ("bench_animate.py", ["--max-frames", "0"], "--max-frames"), ("bench_maps.py", ["--gen", "0"], "--gen"),
           ("experiment_mbug_doc.py", ["--runs", "-1"], "--runs"), ("bench_validate.py", ["--max-n", "0"], "--max-n"),
           ("bench_vehicle.py", ["--repeat", "0"], "--repeat"), ("bench_vfhstar.py", ["--repeat", "x"], "--repeat"),
           ("bench_peer_maps.py", ["--queries", "0"], "--queries")]
    cases += [(s, a) for s, a, _ in bad]
    probe = subprocess.run([sys.executable, "-c", _USAGE_PROBE,
                            json.dumps([[str(BENCH / s), a] for s, a in cases])],
                           capture_output=True, text=True, timeout=300, cwd=str(BENCH))
    assert probe.returncode == 0, probe.stderr
    for (script, args), (code, err) in zip(cases, json.loads(probe.stdout), strict=True):
        assert code == 2, (script, args, code, err)
        assert err.count("\n") == 1 and "Traceback" not in err, (script, args, err)
        assert err.startswith(f"{script}: error: ") and err.endswith(f" (see {script} --help)\n"), (script, err)
    named = {(s, tuple(a)): o for s, a, o in bad}
    for (script, args), (_, err) in zip(cases, json.loads(probe.stdout), strict=True):
        if (script, tuple(args)) in named:
            assert f"argument {named[script, tuple(args)]}: " in err, err
