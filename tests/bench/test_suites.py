"""bugnav.bench.suites: suite specs and their errors."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from bugnav.bench.suites import NAMED_SUITES, SuiteError, resolve_suite, spread_indices
from bugnav.errors import SceneError

ROOT = Path(__file__).resolve().parents[2]


def test_suite_specs(tmp_path):
    mapfile = tmp_path / "m.map"
    mapfile.write_text("type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n")
    scen = ["version 1"] + [f"0\tm.map\t4\t3\t{x}\t0\t{3 - x}\t2\t3.0" for x in range(4)] + \
           [f"1\tm.map\t4\t3\t0\t{y}\t3\t{2 - y}\t3.0" for y in range(3)]
    (tmp_path / "m.map.scen").write_text("\n".join(scen) + "\n")
    s = resolve_suite(f"mine=movingai:{mapfile}:limit=3")
    assert s.name == "mine" and len(s) == 3 and s.groups() == {"movingai:m": 3}
    assert [x.scene.meta["scen_line"] for x in s.scenes] == [3, 5, 7]  # spread: indices 1, 3, 5 of 7
    assert spread_indices(7, 3) == [1, 3, 5] and spread_indices(2, 5) == [0, 1]
    both = resolve_suite(f"movingai:{mapfile}:limit=2+movingai:{tmp_path}:limit=2:maps=m")
    assert both.name == f"movingai:{mapfile}:limit=2+movingai:{tmp_path}:limit=2:maps=m"
    assert len({x.name for x in both.scenes}) == 4  # duplicates renamed apart
    skipped = resolve_suite(f"movingai:{tmp_path}:limit=1+movingai:{tmp_path}/absent:missing=skip")
    assert len(skipped) == 1 and "not found" in skipped.notes[0]
    os.environ.setdefault("BUGNAV_DATA", str(ROOT.parent / "shared" / "data"))
    assert "default" in NAMED_SUITES


def test_scene_file_suites(tmp_path):
    d = tmp_path / "scenes"
    d.mkdir()
    (d / "b.yaml").write_text("name: bee\nstart: [0, 0]\ngoal: [10, 0]\n"
                              "obstacles:\n  - [[4, -1], [6, -1], [6, 1]]\n")
    (d / "a.json").write_text('{"name": "ay", "start": [0, 0], "goal": [5, 5], "obstacles": []}')
    (d / "notes.txt").write_text("not a scene")
    s = resolve_suite(f"dir:{d}")
    assert [x.name for x in s.scenes] == ["ay", "bee"] and s.groups() == {f"dir:{d}": 2}
    assert s.scenes[1].scene.goal == (10.0, 0.0)
    one = resolve_suite(f"x={d}/b.yaml+{d}/b.yaml")
    assert one.name == "x"
    assert [x.name for x in one.scenes] == [f"dir:{d}/b.yaml/bee", f"dir:{d}/b.yaml/bee~2"]
    (d / "c.yaml").write_text("name: bad\nstart: [0, 0]\ngoal: [1, 1]\nobstacles:\n  - [[0, 0], [1, 0]]\n")
    s = resolve_suite(str(d))  # named without loading: the workers load (and validate) the files
    assert [x.name for x in s.scenes] == ["ay", "bee", "bad"]
    with pytest.raises(SceneError, match="c.yaml: obstacle 0: fewer than 3 distinct vertices"):
        _ = s.scenes[2].scene
    from bugnav.bench import results as R
    from bugnav.bench.runner import run_sweep
    from tests.bench.fake_backend import FAKE_NAME

    for jobs in (1, 2):
        out = tmp_path / f"r{jobs}.jsonl"
        st = run_sweep([s], out, planners="walker", jobs=jobs, backend=FAKE_NAME)
        assert st.computed == 3 and st.failed == 1
        bad = next(r for r in R.read_results(out).records if r["scene"] == "bad")
        assert bad["outcome"] == "failed" and bad["invalid_scene"] is True and bad["D"] is None
        assert bad["reason"].startswith(f"invalid scene: {d / 'c.yaml'}: obstacle 0: fewer than 3")
        # fixed: the file's content is new, so its run is redone; the others are skipped
        (d / "c.yaml").write_text("name: bad\nstart: [0, 0]\ngoal: [1, 1]\nobstacles: []\n")
        st = run_sweep([resolve_suite(str(d))], out, planners="walker", jobs=jobs, backend=FAKE_NAME)
        assert (st.skipped, st.computed, st.failed) == (2, 1, 0)
        (d / "c.yaml").write_text("name: bad\nstart: [0, 0]\ngoal: [1, 1]\nobstacles:\n  - [[0, 0], [1, 0]]\n")


def _within(fn, seconds=20.0):
    """``fn()`` in a thread; fail instead of hanging (opening a FIFO for reading waits forever)."""
    from tests.test_hostile_input import returns_within

    return returns_within(fn, seconds)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_folder_suite_names_every_entry_it_skips_and_never_opens_a_fifo(tmp_path):
    """Entries named like scene files (or maps) that are not regular files are skipped with one note
    each naming the entry and what it is (they were skipped silently): a folder, a FIFO (never
    opened), a symlink loop, a broken link; the regular files are the suite."""
    d = tmp_path / "scenes"
    d.mkdir()
    (d / "a.yaml").write_text("name: ay\nstart: [0, 0]\ngoal: [5, 5]\n")
    (d / "folder.yaml").mkdir()
    os.mkfifo(d / "pipe.json")
    os.symlink(d / "loop2.yml", d / "loop1.yml")
    os.symlink(d / "loop1.yml", d / "loop2.yml")
    os.symlink(d / "nothing.yaml", d / "link.yaml")
    (d / "notes.txt").mkdir()  # not named like a scene file: not mentioned
    s = _within(lambda: resolve_suite(f"s=dir:{d}"))
    assert [x.name for x in s.scenes] == ["ay"]
    assert list(s.notes) == [
        f"suite 's=dir:{d}': skipped {d}/folder.yaml: is a directory, not a scene file",
        f"suite 's=dir:{d}': skipped {d}/link.yaml: is a broken symbolic link (to '{d}/nothing.yaml', which "
        "does not exist)",
        f"suite 's=dir:{d}': skipped {d}/loop1.yml: cannot be resolved: symlink loop",
        f"suite 's=dir:{d}': skipped {d}/loop2.yml: cannot be resolved: symlink loop",
        f"suite 's=dir:{d}': skipped {d}/pipe.json: is a FIFO (named pipe), not a scene file (not opened)",
    ]
    (d / "a.yaml").unlink()
    with pytest.raises(SuiteError) as e:
        _within(lambda: resolve_suite(str(d)))
    assert str(e.value) == (f"suite '{d}': no scene files (*.yaml, *.yml, *.json) in {d} (skipped 5: "
                            f"{d}/folder.yaml: is a directory, not a scene file ...)")
    # a folder of MovingAI maps: the same
    m = tmp_path / "maps"
    m.mkdir()
    (m / "m.map").write_text("type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n")
    (m / "m.map.scen").write_text("version 1\n0\tm.map\t4\t3\t0\t0\t3\t2\t3.0\n")
    os.mkfifo(m / "p.map")
    (m / "sub.map").mkdir()
    s = _within(lambda: resolve_suite(f"movingai:{m}"))
    assert len(s) == 1 and list(s.notes) == [
        f"suite 'movingai:{m}': skipped {m}/p.map: is a FIFO (named pipe), not a map file (not opened)",
        f"suite 'movingai:{m}': skipped {m}/sub.map: is a directory, not a map file"]
    # maps= picks maps: the others are not mentioned; a picked one that is not a regular file is an error
    s = _within(lambda: resolve_suite(f"movingai:{m}:maps=m"))
    assert len(s) == 1 and s.notes == ()
    with pytest.raises(SuiteError) as e:
        _within(lambda: resolve_suite(f"movingai:{m}:maps=m,p"))
    assert str(e.value) == (f"suite 'movingai:{m}:maps=m,p': map {m}/p.map: is a FIFO (named pipe), not a map "
                            "file (not opened)")


@pytest.mark.parametrize("spec, message", [
    ("nope:x", "does not exist"),
    ("gen:", "needs a generator kind"),
    ("movingai:/no/such.map", "does not exist"),
    ("movingai:{tmp}/m.map:limit=zero", "limit='zero' is not an integer"),
    ("movingai:{tmp}/m.map:limit=3:bogus=1", "unknown option(s) for movingai: bogus"),
    ("movingai:{tmp}/m.map:oops", "m.map:oops does not exist"),  # a colon may be part of a path
    ("movingai:{tmp}/m.map:limit=1:oops", "'oops' is not KEY=VALUE"),
    ("builtin:x=1", "unknown option(s) for builtin: x"),
    ("gen:maze:seed=1:seed=2", "option 'seed' given twice"),
    ("builtin+", "empty source"),
    ("", "empty suite spec"),
    ("{tmp}", "no scene files"),
])
def test_bad_suite_specs(tmp_path, spec, message):
    (tmp_path / "m.map").write_text("type octile\nheight 1\nwidth 2\nmap\n..\n")
    (tmp_path / "m.map.scen").write_text("version 1\n0\tm.map\t2\t1\t0\t0\t1\t0\t1\n")
    with pytest.raises(SuiteError, match=message.replace("(", r"\(").replace(")", r"\)")):
        resolve_suite(spec.format(tmp=tmp_path))


def test_a_generator_option_nested_deeper_than_the_stack_is_a_suite_error():
    """`gen:maze:rows=[[[[...` (50 000 deep) was a RecursionError traceback from the option parser."""
    deep = "[" * 50000 + "]" * 50000
    with pytest.raises(SuiteError, match=r"^suite 'gen:maze:rows=\[\[\[") as e:
        resolve_suite(f"gen:maze:rows={deep}")
    assert "\n" not in str(e.value)
