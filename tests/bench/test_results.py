"""bugnav.bench.results: run keys, the results file reader and writer."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from bugnav.bench import results as R
from bugnav.world.scene import Obstacle, Scene
from tests.bench.fake_backend import BOX, lines


def test_run_key_is_stable_and_canonical():
    sc = Scene((0, 0), (10, 0), [BOX], name="block")
    k = R.run_key(sc, "bug2", {"direction": "left"})
    # the exact value pins the canonical form: changing it silently would make every rerun redo all
    assert k == "c0e95f3eac12490a183e1c611aa4befb28f5ee3f5df6f15e07d28907704f883a"
    same = [
        R.run_key(Scene((0.0, -0.0), (10.0, 0.0), [Obstacle.of(BOX)], name="other", meta={"x": 1}),
                  "BUG2", {"direction": "left"}),
        R.run_key(sc, "bug2", dict([("direction", "left")])),
    ]
    assert all(s == k for s in same)
    different = [
        R.run_key(sc, "bug1", {"direction": "left"}),
        R.run_key(sc, "bug2", {"direction": "right"}),
        R.run_key(sc, "bug2", {"direction": "left", "R": 1}),
        R.run_key(Scene((0, 0), (10, 1e-12), [BOX]), "bug2", {"direction": "left"}),
        R.run_key(Scene((0, 0), (10, 0), [list(reversed(BOX))]), "bug2", {"direction": "left"}),
        R.run_key(Scene((0, 0), (10, 0), []), "bug2", {"direction": "left"}),
    ]
    assert len(set(different) | {k}) == len(different) + 1
    assert R.run_key(sc, "x", {"R": 1}) == R.run_key(sc, "x", {"R": 1.0})
    # the fast per-scene text is the canonical JSON of the whole key dict, byte for byte
    import hashlib

    ring = Obstacle(((0, 0), (9, -0.0), (9, 9), (0, 9)), (((1, 1), (2, 1), (2, 2)),))
    for scene in (sc, Scene((-0.0, 0.5), (3, 1e-300), [ring, Obstacle.circle((20, 20), 1)])):
        text = R.canonical_json({"v": R.KEY_VERSION, "scene": R.scene_content(scene), "planner": "bug2",
                                 "params": {"direction": "left", "R": float("inf")}})
        assert R.run_key(scene, "Bug2", {"R": float("inf"), "direction": "left"}) == \
            hashlib.sha256(text.encode()).hexdigest()
    assert R.canonical_json({"b": [float("inf"), -0.0, 2], "a": None}) == '{"a":null,"b":["inf",0.0,2.0]}'


def test_same_key_in_another_process():
    code = ("from bugnav.bench.results import run_key; from bugnav.world.scene import Scene;"
            f"print(run_key(Scene((0, 0), (10, 0), [{BOX!r}]), 'bug2', {{'direction': 'left'}}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONHASHSEED": "123"})
    assert out.stdout.strip() == R.run_key(Scene((0, 0), (10, 0), [BOX]), "bug2", {"direction": "left"})


def test_reader_skips_and_reports_malformed_lines(tmp_path):
    p = tmp_path / "r.jsonl"
    good = [json.dumps({"key": f"k{i}", "suite": "s", "scene": f"x{i}", "planner": "bug2", "outcome": "reached"})
            for i in range(3)]
    p.write_bytes("\n".join([good[0], "not json", json.dumps({"nokey": 1}), "[1, 2]", good[1], "",
                             good[0], good[2], '{"key": "k9", "sui'])
                  .encode() + b"")
    rf = R.read_results(p)
    assert [r["key"] for r in rf.records] == ["k0", "k1", "k2"]
    assert [n for n, _ in rf.malformed] == [2, 3, 4, 9]
    assert "torn last line" in rf.malformed[-1][1]
    assert rf.torn_tail and rf.duplicates == 1
    # binary garbage never crashes the reader
    p.write_bytes(b"\xff\xfe\x00garbage\n\x00\x01" + good[0].encode() + b"\n")
    rf = R.read_results(p)
    assert rf.records == [] and len(rf.malformed) == 2
    assert R.read_results(tmp_path / "absent.jsonl").records == []
    # JSON the parser gives up on with another error than a syntax error: a line nested deeper than
    # the stack (RecursionError: it crashed `bugnav report` with a traceback), an integer of 5000 digits
    p.write_text("[" * 100000 + "]" * 100000 + "\n" + '{"key": "k", "a": ' + "1" * 5000 + "}\n" + good[0] + "\n")
    rf = R.read_results(p)
    assert [r["key"] for r in rf.records] == ["k0"]
    assert rf.malformed == [(1, "not JSON that can be read (nested too deeply)"),
                            (2, "not JSON that can be read (Exceeds the limit (4300 digits) for integer string "
                                "conversion)")]


def _record(key, scene, suite="s", planner="bug2", outcome="reached"):
    """The smallest record the reader accepts (every field of REQUIRED_FIELDS)."""
    return {"key": key, "suite": suite, "scene": scene, "planner": planner, "outcome": outcome}


def test_a_line_without_a_records_fields_is_damaged_not_a_record(tmp_path):
    """A JSON object with a key but not the fields every record has (as `bugnav bench` writes them:
    jobs._head plus the outcome) is reported by line and field, never used (a line with only
    {"v": 1, "key": ...} used to become a suite of the report)."""
    from bugnav.bench.jobs import PlannedRun, died_record

    p = tmp_path / "r.jsonl"
    full = _record("k0", "x0")
    bad = [{"v": 1, "key": "k1"}, {**full, "key": "k2", "suite": None},
           {k: v for k, v in full.items() if k != "planner"},
           {**full, "key": "k4", "outcome": ""}, {**full, "key": "k5", "scene": ["a"]},
           {**full, "key": "k6", "scene_index": "3"}, {**full, "key": "k7", "label": 7},
           {**full, "key": "k8", "scene_index": True}]
    p.write_text("".join(json.dumps(r) + "\n" for r in [full, *bad]))
    rf = R.read_results(p)
    assert [r["key"] for r in rf.records] == ["k0"]
    assert rf.malformed == [(2, "missing field 'suite'"), (3, "field 'suite' must be a string, got null"),
                            (4, "missing field 'planner'"), (5, "field 'outcome' is empty"),
                            (6, "field 'scene' must be a string, got [\"a\"]"),
                            (7, "field 'scene_index' must be an integer, got \"3\""),
                            (8, "field 'label' must be a string, got 7"),
                            (9, "field 'scene_index' must be an integer, got true")]
    assert rf.notes("r.jsonl")[0] == ("r.jsonl: skipped 8 malformed line(s): 2, 3, 4, 5, 6, 7, 8, 9 "
                                      "(first: missing field 'suite')")
    # every record the sweep writes has the fields (tests/bench/test_runner.py reads whole sweeps back
    # with no malformed line), a run whose worker died too
    run = PlannedRun(suite="s", scene="x", group="g", scene_index=0, planner="bug2", label="bug2",
                     robot="point", complete=True, params={}, key="k")
    died = died_record(run, Scene((0, 0), (10, 0), [BOX]), None, "worker died")
    assert R._record_problem(died) == "" and set(R.REQUIRED_FIELDS) <= set(died)
    # a whole line is never cut away by the writer's tail repair, even one that is not a record
    p.write_text(json.dumps({"v": 1, "key": "k1"}))
    with R.ResultsWriter(p) as w:
        assert "newline" in w.note
    assert p.read_text() == json.dumps({"v": 1, "key": "k1"}) + "\n"


def test_writer_truncates_a_torn_tail_and_restores_a_lost_newline(tmp_path):
    p = tmp_path / "r.jsonl"
    rec = json.dumps(_record("a", "x"))
    p.write_text(rec + "\n" + '{"key": "b", "suite": "s", "sc')
    with R.ResultsWriter(p) as w:
        assert "torn" in w.note
        w.write([_record("c", "z")])
    assert lines(p) == [rec.encode(), json.dumps(_record("c", "z"), separators=(",", ":")).encode(), b""]
    p.write_text(rec)  # complete record, newline lost
    with R.ResultsWriter(p) as w:
        assert "newline" in w.note
        w.write([_record("d", "z")])
    assert [r["key"] for r in R.read_results(p).records] == ["a", "d"]
    p.write_text('{"key": "b", "sui')  # only a torn line: the file becomes empty
    with R.ResultsWriter(p) as w:
        pass
    assert p.read_bytes() == b""


def test_writer_lock_refuses_a_second_sweep(tmp_path):
    p = tmp_path / "r.jsonl"
    with R.ResultsWriter(p):
        with pytest.raises(R.ResultsError, match="another sweep"):
            R.ResultsWriter(p).open()
    with R.ResultsWriter(p):  # released on close
        pass


def _jsonable_reference(obj):
    """jsonable as it was written before its fast paths (the oracle)."""
    import math
    from collections.abc import Mapping

    if obj is None or isinstance(obj, bool | str | int):
        return obj
    if isinstance(obj, float):
        return R._canon(obj) if not math.isfinite(obj) else obj
    if isinstance(obj, Mapping):
        return {str(k): _jsonable_reference(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable_reference(v) for v in obj]
    if hasattr(obj, "item") and callable(obj.item):
        return _jsonable_reference(obj.item())
    return str(obj)


def test_jsonable_fast_paths_change_nothing():
    """Records' data through jsonable's fast paths (exact dicts, lists, floats) is what the general
    path gave: non-finite floats, -0.0, tuples, non-string keys (True, None, 3), numpy scalars, str
    and int subclasses, other mappings, objects."""
    import collections
    import enum
    import json

    import numpy as np
    from hypothesis import given, settings
    from hypothesis import strategies as st

    class Kind(enum.StrEnum):
        A = "a"

    class Obj:
        def __str__(self):
            return "an object"

    leaves = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=True, allow_infinity=True),
                       st.text(max_size=4), st.just(Kind.A), st.just(np.float64(2.5)), st.just(np.int64(-3)),
                       st.just(np.float64("inf")), st.just(float("-0.0")), st.just(Obj()))
    keys = st.one_of(st.text(max_size=3), st.integers(), st.booleans(), st.none(), st.floats(allow_nan=False))
    data = st.recursive(leaves, lambda ch: st.one_of(
        st.lists(ch, max_size=4), st.lists(ch, max_size=3).map(tuple),
        st.dictionaries(keys, ch, max_size=4),
        st.dictionaries(st.text(max_size=3), ch, max_size=3).map(collections.OrderedDict)), max_leaves=20)

    @settings(max_examples=300, deadline=None)
    @given(data)
    def check(x):
        got, want = R.jsonable(x), _jsonable_reference(x)
        dump = lambda v: json.dumps(v, ensure_ascii=False, allow_nan=False, separators=(",", ":"))  # noqa: E731
        assert dump(got) == dump(want)

    check()


def test_display_text_escapes_every_control_character_and_keeps_printable_text():
    import unicodedata

    from hypothesis import given, settings
    from hypothesis import strategies as st

    assert R.display_text("a\x1b[31mb\nc\r\x00d\te\x7f\x85") == "a\\x1b[31mb\\nc\\r\\x00d\\te\\x7f\\x85"
    assert R.display_text("\u2028\u2029\u202e\u2066\ud800") == "\\u2028\\u2029\\u202e\\u2066\\ud800"
    assert R.display_text("maze-3 ü 中 ✓ a\u00a0b \u200d|`$") == "maze-3 ü 中 ✓ a\u00a0b \u200d|`$"
    assert R.display_text(None) == "None" and R.display_text(7) == "7"

    def unsafe(ch):
        return unicodedata.category(ch) in ("Cc", "Cs", "Zl", "Zp") or ord(ch) in R._BIDI_CONTROLS

    @settings(max_examples=300, deadline=None)
    @given(st.text(st.one_of(st.characters(), st.sampled_from("\x1b\n\r\x00\u2028\u202e\ud800\x85")),
                   max_size=30))
    def check(text):
        out = R.display_text(text)
        assert not any(unsafe(c) for c in out)
        assert "\n" not in out and "\r" not in out and "\x1b" not in out
        if not any(unsafe(c) for c in text):
            assert out == text  # only what is unsafe changes
        assert R.display_text(out) == out  # idempotent: escaping twice changes nothing more

    check()
