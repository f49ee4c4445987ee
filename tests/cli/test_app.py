"""bugnav.cli.app: bad input to any command is one line and exit code 2."""

from __future__ import annotations

import pytest

from tests.cli.invoke import _cli


@pytest.mark.parametrize("args", [
    ["generate", "maze", "--out", "{tmp}/g", "--param", "rows=abc"],
    ["generate", "random_convex", "--out", "{tmp}/g", "--param", "r_min=5", "--param", "r_max=1"],
    ["generate", "maze", "--out", "{tmp}/g", "--count", "10000000000"],
    ["bench", "block", "--out", "{tmp}/r.jsonl", "-j", "100000", "--no-progress"],
    ["bench", "block", "--out", "{tmp}/r.jsonl", "--planners", "bug2", "--param", "bug2.direction=up"],
    ["run", "block", "-p", "bug2", "--plot", "{scene}/a.png"],
    ["run", "block", "-p", "bug2", "--plot", "{tmp}/a.txt"],
    ["demo", "--out", "{scene}"],
    ["report", "{scene}", "--out", "{tmp}/rep"],
])
def test_bad_cli_input_is_one_line_and_exit_2(tmp_path, args):
    scene = tmp_path / "s.yaml"
    scene.write_text("start: [0, 0]\ngoal: [1, 0]\n")
    r = _cli(*[a.format(tmp=tmp_path, scene=scene) for a in args])
    assert r.exit_code == 2, r.output
    assert "Traceback" not in r.output
    assert r.output.strip().count("\n") == 0 and r.output.startswith("error: ")


def test_version_and_short_help():
    from typer.testing import CliRunner

    import bugnav
    from bugnav.cli.app import app

    for flag in ("--version", "-V"):
        res = CliRunner().invoke(app, [flag])
        assert res.exit_code == 0 and res.stdout.strip() == f"bugnav {bugnav.__version__}"
    res = CliRunner().invoke(app, ["-h"])
    assert res.exit_code == 0 and "Usage: bugnav" in res.stdout
    res = CliRunner().invoke(app, ["run", "-h"])
    assert res.exit_code == 0 and "--planner" in res.stdout


def test_bench_data_folder_option(tmp_path):
    from typer.testing import CliRunner

    from bugnav.cli.app import app

    res = CliRunner().invoke(app, ["bench", "smoke", "--data", str(tmp_path / "none"), "-o", str(tmp_path / "r.jsonl")])
    assert res.exit_code == 2 and res.output.strip() == f"error: --data {tmp_path / 'none'}: no such folder"


# ------------------------------------------------------------------------------------------ conventions
import json  # noqa: E402
import math  # noqa: E402
import os  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402

import typer  # noqa: E402
from typer.testing import CliRunner  # noqa: E402

import bugnav  # noqa: E402
import bugnav.cli  # noqa: E402,F401
from bugnav.cli.app import app, names, num  # noqa: E402


def _invoke(*args, env=None):
    return CliRunner().invoke(app, [str(a) for a in args], env=env)


def _one_error_line(res, *words):
    assert res.exit_code == 2, (res.exit_code, res.output)
    assert res.stdout == "", res.stdout
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
    for bad in ("╭", "│", "Usage:", "Traceback", "Try '"):
        assert bad not in res.stderr, res.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


