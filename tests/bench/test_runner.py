"""bugnav.bench.runner: sweeps on the fake backend (tests/bench/fake_backend.py) and, on small scenes, with the
real planners: records, resume, directions and parameters, chunks, SIGKILL, executors."""

from __future__ import annotations

import json

import pytest

from bugnav.bench import results as R
from bugnav.bench.runner import (
    SweepError,
    make_chunks,
    parse_param_overrides,
    plan_sweep,
    run_sweep,
    select_planners,
)
from bugnav.bench.stats import summarize
from bugnav.bench.suites import Suite, SuiteScene
from bugnav.world.scene import Scene
from tests.bench.fake_backend import BOX, FAKE, FAKE_NAME, fake_suite
from tests.planner_lists import REG

TIMING = ("wall_time", "truth_time")


def test_sweep_records_and_resume_inline(tmp_path):
    out = tmp_path / "r.jsonl"
    suite = fake_suite(n=4, **{"2": {"reachable": False}})
    st = run_sweep([suite], out, planners="walker,greedy", jobs=1, backend=FAKE_NAME)
    assert (st.planned, st.computed, st.skipped, st.failed) == (8, 8, 0, 2)
    recs = {(r["scene"], r["planner"]): r for r in R.read_results(out).records}
    w0 = recs[("sc0", "walker")]
    assert w0["outcome"] == "reached" and w0["path_length"] == 15.0 and w0["optimal_length"] == 10.0
    assert w0["ratio"] == 1.5 and w0["reachable"] is True
    assert w0["params"] == {"direction": "left", "gain": 1.0}
    assert w0["label"] == "walker" and w0["robot"] == "point" and w0["complete"] is True
    assert "path" not in w0 and w0["key"] == R.run_key(suite.scenes[0].scene, "walker", w0["params"])
    w2 = recs[("sc2", "walker")]
    assert w2["outcome"] == "unreachable" and w2["optimal_length"] is None and w2["ratio"] is None
    assert recs[("sc1", "greedy")]["outcome"] == "failed" and recs[("sc1", "greedy")]["ratio"] is None
    # rerun: nothing to do
    st2 = run_sweep([suite], out, planners="walker,greedy", jobs=1, backend=FAKE_NAME)
    assert (st2.skipped, st2.computed) == (8, 0)
    # tear the last line: exactly that run is redone
    data = out.read_bytes()
    out.write_bytes(data[: len(data) - 20])
    torn_key = json.loads(data.split(b"\n")[-2])["key"]
    assert R.read_results(out).torn_tail
    st3 = run_sweep([suite], out, planners="walker,greedy", jobs=1, backend=FAKE_NAME, keep_paths=True)
    assert (st3.skipped, st3.computed) == (7, 1) and any("torn" in n for n in st3.notes)
    rf = R.read_results(out)
    assert not rf.malformed and not rf.torn_tail and rf.duplicates == 0 and len(rf.records) == 8
    redone = next(r for r in rf.records if r["key"] == torn_key)
    assert redone["path"] == [[0.0, 0.0], [redone["path"][1][0], 0.0]]


def test_directions_params_and_vehicle_seed(tmp_path):
    reg = FAKE.registry()
    suite = fake_suite(n=2)
    plan = plan_sweep([suite], reg, ["walker", "greedy", "car"], directions="both",
                      params=parse_param_overrides(["gain=2"]), seed=3)
    labels = [r.label for r in plan[0].runs]
    assert labels == ["walker[gain=2]", "walker[direction=right,gain=2]", "greedy", "car[seed=3]"]
    assert [dict(r.params) for r in plan[0].runs][3] == {"seed": 3}
    assert len({r.key for j in plan for r in j.runs}) == 8
    out = tmp_path / "r.jsonl"
    run_sweep([suite], out, planners="all", directions="right", jobs=1, backend=FAKE_NAME)
    recs = {(r["scene"], r["label"]): r for r in R.read_results(out).records}
    assert recs[("sc0", "walker[direction=right]")]["ratio"] == 2.0
    assert recs[("sc1", "car")]["path_length"] == 11.0 and recs[("sc1", "car")]["params"] == {"seed": 0}
    with pytest.raises(SweepError, match="no parameter 'speed'"):
        plan_sweep([suite], reg, ["walker"], params=parse_param_overrides(["walker.speed=1"]))
    with pytest.raises(SweepError, match="no planner in this sweep has a parameter 'seed'"):
        plan_sweep([suite], reg, ["walker", "car"], params=parse_param_overrides(["seed=1"]))
    with pytest.raises(SweepError, match="not in this sweep"):
        plan_sweep([suite], reg, ["walker"], params=parse_param_overrides(["greedy.x=1"]))
    with pytest.raises(SweepError, match="unknown planner 'nope'"):
        select_planners(reg, "walker,nope")
    assert select_planners(reg, "vehicle") == ["car"]
    assert select_planners(reg, "point") == ["walker", "greedy"]
    with pytest.raises(SweepError, match="directions"):
        plan_sweep([suite], reg, ["walker"], directions="up")