@pytest.mark.parametrize("args, words", [
    (["run", "block"], ["bugnav run: missing option '--planner' / '-p'", "bugnav run -h"]),
    (["run"], ["bugnav run: missing argument 'SCENE'"]),
    (["run", "block", "-p"], ["bugnav run: option '-p' requires an argument (bugnav run -h for help)"]),
    (["suites", "--out"], ["bugnav suites: option '--out' requires an argument (bugnav suites -h for help)"]),
    (["import", "ros", "m.yaml", "--start"], ["bugnav import ros: option '--start' requires 2 arguments"]),
    (["bench", "smoke", "-o", "{tmp}/r.jsonl", "-p"], ["bugnav bench: option '-p' requires an argument"]),
    (["rn", "block"], ["bugnav: no such command 'rn'. Did you mean 'run'?"]),
    (["import", "rosmap"], ["bugnav import: no such command 'rosmap'"]),
    (["experiment", "mbugg"], ["bugnav experiment: no such command 'mbugg'"]),
    (["run", "block", "-p", "bug2", "--direction"], ["bugnav run: option '--direction' requires an argument"]),
    (["run", "block", "-p", "bug2", "--colour", "red"], ["no such option: --colour"]),
    (["generate", "maze", "--count", "x", "-o", "{tmp}/g"], ["'--count'", "expected an integer, got 'x'"]),
    (["generate", "maze"], ["bugnav generate: missing option '--out'"]),
    (["import", "movingai"], ["bugnav import movingai: missing argument 'MAP'"]),
    (["import", "ros", "m.yaml", "--start", "1", "x", "-o", "{tmp}/s.yaml"], ["'--start'", "expected a number"]),
    (["bench"], ["bugnav bench: missing argument 'SUITE...'"]),
    (["view", "block"], ["missing option '--planner'"]),
    (["experiment", "mbug", "--runs", "x"], ["'--runs'", "expected an integer, got 'x'"]),
    (["serve", "--port", "abc"], ["'--port'", "expected an integer, got 'abc'"]),
    (["--foo"], ["no such option: --foo"]),
    # click offered '--out' for '--nosuch' (the dashes match); the suggestion compares the names alone
    (["run", "block", "--nosuch"], ["bugnav run: no such option: --nosuch (bugnav run -h for help)"]),
    (["run", "block", "--planer", "bug2"], ["no such option: --planer (did you mean '--planner'?) (bugnav run"]),
    (["generate", "maze", "--cout", "3"], ["no such option: --cout (did you mean '--count'?)"]),
    (["nosuch"], ["no such command 'nosuch'"]),
])
def test_usage_errors_are_one_error_line_and_exit_2(tmp_path, args, words):
    import re

    line = _one_error_line(_invoke(*[a.format(tmp=tmp_path) for a in args]), *words)
    # every usage error names its command and where its help is (an option missing its value did not)
    m = re.fullmatch(r"error: (bugnav(?: [a-z]+)*): .+ \((bugnav(?: [a-z]+)*) -h for help\)", line)
    assert m and m.group(1) == m.group(2), line