def test_same_scene_in_two_suites_is_computed_once(tmp_path):
    out = tmp_path / "r.jsonl"
    a, b = fake_suite("a", n=3), fake_suite("b", n=2)
    st = run_sweep([a, b], out, planners="walker", jobs=1, backend=FAKE_NAME)
    assert (st.planned, st.computed, st.copied) == (5, 3, 2)
    st = run_sweep([fake_suite("c", n=3)], out, planners="walker", jobs=1, backend=FAKE_NAME)
    assert (st.computed, st.copied) == (0, 3)
    rf = R.read_results(out)
    assert len(rf.records) == 8 and len(rf.keys()) == 3
    by = summarize(rf.records)
    assert [by[s].planners["walker"].runs for s in "abc"] == [3, 2, 3]


def test_copies_under_other_suites_are_the_same_lines_from_worker_processes(tmp_path):
    # the workers encode their records (EncodedRecord); a copy for another suite is decoded from that
    # line and relabelled: the file must be what one process writes, copies and NaN fields included
    outs = {}
    for jobs in (1, 2):
        out = tmp_path / f"j{jobs}.jsonl"
        st = run_sweep([fake_suite("a", n=3), fake_suite("b", n=2)], out, planners="walker,greedy", jobs=jobs,
                       backend=FAKE_NAME)
        assert (st.planned, st.computed, st.copied) == (10, 6, 4)
        outs[jobs] = R.read_results(out).records
    assert _strip(outs[1]) == _strip(outs[2])
    copies = [r for r in outs[2] if r.get("copied_from")]
    assert len(copies) == 4 and {r["suite"] for r in copies} == {"b"}
    assert all(r["copied_from"][0] == "a" for r in copies)


def test_invalid_scene_and_raising_planner_are_recorded_not_fatal(tmp_path):
    out = tmp_path / "r.jsonl"
    suite = fake_suite(n=3, **{"0": {"invalid": True}, "1": {"explode": True}})
    st = run_sweep([suite], out, planners="walker,greedy", jobs=2, backend=FAKE_NAME)
    assert st.computed == 6 and st.errors == 1
    recs = {(r["scene"], r["planner"]): r for r in R.read_results(out).records}
    assert recs[("sc0", "walker")]["outcome"] == "failed"
    assert recs[("sc0", "walker")]["reason"] == "invalid scene: scene 'sc0': marked invalid"
    boom = recs[("sc1", "greedy")]
    assert boom["outcome"] == "failed" and boom["reason"] == "error: RuntimeError: boom" and boom["error"]
    assert recs[("sc1", "walker")]["outcome"] == "reached"


def test_chunks_keep_scenes_whole_and_biggest_first():
    suite = fake_suite(n=9)
    plan = plan_sweep([suite], FAKE.registry(), ["walker", "greedy"])
    for chunks in (make_chunks(plan, 2), make_chunks(plan, 2, chunk_runs=3), make_chunks(plan, 64)):
        flat = [j for c in chunks for j in c]
        assert sorted(id(j) for j in flat) == sorted(id(j) for j in plan)
        assert flat[0].cost() == max(j.cost() for j in plan)
    assert [len(c) for c in make_chunks(plan, 2, chunk_runs=3)] == [2, 2, 2, 2, 1]




def test_default_chunks_shrink_to_single_scenes_at_the_end():
    # guided scheduling: the workers finish within about one scene of each other
    plan = plan_sweep([fake_suite(n=200)], FAKE.registry(), ["walker", "greedy"])
    total = sum(j.cost() for j in plan)
    for workers in (1, 2, 4):
        chunks = make_chunks(plan, workers)
        sizes = [len(c) for c in chunks]
        assert sum(sizes) == 200 and sizes[0] > 1
        assert sizes[-2 * workers:] == [1] * (2 * workers)
        left = total
        for c in chunks:  # each chunk was below the bound before its last scene, the bound shrinking
            cost = sum(j.cost() for j in c)
            assert cost - c[-1].cost() < min(total / (16 * workers), left / (4 * workers))
            left -= cost