def test_usage_errors_through_the_installed_entry_point(tmp_path):
    """The same through the real entry point (not only CliRunner): stderr is one line, exit 2."""
    p = subprocess.run([sys.executable, "-c", "from bugnav.cli import main; main()", "run", "block"],
                       capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 2 and p.stdout == ""
    assert p.stderr.strip() == "error: bugnav run: missing option '--planner' / '-p' (bugnav run -h for help)"


def _commands(node=None, path=()):
    node = node or typer.main.get_command(app)
    for name, sub in getattr(node, "commands", {}).items():
        if hasattr(sub, "commands"):
            yield from _commands(sub, (*path, name))
        else:
            yield (*path, name), sub


#: commands that write no file: validate prints a verdict per file, serve serves
NO_OUTPUT = {("validate",), ("serve",)}


def test_every_command_that_writes_takes_o_out_and_p_is_always_the_planner():
    cmds = dict(_commands())
    assert {("run",), ("planners",), ("scenes",), ("suites",), ("demo",), ("bench",), ("report",), ("generate",),
            ("import", "movingai"), ("import", "ros"), ("view",), ("experiment", "mbug")} <= set(cmds)
    for path, cmd in cmds.items():
        opts = {o: p for p in cmd.params for o in getattr(p, "opts", ())}
        if path not in NO_OUTPUT:
            assert "-o" in opts and "--out" in opts and opts["-o"] is opts["--out"], path
        if "-p" in opts:
            assert {"--planner", "--planners"} & set(opts["-p"].opts), (path, opts["-p"].opts)
        for p in cmd.params:
            if p.name in ("planner", "planners"):
                assert "-p" in p.opts, (path, p.opts)
    for path in (("planners",), ("scenes",), ("suites",), ("run",)):
        assert "--json" in {o for p in cmds[path].params for o in p.opts}, path


def test_names_repeat_and_comma():
    assert names(["bug1,bug2", "alg1"]) == ["bug1", "bug2", "alg1"]
    assert names(["bug1, bug2,", "bug1"]) == ["bug1", "bug2"]
    assert names([]) == [] and names(None) == []


def test_lists_are_given_the_same_way_everywhere(tmp_path):
    res = _invoke("bench", "smoke", "-p", "bug1,bug2", "-p", "alg1", "-o", tmp_path / "r.jsonl", "--dry-run")
    assert res.exit_code == 0, res.output
    assert "planners: bug1, bug2, alg1" in res.stdout
    res2 = _invoke("bench", "smoke", "--planners", "bug1", "--planner", "bug2,alg1", "-o", tmp_path / "r.jsonl",
                   "--dry-run")
    assert res2.stdout == res.stdout
    res = _invoke("bench", "smoke", "-p", "bug1", "-d", "left,right", "-o", tmp_path / "r.jsonl", "--dry-run")
    both = _invoke("bench", "smoke", "-p", "bug1", "--directions", "both", "-o", tmp_path / "r.jsonl", "--dry-run")
    n_scenes = int(res.stdout.split("suite smoke: ")[1].split(" scenes")[0])
    assert res.exit_code == 0 and res.stdout == both.stdout and f"{2 * n_scenes} runs planned" in res.stdout
    res = _invoke("view", "block", "-p", "bug1,bug2", "-p", "alg1", "-d", "left,right", "-o", tmp_path / "v.html")
    assert res.exit_code == 0, res.output
    ran = [ln.split(":")[0] for ln in res.stdout.splitlines() if not ln.startswith("wrote")]
    assert ran == [f"{p} ({d})" for p in ("bug1", "bug2", "alg1") for d in ("left", "right")]
    res = _invoke("generate", "maze", "-o", tmp_path / "g", "--param", "rows=4,cols=5", "--param", "corridor=2")
    assert res.exit_code == 0, res.output
    sc = bugnav.load_scene(next((tmp_path / "g").glob("*.yaml")))
    assert sc.to_data() == bugnav.scenes.generators.generate("maze", 0, 1, rows=4, cols=5, corridor=2)[0].to_data()


@pytest.mark.parametrize("cmd, key", [("planners", "name"), ("scenes", "name"), ("suites", "name")])
def test_json_listings_and_their_out_file(tmp_path, cmd, key):
    from bugnav.bench.suites import NAMED_SUITES
    from bugnav.scenes.library import builtin_scenes

    want = {"planners": bugnav.planners().names(), "scenes": [s.name for s in builtin_scenes()],
            "suites": list(NAMED_SUITES)}[cmd]
    res = _invoke(cmd, "--json")
    assert res.exit_code == 0, res.output
    got = json.loads(res.stdout)
    assert [d[key] for d in got] == want
    out = tmp_path / "sub" / f"{cmd}.json"
    res = _invoke(cmd, "--json", "-o", out)
    assert res.exit_code == 0 and res.stdout == "" and res.stderr.strip() == f"wrote {out}"
    assert json.loads(out.read_text()) == got
    res = _invoke(cmd, "-o", tmp_path / f"{cmd}.txt")  # the table or the listing, every cell in full
    text = (tmp_path / f"{cmd}.txt").read_text()
    assert res.exit_code == 0 and all(name in text for name in want)
    if cmd == "planners":
        assert all(d["bound"] in text for d in got if d["bound"])


def test_planners_json_is_the_registry():
    got = {d["name"]: d for d in json.loads(_invoke("planners", "--json").stdout)}
    for spec in bugnav.planners():
        d = got[spec.name]
        assert (d["paper"], d["sensors"], d["complete"], d["robot"]) == (spec.paper, spec.sensors, spec.complete,
                                                                          spec.robot)
        assert d["bound"] == (spec.bound_text or None)
        assert d["parameters"] == json.loads(json.dumps(spec.parameters(), default=str).replace("Infinity", "null"))


BLOCK = "name: blk\nstart: [0, 0]\ngoal: [10, 0]\nobstacles:\n  - [[4, -1], [6, -1], [6, 1], [4, 1]]\n"


def test_run_optimal_prints_and_records_the_shortest_path(tmp_path):
    f = tmp_path / "blk.yaml"
    f.write_text(BLOCK)
    opt = 2 * math.hypot(4, 1) + 2  # S -> (4, -1) -> (6, -1) -> T, by hand
    res = _invoke("run", f, "-p", "bug2", "--optimal")
    assert res.exit_code == 0, res.output
    assert f"  optimal length {opt:.3f}   ratio {12 / opt:.3f}" in res.stdout.splitlines()
    d = json.loads(_invoke("run", f, "-p", "bug2", "--optimal", "--json").stdout)
    assert d["optimal_length"] == pytest.approx(opt, rel=1e-12) and d["ratio"] == pytest.approx(12 / opt, rel=1e-12)
    assert d["optimal_length"] == bugnav.shortest_path(bugnav.load_scene(f))[0]
    d = json.loads(_invoke("run", f, "-p", "bug2", "--json").stdout)  # not asked: not computed
    assert d["optimal_length"] is None and d["ratio"] is None
    res = _invoke("run", "goal_enclosed", "-p", "bug1", "--optimal")
    assert res.exit_code == 0 and "optimal length -   ratio - (no path: T is unreachable)" in res.stdout


def test_run_out_writes_exactly_the_file_named(tmp_path):
    res = _invoke("run", "block", "-p", "bug2", "-o", tmp_path / "a" / "r.json", "--plot", tmp_path / "p.svg")
    assert res.exit_code == 0, res.output
    assert f"wrote {tmp_path / 'p.svg'}" in res.stdout and f"wrote {tmp_path / 'a' / 'r.json'}" in res.stdout
    assert json.loads((tmp_path / "a" / "r.json").read_text())["planner"] == "bug2"
    assert (tmp_path / "p.svg").read_text().lstrip().startswith("<?xml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "p.svg"]


@pytest.mark.parametrize("option", ["--plot", "-o"])
def test_output_names_are_checked_before_the_run(tmp_path, option):
    afile = tmp_path / "afile"
    afile.write_text("x")
    line = _one_error_line(_invoke("run", "block", "-p", "bug2", option, tmp_path / "x"))
    assert "must end in" in line and ".png" in line and "(it has no extension)" in line
    line = _one_error_line(_invoke("run", "block", "-p", "bug2", option, afile / "x.png"))
    shown = "--out" if option == "-o" else option
    assert line == f"error: {shown} {afile / 'x.png'}: cannot create it: {afile} is a file, not a folder"
    line = _one_error_line(_invoke("run", "block", "-p", "bug2", option, afile / "sub" / "x.png"))
    assert f"{afile} is a file, not a folder" in line
    _one_error_line(_invoke("run", "block", "-p", "bug2", option, tmp_path), "is a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_out_folders_that_are_files_are_named(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    for args in (["generate", "maze", "-o", afile], ["demo", "-o", afile], ["generate", "maze", "-o", afile / "g"],
                 ["import", "ros", "m.yaml", "--start", "0", "0", "--goal", "1", "1", "-o", afile / "s.yaml"]):
        line = _one_error_line(_invoke(*args))
        assert str(afile) in line and ("is a file" in line), line


def test_num_formats_every_magnitude():
    assert num(25.507603670738945) == "25.508" and num(0) == "0.000" and num(None) == "-"
    assert num(1e300) == "1.000e+300" and num(-1e300) == "-1.000e+300" and num(float("nan")) == "-"
    assert num(float("inf")) == "inf" and num(float("-inf")) == "-inf"
    assert num(1.5e-7) == "1.500e-07" and num(9999999.0) == "9999999.000" and num(1e7) == "1.000e+07"
    for x in (1e-300, 3.3e-5, 0.25, 7.0, 1234.5678, 1e6, 1e12, 1.7e307):
        s = num(x)
        assert len(s) <= 12 and float(s) == pytest.approx(x, rel=1e-3, abs=5e-4), (x, s)


def test_huge_lengths_print_in_scientific_notation(tmp_path):
    f = tmp_path / "far.yaml"
    f.write_text("start: [0, 0]\ngoal: [1e40, 0]\n")
    res = _invoke("run", f, "-p", "bug2")
    assert res.exit_code == 0, res.output
    assert "path length 1.000e+40   D 1.000e+40   bound 1.000e+40" in res.stdout
    assert max(len(ln) for ln in res.stdout.splitlines()) < 100


@pytest.mark.parametrize("cmd, rows", [("scenes", None), ("planners", None)])
@pytest.mark.parametrize("columns", [None, "120", "250"])
def test_one_table_rule(cmd, rows, columns):
    """Every table: as wide as the terminal, else $COLUMNS, else 100 columns; one line per row."""
    from bugnav.scenes.library import builtin_scenes

    res = _invoke(cmd, env={"COLUMNS": columns})
    assert res.exit_code == 0, res.output
    lines = res.stdout.rstrip("\n").splitlines()
    width = int(columns or 100)
    assert max(len(ln) for ln in lines) <= width
    body = [ln for ln in lines if ln.startswith("│")]
    want = [s.name for s in builtin_scenes()] if cmd == "scenes" else bugnav.planners().names()
    assert [ln.split("│")[1].strip() for ln in body] == want  # one line per row, in order


def test_a_closed_stdout_ends_quietly(tmp_path):
    """`bugnav ... | head -1`: no message, no traceback, exit 1 (stdout's reader is gone before we write)."""
    for args in (["run", "block", "-p", "bug2"], ["run", "block", "-p", "bug2", "--json"], ["planners"],
                 ["scenes", "--json"], ["suites"], ["validate", "block"]):
        r, w = os.pipe()
        os.close(r)
        p = subprocess.run([sys.executable, "-c", "from bugnav.cli import main; main()", *args], stdout=w,
                           stderr=subprocess.PIPE, text=True, cwd=tmp_path)
        os.close(w)
        assert (p.returncode, p.stderr) == (1, ""), (args, p.returncode, p.stderr)


@pytest.mark.parametrize("args, words", [
    (["run", "block", "-p", "tangent_bug"], ["unknown planner 'tangent_bug' (did you mean 'tangentbug'?)"]),
    (["run", "blok", "-p", "bug2"], ["blok:", "(did you mean 'block'?)"]),
    # ties: 'bug3' is as close to 'mbug' as to 'bug1' and 'bug2'; alphabetical ties suggested 'mbug'
    (["run", "block", "-p", "bug3"], ["unknown planner 'bug3' (did you mean 'bug1'?)"]),
    (["bench", "smoke", "-p", "bugg", "-o", "{tmp}/r.jsonl"], ["unknown planner 'bugg' (did you mean 'bug1'?)"]),
    (["demo", "-p", "bug_1", "-o", "{tmp}/d"], ["(did you mean 'bug1'?)"]),
    (["view", "u-trap", "-p", "bug1", "-o", "{tmp}/v.html"], ["(did you mean 'u_trap'?)"]),
    (["generate", "mazee", "-o", "{tmp}/g"], ["unknown generator 'mazee' (did you mean 'maze'?)"]),
    (["generate", "maze", "-o", "{tmp}/g", "--param", "rowz=3"],
     ["generator maze has no parameter 'rowz' (did you mean 'rows'?)"]),
    (["generate", "maze", "-o", "{tmp}/g", "--param", "cols=x"], ["generator maze: cols must be an integer, got 'x'"]),
    (["bench", "smok", "-o", "{tmp}/r.jsonl"], ["suite 'smok': unknown suite 'smok' (did you mean 'smoke'?)"]),
    (["bench", "gen:maz", "-o", "{tmp}/r.jsonl"], ["unknown generator 'maz' (did you mean 'maze'?)"]),
    (["bench", "smoke", "-p", "bug_1", "-o", "{tmp}/r.jsonl"], ["unknown planner 'bug_1' (did you mean 'bug1'?)"]),
    (["bench", "smoke", "-p", "bug2", "--param", "bug2.dirction=left", "-o", "{tmp}/r.jsonl"],
     ["no parameter 'dirction' (did you mean 'direction'?)"]),
    (["bench", "smoke", "-d", "lef", "-o", "{tmp}/r.jsonl"], ["(did you mean 'left'?)"]),
    (["validate", "{tmp}/centre.yaml"], ["circle: unknown key 'centre' (did you mean 'center'?)"]),
])
def test_a_typo_is_named_with_a_suggestion(tmp_path, args, words):
    (tmp_path / "centre.yaml").write_text("start: [0, 0]\ngoal: [10, 0]\nobstacles:\n"
                                          "  - circle: {centre: [5, 0], radius: 1}\n")
    line = _one_error_line(_invoke(*[a.format(tmp=tmp_path) for a in args]), *words)
    assert "missing key" not in line and "more problem" not in line
    assert "Error" not in line.split(":", 1)[1] and "__" not in line and "``" not in line


# ------------------------------------------------------------------ output files (adversarial review)
def _special_file(tmp_path, monkeypatch, name):
    """A symlink ``name`` to a UNIX socket in tmp_path: an existing path that is not a regular file,
    like /dev/full (which the unfixed code replaced; a socket is harmless to replace, and opening it
    fails at once instead of blocking like a FIFO)."""
    import socket

    monkeypatch.chdir(tmp_path)  # a short socket path (AF_UNIX allows about 100 bytes)
    sock = socket.socket(socket.AF_UNIX)
    sock.bind("sock")
    sock.close()
    link = tmp_path / name
    link.symlink_to(tmp_path / "sock")
    return link, tmp_path / "sock"


@pytest.mark.parametrize("args, name", [
    (["run", "block", "-p", "bug2", "-o", "{f}"], "r.json"),
    (["run", "block", "-p", "bug2", "--plot", "{f}"], "r.png"),
    (["planners", "-o", "{f}"], "p.json"),
    (["scenes", "-o", "{f}"], "s.json"),
    (["view", "block", "-p", "bug2", "-o", "{f}"], "v.html"),
    (["show", "block", "-o", "{f}"], "b.png"),
    (["generate", "maze", "--seed", "1", "--count", "1", "--out", "{tmp}", "--format", "json"], None),
])
def test_output_onto_a_device_is_refused_and_the_device_survives(tmp_path, monkeypatch, args, name):
    """`-o x.json` with x.json -> /dev/full: the atomic write replaced /dev/full itself with a regular
    file (as root; found in the adversarial review); a device, FIFO or socket is now refused in one line."""
    import os
    import stat

    # generate writes maze-s1-000.json into the folder: that name is the link
    link, target = _special_file(tmp_path, monkeypatch, name or "maze-s1-000.json")
    r = _cli(*[a.format(f=link, tmp=tmp_path) for a in args])
    mode = os.stat(target).st_mode
    assert not stat.S_ISREG(mode), "the device was replaced by a regular file"
    assert r.exit_code == 2, r.output
    assert r.output.strip().count("\n") == 0 and "not a regular file" in r.output and str(link) in r.output


@pytest.mark.parametrize("args, name", [
    (["run", "block", "-p", "bug2", "-o", "{f}"], "r.json"),
    (["run", "block", "-p", "bug2", "--plot", "{f}"], "r.png"),
    (["planners", "-o", "{f}"], "p.txt"),
    (["view", "block", "-p", "bug2", "-o", "{f}"], "v.html"),
    (["show", "block", "-o", "{f}"], "b.png"),
])
def test_a_full_disk_leaves_an_existing_output_file_intact(tmp_path, monkeypatch, args, name):
    """ENOSPC when the output reaches the disk: the file written before is kept byte for byte (it was
    truncated by write_text before), no temporary file remains, and the line names the file."""
    import os

    f = tmp_path / name
    f.write_bytes(b"earlier output\n")

    def full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    r = _cli(*[a.format(f=f) for a in args])
    monkeypatch.undo()
    assert r.exit_code == 2, r.output
    assert r.output.strip().splitlines()[-1] == f"error: {f}: No space left on device"
    assert f.read_bytes() == b"earlier output\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


@pytest.mark.parametrize("args, name", [
    (["animate", "block", "-p", "bug2", "--max-frames", "3", "--no-progress", "-o", "{f}"], "a.gif"),
])
def test_a_full_disk_leaves_an_earlier_video_intact(tmp_path, monkeypatch, args, name):
    """`bugnav animate -o a.gif` on a full disk wrote into a.gif itself: an earlier video was left as an
    empty file and the line did not name it (`error: No space left on device`)."""
    test_a_full_disk_leaves_an_existing_output_file_intact(tmp_path, monkeypatch, args, name)


def _fsync_fails_for(monkeypatch, suffix):
    """os.fsync raises ENOSPC for the files whose name ends in ``suffix`` (as a full disk would)."""
    import os

    real = os.fsync

    def fsync(fd):
        if os.readlink(f"/proc/self/fd/{fd}").endswith(suffix):
            raise OSError(28, "No space left on device")
        return real(fd)

    monkeypatch.setattr(os, "fsync", fsync)


@pytest.mark.skipif(not os.path.isdir("/proc/self/fd"), reason="needs /proc/self/fd")
@pytest.mark.parametrize("args, earlier, failing", [
    (["demo", "-p", "bug2", "-o", "{out}"], ["block.png", "index.html"], ".png"),
    (["demo", "-p", "bug2", "-o", "{out}"], ["block.png", "index.html", "block.html"], ".html"),
    (["report", "{results}", "--no-charts", "-o", "{out}"], ["index.md", "index.html", "builtin.md"], ".html"),
    (["report", "{results}", "--no-charts", "-o", "{out}"], ["index.md", "index.html", "builtin.md"], ".md"),
    (["experiment", "mbug", "-e", "5", "-p", "M-Bug", "--no-figures", "-q", "-o", "{out}"],
     ["results.json", "table.md"], ".md"),
])
def test_a_full_disk_leaves_an_earlier_output_folder_intact(tmp_path, monkeypatch, args, earlier, failing):
    """The folder commands wrote their files in place: on a full disk (or a kill) an earlier report,
    demo or experiment was left with empty or cut files, and the line named no file. Now every file is
    written into a staging folder and moved into place only when all are on disk."""
    results = tmp_path / "r.jsonl"
    if "report" in args:
        assert _invoke("bench", "builtin", "-p", "bug2", "-j", "1", "--no-progress", "-o", results).exit_code == 0
    out = tmp_path / "out"
    out.mkdir()
    for name in earlier:
        (out / name).write_bytes(b"earlier " + name.encode())
    _fsync_fails_for(monkeypatch, failing)
    r = _invoke(*[a.format(out=out, results=results) for a in args])
    monkeypatch.undo()
    assert r.exit_code == 2, r.output
    line = r.stderr.strip().splitlines()[-1]
    assert line.startswith(f"error: {out}{os.sep}") and line.endswith(f"{failing}: No space left on device"), line
    assert "staging" not in line
    for name in earlier:  # the files of the kind that failed are as they were (others may be new, whole)
        if name.endswith(failing):
            assert (out / name).read_bytes() == b"earlier " + name.encode(), name
    left = sorted(p.name for p in out.rglob("*"))
    assert set(earlier) <= set(left) and not [n for n in left if n.startswith(".")], left


def test_a_killed_animation_leaves_the_earlier_video_intact(tmp_path):
    """SIGKILL while the frames are written: the video written before is untouched (the old code had
    already truncated it: the GIF is streamed frame by frame)."""
    import signal
    import time

    target = tmp_path / "run.gif"
    target.write_bytes(b"GIF89a earlier video")
    p = subprocess.Popen([sys.executable, "-c", "from bugnav.cli import main; main()", "animate", "spiral", "-p",
                          "bug2", "--max-frames", "400", "--progress", "-o", str(target)],
                         stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True, cwd=tmp_path)
    try:
        deadline = time.monotonic() + 120
        for line in p.stderr:  # not a terminal: one line per phase
            if "rendering" in line or time.monotonic() > deadline:
                break
        time.sleep(0.5)  # some frames are written
        assert p.poll() is None, "the animation ended before it could be killed"
        p.send_signal(signal.SIGKILL)
        p.wait(30)
    finally:
        if p.poll() is None:
            p.kill()
    assert target.read_bytes() == b"GIF89a earlier video"


@pytest.mark.parametrize("args, words", [
    (["animate", "block", "-p", "bug2", "--no-progress", "--fps", "1e9", "-o", "{tmp}/a.gif"],
     ["1e+10 frames", "more than 100000"]),
    (["animate", "block", "-p", "bug2", "--no-progress", "--duration", "1e9", "-o", "{tmp}/a.gif"],
     ["frames", "more than 100000"]),
    (["animate", "block", "-p", "bug2", "--no-progress", "--speed", "1e-300", "-o", "{tmp}/a.gif"],
     ["frames", "more than 100000"]),
    (["experiment", "mbug", "--seed", "-1", "-o", "{tmp}/e"], ["--seed must be >= 0, got -1"]),
    (["view", "mbug_env5", "-p", "mbug", "--seed", "-1", "-o", "{tmp}/v.html"], ["--seed must be >= 0, got -1"]),
    (["bench", "builtin", "-p", "mbug", "--seed", "-1", "-o", "{tmp}/r.jsonl"], ["--seed must be >= 0, got -1"]),
    (["bench", "builtin", "-p", "bug2", "--chunk", "0", "--dry-run", "-o", "{tmp}/r.jsonl"], ["--chunk 0", ">= 1"]),
    (["generate", "maze", "-o", "{tmp}/f/g"], ["--out {tmp}/f/g: cannot create it: {tmp}/f is a file"]),
    # generated for ever, --dry-run too (bugnav generate caps --count at 1000000)
    (["bench", "gen:maze:count=99999999999", "-p", "bug2", "--dry-run", "-o", "{tmp}/r.jsonl"],
     ["count=99999999999 must be <= 1000000"]),
])
def test_hostile_numbers_and_paths_are_one_line(tmp_path, args, words):
    """Found in the newcomer/adversary review: --fps 1e9 (numpy asked for 75 GiB: a traceback), a
    negative --seed (`error: expected non-negative integer`, no option named), --chunk 0 accepted by
    --dry-run, and a folder error naming `<out>/x`, a path that the user never gave."""
    (tmp_path / "f").write_text("a file")
    _one_error_line(_invoke(*[a.format(tmp=tmp_path) for a in args]), *[w.format(tmp=tmp_path) for w in words])
    assert not (tmp_path / "a.gif").exists()


def test_every_option_is_explained_in_full_in_help():
    """Every option and argument has a help text, and `--help` shows all of it: rich markup ate
    `[seed, i]` from `generate --seed` ('default_rng([seed, i])' was printed 'default_rng()')."""
    import re

    for path, cmd in _commands():
        res = _invoke(*path, "--help", env={"COLUMNS": "300"})
        assert res.exit_code == 0, (path, res.output)
        shown = " ".join(re.sub(r"[│╭╮╰╯─]", " ", res.stdout).split())
        doc = " ".join((cmd.help or "").split())
        assert doc.split(".")[0] in shown, (path, doc)
        for p in cmd.params:
            if p.name == "help" or getattr(p, "hidden", False):  # bench's --backend: a test seam
                continue
            text = " ".join((getattr(p, "help", None) or "").split())
            assert text, f"bugnav {' '.join(path)}: {p.name} has no help text"
            assert text in shown, f"bugnav {' '.join(path)} --help does not show in full: {text!r}"


def test_a_symlink_loop_as_output_is_refused_and_stays_a_link(tmp_path):
    """`-o lo1.json` with lo1.json -> lo2.json -> lo1.json: the run replaced the link with a regular file
    (a written file must go through a symlink, never replace it); a loop in the folder's place was
    called 'a file, not a folder'."""
    (tmp_path / "lo1.json").symlink_to(tmp_path / "lo2.json")
    (tmp_path / "lo2.json").symlink_to(tmp_path / "lo1.json")
    _one_error_line(_invoke("run", "block", "-p", "bug2", "-o", tmp_path / "lo1.json"),
                    f"--out {tmp_path / 'lo1.json'}: is a loop of symbolic links, not a regular file")
    assert (tmp_path / "lo1.json").is_symlink()
    (tmp_path / "d1").symlink_to(tmp_path / "d2")
    (tmp_path / "d2").symlink_to(tmp_path / "d1")
    _one_error_line(_invoke("generate", "maze", "-o", tmp_path / "d1"),
                    f"cannot create it: {tmp_path / 'd1'} is a symbolic link to nothing (or a loop of them)")
    assert (tmp_path / "d1").is_symlink() and sorted(p.name for p in tmp_path.iterdir()) == [
        "d1", "d2", "lo1.json", "lo2.json"]


def test_a_value_error_whose_message_starts_with_a_blank_line_is_still_said(capsys):
    """matplotlib's mathtext errors begin with a newline: the error line was a bare 'error: '."""
    import typer

    from bugnav.cli.app import cli_errors

    with pytest.raises(typer.Exit) as info:
        with cli_errors():
            raise ValueError("\n\\frac{\n     ^\nParseSyntaxException: Expected \\frac{num}{den}")
    assert info.value.exit_code == 2
    assert capsys.readouterr().err == "error: \\frac{\n"
    with pytest.raises(typer.Exit), cli_errors():
        raise ValueError("\n \n")
    assert capsys.readouterr().err == "error: ValueError\n"