def _small_real_suite():
    from tests.strategies import random_scene

    scenes = [random_scene(s, enclose=e) for s, e in ((1, None), (2, None), (3, "goal"), (4, None))]
    scenes.append(Scene((0, 0), (10, 0), [BOX], name="block"))
    return Suite("real", "real", tuple(SuiteScene(s, s.name, "hand") for s in scenes))


def _strip(records):
    return sorted(({k: v for k, v in r.items() if k not in TIMING} for r in records),
                  key=lambda r: (r["key"], str(r.get("suite")), str(r.get("scene")), str(r.get("label"))))


def test_real_planners_local_processes_match_inline(tmp_path):
    suite = _small_real_suite()
    a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    run_sweep([suite], a, planners="bug1,bug2", directions="both", jobs=2)
    run_sweep([suite], b, planners="bug1,bug2", directions="both", jobs=1)
    ra, rb = R.read_results(a).records, R.read_results(b).records
    assert len(ra) == 20 and _strip(ra) == _strip(rb)
    block = {r["label"]: r for r in ra if r["scene"] == "block"}
    # hand-computed: D = 10, optimum around the 2x2 box 2*sqrt(17) + 2, Bug2 12, Bug1 10 + 8 + 2 = 20
    assert block["bug2"]["path_length"] == pytest.approx(12.0, rel=1e-12)
    assert block["bug1"]["path_length"] == pytest.approx(20.0, rel=1e-12)
    assert block["bug2"]["optimal_length"] == pytest.approx(2 * 17 ** 0.5 + 2, rel=1e-12)
    assert block["bug2"]["ratio"] == pytest.approx(12.0 / (2 * 17 ** 0.5 + 2), rel=1e-12)
    for r in ra:
        assert r["outcome"] == ("reached" if r["reachable"] else "unreachable")
        if r["reachable"]:
            assert r["optimal_length"] <= r["path_length"] * (1 + 1e-9)


def test_dask_executor_matches_local(tmp_path):
    distributed = pytest.importorskip("distributed")
    suite = _small_real_suite()
    local, viadask = tmp_path / "local.jsonl", tmp_path / "dask.jsonl"
    run_sweep([suite], local, planners="bug2,alg2", jobs=2)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as c:
        st = run_sweep([suite], viadask, planners="bug2,alg2", executor="dask", scheduler=c.scheduler_address)
    assert st.computed == 10
    assert _strip(R.read_results(local).records) == _strip(R.read_results(viadask).records)
    with pytest.raises(SweepError, match="needs --scheduler"):
        run_sweep([suite], tmp_path / "x.jsonl", planners="bug2", executor="dask")


def test_bench_accepts_every_constructor_parameter(tmp_path):
    """vfh.tie was refused while the spec's own defaults lacked it."""
    from bugnav.bench.runner import plan_sweep
    from bugnav.bench.suites import resolve_suite

    jobs = plan_sweep([resolve_suite("builtin")], REG, ["vfh"], params={"vfh": {"tie": 2}})
    assert all(r.params["tie"] == 2 for j in jobs for r in j.runs)


def test_a_sweep_of_a_default_suite_sample_gives_the_golden_rows(tmp_path):
    """The sweep's own path (scenes loaded by the workers, one prepared scene per scene for the ground
    truth, the optimum and every planner) gives the golden file's rows bit for bit."""
    from pathlib import Path

    from bugnav.bench.suites import resolve_suite

    golden = json.loads((Path(__file__).resolve().parents[1] / "golden" / "bench_default.json").read_text())
    want = {(g["scene"], g["label"]): (g["outcome"], g["length"]) for g in golden}
    full = resolve_suite("default")
    pinned = {g["scene"] for g in golden}
    sample = [s for s in full.scenes if s.name in pinned][::60]
    suite = Suite("default", "default", tuple(sample))
    out = tmp_path / "r.jsonl"
    st = run_sweep([suite], out, planners="point", jobs=2)
    recs = R.read_results(out).records
    assert st.computed == len(recs) == 9 * len(sample) and len(sample) >= 15
    got = {(r["scene"], r["label"]): (r["outcome"], repr(r["path_length"])) for r in recs}
    assert all(got[k] == want[k] for k in got), [(k, got[k], want[k]) for k in got if got[k] != want[k]][:3]
