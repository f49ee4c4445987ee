"""``bugnav serve``: a local web app to draw a scene, run any planner on it and watch the run.

An ASGI application (Starlette) with a JSON API and one page (the editor, ``GET /``). Everything goes
through bugnav's public API: scenes are built and validated exactly as a scene file is
(:func:`bugnav.io.scene_file.scene_from_data`, so the page shows the CLI's one-line message), runs go
through :func:`bugnav.run` in a worker process (a run can be cancelled: the process is ended), and the
page plays them back with the same viewer as ``bugnav view``.

The server reads and writes only what the user names: files inside the served folder (``root``); a
path or a map scene file that leads outside it (``..``, an absolute path, a symlink, a map or image
referenced by a map scene file) is refused with a 403 JSON error. Every error is a JSON body
``{"error": "<one line>"}`` with a 4xx status (5xx only for a bug, still one line, never a traceback).

Size: one module because it is one ASGI app: every route, its request checks and its error
answers read together (the run worker, the page and the preloading are modules of their own).
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import json
import math
import multiprocessing
import os
import re
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from starlette.applications import Starlette
from starlette.exceptions import HTTPException
from starlette.middleware import Middleware
from starlette.requests import Request
from starlette.responses import HTMLResponse, JSONResponse, Response
from starlette.routing import Route

from bugnav.errors import BugnavError, SceneError, did_you_mean

MAX_BODY = 4_000_000  # bytes of one request
MAX_VERTICES = 50_000  # vertices of one scene sent by the page
MAX_RUNS = 8  # runs in one request
MAX_JOBS = 4  # runs in progress at once
RUN_TIMEOUT = 600.0  # wall seconds before a job is ended
SCENE_SUFFIXES = (".yaml", ".yml", ".json")


class ApiError(Exception):
    def __init__(self, status: int, message: str, **extra: Any):
        super().__init__(message)
        self.status = status
        self.message = message
        self.extra = extra


def _one_line(text: str) -> str:
    line = " ".join(str(text).split())
    return line[:500] + ("..." if len(line) > 500 else "")


# --------------------------------------------------------------------------------------- the folder


class Folder:
    """The served folder: every path the page names is resolved inside it, or refused."""

    def __init__(self, root: str | os.PathLike[str]):
        self.root = Path(os.path.realpath(root))

    def resolve(self, name: Any, what: str = "path") -> Path:
        if not isinstance(name, str) or not name.strip():
            raise ApiError(400, f"{what} must be a non-empty file name inside the served folder")
        if "\x00" in name:
            raise ApiError(400, f"{what} {name!r}: not a file name")
        p = Path(name)
        full = Path(os.path.realpath(p if p.is_absolute() else self.root / p))
        if not full.is_relative_to(self.root):
            label = name if what in ("path", "file") else f"{what} {name}"
            raise ApiError(403, f"{label}: outside the served folder {self.root}; the server reads and writes "
                                "only files inside it")
        return full

    def relative(self, p: Path) -> str:
        return p.relative_to(self.root).as_posix()

    def scene_files(self, limit: int = 500) -> list[str]:
        out: list[str] = []
        for dirpath, dirnames, filenames in os.walk(self.root):
            dirnames[:] = sorted(d for d in dirnames if not d.startswith(".") and d not in (
                "node_modules", "__pycache__", ".venv"))
            for f in sorted(filenames):
                if f.lower().endswith(SCENE_SUFFIXES):
                    out.append(self.relative(Path(dirpath) / f))
                    if len(out) >= limit:
                        return out
        return out


# ----------------------------------------------------------------------------------------- scenes


def _count_vertices(data: Any) -> int:
    """Vertices in scene data (before validation: anything that is not a list counts as none)."""
    def size(x: Any) -> int:
        return len(x) if isinstance(x, list) else 0

    n = 0
    obstacles = data.get("obstacles") if isinstance(data, dict) else None
    for o in obstacles if isinstance(obstacles, list) else []:
        if isinstance(o, list):
            n += len(o)
        elif isinstance(o, dict):
            holes = o.get("holes")
            n += size(o.get("shell")) + sum(size(h) for h in (holes if isinstance(holes, list) else []))
            n += 32 if "circle" in o else 0
    return n


def offending_obstacles(message: str) -> list[int]:
    """The obstacle indices a validation message names (``obstacle 3``, ``obstacles 1 and 4``)."""
    m = re.search(r"obstacles (\d+) and (\d+)", message)
    if m:
        return [int(m.group(1)), int(m.group(2))]
    return [int(x) for x in re.findall(r"obstacle (\d+)", message)[:2]]


def scene_source(data: Any) -> str:
    """What the page's scene is called in messages: the file it would be saved as (``<name>.yaml``)."""
    name = data.get("name") if isinstance(data, dict) else None
    stem = "".join(c if c.isalnum() or c in "-_." else "_" for c in name).strip(".") if isinstance(name, str) else ""
    return f"{stem or 'scene'}.yaml"


def build_scene(data: Any, folder: Folder, source: str | None = None):
    """The page's scene data (the scene-file format) -> a validated Scene, or ApiError 422 with the
    CLI's one-line message and the offending obstacles. A map scene (``map: file``) is read only from
    inside the served folder."""
    from bugnav.io.scene_file import scene_from_data

    if not isinstance(data, dict):
        raise ApiError(400, "scene must be a mapping with keys name, start, goal, obstacles")
    if _count_vertices(data) > MAX_VERTICES:
        raise ApiError(413, f"scene has more than {MAX_VERTICES} vertices; too large for the editor")
    src = source or scene_source(data)
    if "map" in data and "obstacles" not in data:
        return _map_scene(data, folder, src)
    try:
        return scene_from_data(data, source=src, default_name="scene")
    except SceneError as exc:
        msg = _one_line(str(exc))
        raise ApiError(422, msg, obstacles=offending_obstacles(msg.removeprefix(src + ":"))) from None


def _map_scene(doc: dict[str, Any], folder: Folder, src: str, base: Path | None = None):
    """A map scene file's content (``map``, ``start``, ``goal``, ...) with every file confined."""
    from bugnav.io.rosmap import SCENE_KEYS, read_map_yaml, ros_scene

    extra = sorted(set(map(str, doc)) - SCENE_KEYS)
    if extra:
        raise ApiError(422, f"{src}: unknown key '{extra[0]}' (allowed: {', '.join(sorted(SCENE_KEYS))})")
    mp = doc.get("map")
    if not isinstance(mp, str) or not mp.strip():
        raise ApiError(422, f"{src}: 'map' must be the path of a map_server YAML file")
    map_path = folder.resolve(mp if os.path.isabs(mp) else str((base or folder.root) / mp), "map")
    try:
        prm = read_map_yaml(map_path)
        folder.resolve(prm["image"], "map image")
        unknown = doc.get("unknown", "blocked")
        frame = doc.get("frame", True)
        if unknown not in ("blocked", "free"):
            raise SceneError(f"{src}: 'unknown' must be 'blocked' or 'free', got {unknown!r}")
        if not isinstance(frame, bool):
            raise SceneError(f"{src}: 'frame' must be true or false, got {frame!r}")
        name = doc.get("name", Path(src).stem)
        if not isinstance(name, str):
            raise SceneError(f"{src}: 'name' must be a string, got {name!r}")
        return ros_scene(map_path, _xy(doc.get("start"), "start", src), _xy(doc.get("goal"), "goal", src),
                         name=name, unknown=unknown, frame=frame, source=src)
    except SceneError as exc:
        raise ApiError(422, _one_line(str(exc))) from None


def _xy(v: Any, what: str, src: str) -> tuple[float, float]:
    ok = isinstance(v, list) and len(v) == 2 and all(
        isinstance(c, int | float) and not isinstance(c, bool) and math.isfinite(c) for c in v)
    if not ok:
        raise SceneError(f"{src}: '{what}' must be [x, y] with finite numbers, got {v!r}")
    return float(v[0]), float(v[1])


def load_file_scene(name: Any, folder: Folder):
    """A scene file inside the served folder (a map scene file's map and image must be inside too)."""
    from bugnav.io.scene_file import parse_scene_text

    p = folder.resolve(name, "file")
    if not p.is_file():
        from bugnav.io.files import describe_mode, missing_reason

        why = missing_reason(p)
        if why is None:  # a folder, a FIFO (never opened), ...
            raise ApiError(404, f"{name}: is {describe_mode(p.stat().st_mode)}, not a scene file")
        if why != "does not exist":  # a symlink loop, a broken link: say so, not "no such file"
            raise ApiError(404, f"{name}: {why}")
        raise ApiError(404, f"{name}: no such scene file in the served folder")
    if p.stat().st_size > MAX_BODY:
        raise ApiError(413, f"{name}: file larger than {MAX_BODY} bytes")
    raw = p.read_bytes()
    if p.suffix.lower() in (".yaml", ".yml"):
        import yaml

        try:
            doc = yaml.safe_load(raw)
        except Exception:  # not YAML: parse_scene_text below gives the one-line message
            doc = None
        if isinstance(doc, dict) and "map" in doc and "image" not in doc:
            return _map_scene(doc, folder, str(name), base=p.parent)
    try:
        return parse_scene_text(raw, source=str(name), default_name=p.stem)
    except SceneError as exc:
        msg = _one_line(str(exc))
        raise ApiError(422, msg, obstacles=offending_obstacles(msg.removeprefix(str(name) + ":"))) from None


def scene_payload(scene) -> dict[str, Any]:
    """What the page gets for a scene: its data (the file format; circles are polygons by then) and the
    YAML text it saves as."""
    from bugnav.io.scene_file import dump_scene_text

    data = scene.to_data()
    return {"scene": _jsonable(data), "yaml": dump_scene_text(scene, "yaml")}


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if hasattr(x, "tolist") and not isinstance(x, str | bytes):
        return _jsonable(x.tolist())
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    return x


# --------------------------------------------------------------------------------------- planners


def _param_default(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return "inf" if v > 0 else "-inf"
    if v is None or isinstance(v, bool | int | float | str):
        return v
    return str(v)


def planner_metadata() -> list[dict[str, Any]]:
    """Every registered planner with its metadata and constructor parameters (``spec.parameters()``,
    read from the constructor's signature): the page builds its controls from this alone."""
    from bugnav import planners

    out = []
    for spec in planners():
        params = []
        for name, default in spec.parameters().items():  # the constructor's signature: the one source
            params.append({"name": name, "default": _param_default(default),
                           "type": type(default).__name__ if default is not None else "any"})
        out.append({"name": spec.name, "robot": spec.robot, "complete": spec.complete, "paper": spec.paper,
                    "sensors": spec.sensors, "bound_text": spec.bound_text, "description": spec.description,
                    "params": params})
    return out


def check_runs(runs: Any) -> list[dict[str, Any]]:
    from bugnav import planners

    if not isinstance(runs, list) or not runs:
        raise ApiError(400, "runs must be a non-empty list of {planner, direction, params}")
    if len(runs) > MAX_RUNS:
        raise ApiError(413, f"at most {MAX_RUNS} runs in one request, got {len(runs)}")
    reg = planners()
    out = []
    for i, r in enumerate(runs):
        if not isinstance(r, dict):
            raise ApiError(400, f"run {i}: expected a mapping {{planner, direction, params}}")
        name = r.get("planner")
        if not isinstance(name, str) or name.lower() not in reg:
            raise ApiError(400, f"run {i}: unknown planner {name!r}; known planners: {', '.join(reg.names())}")
        direction = r.get("direction")
        if direction not in (None, "", "left", "right"):
            raise ApiError(400, f"run {i}: direction must be 'left' or 'right', not {direction!r}")
        params = r.get("params") or {}
        if not isinstance(params, dict):
            raise ApiError(400, f"run {i}: params must be a mapping")
        spec = reg.get(name)
        allowed = {p["name"] for p in next(m for m in planner_metadata() if m["name"] == spec.name)["params"]}
        clean = {}
        for k, v in params.items():
            if k not in allowed:
                raise ApiError(400, f"run {i}: planner {spec.name} has no parameter {k!r} "
                                    f"(has: {', '.join(sorted(allowed)) or 'none'})")
            if k == "direction":
                continue
            clean[k] = _param_value(v, f"run {i}: {k}")
        out.append({"planner": spec.name, "direction": direction or None, "params": clean})
    return out


def _param_value(v: Any, where: str) -> Any:
    if isinstance(v, str):
        t = v.strip().lower()
        if t in ("inf", "+inf", "infinity"):
            return math.inf
        if t in ("none", "null", ""):
            return None
        if t in ("true", "false"):
            return t == "true"
        try:
            return int(t)
        except ValueError:
            pass
        try:
            x = float(t)
        except ValueError:
            return v
        if not math.isfinite(x):
            raise ApiError(400, f"{where}: {v!r} is not a usable number")
        return x
    if v is None or isinstance(v, bool | int | float):
        return v
    raise ApiError(400, f"{where}: expected a number, a boolean or a word, got {type(v).__name__}")


# ------------------------------------------------------------------------------------------- jobs


@dataclass
class Job:
    id: str
    proc: Any
    conn: Any
    started: float
    status: str = "running"
    data: Any = None
    error: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    def poll(self, timeout: float) -> None:
        if self.status != "running":
            return
        try:
            if self.conn.poll():
                kind, payload = self.conn.recv()
                if kind == "ok":
                    self.status, self.data = "done", payload
                else:
                    self.status, self.error = "error", payload
                self.proc.join(5)
                self.conn.close()
                return
        except (EOFError, OSError):
            pass
        if not self.proc.is_alive():
            self.status, self.error = "error", f"the run's worker process ended (exit code {self.proc.exitcode})"
        elif time.monotonic() - self.started > timeout:
            self.cancel()
            self.status, self.error = "timeout", f"the run took longer than {timeout:g} s and was stopped"

    def cancel(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join(5)
        self.status = "cancelled"

    def view(self) -> dict[str, Any]:
        d: dict[str, Any] = {"id": self.id, "status": self.status, "elapsed": time.monotonic() - self.started}
        if self.status == "done":
            d["data"] = self.data
        if self.error:
            d["error"] = self.error
        return d


class Jobs:
    def __init__(self, timeout: float):
        self.timeout = timeout
        self.jobs: dict[str, Job] = {}
        self.ids = itertools.count(1)
        self._ctx = None
        self.lock = threading.Lock()

    def ctx(self):
        if self._ctx is None:
            ctx = multiprocessing.get_context("forkserver")
            ctx.set_forkserver_preload(["bugnav.web.preload"])
            self._ctx = ctx
        return self._ctx

    def start(self, scene_data: dict[str, Any], runs: list[dict[str, Any]], optimal: bool) -> Job:
        active = [j for j in self.jobs.values() if j.status == "running"]
        for j in active:
            j.poll(self.timeout)
        if sum(j.status == "running" for j in active) >= MAX_JOBS:
            raise ApiError(429, f"{MAX_JOBS} runs are in progress; wait for one or cancel it")
        from bugnav.web.worker import run_job

        with self.lock:
            ctx = self.ctx()
            parent, child = ctx.Pipe(duplex=False)
            proc = ctx.Process(target=run_job, args=(child, scene_data, runs, optimal), daemon=True)
            proc.start()
        child.close()
        job = Job(id=str(next(self.ids)), proc=proc, conn=parent, started=time.monotonic())
        self.jobs[job.id] = job
        while len(self.jobs) > 50:  # forget the oldest finished jobs
            old = next((k for k, j in self.jobs.items() if j.status != "running"), None)
            if old is None:
                break
            del self.jobs[old]
        return job

    def warm(self) -> None:
        """Start the fork server, which imports bugnav and compiles its kernels once."""
        from bugnav.web.worker import noop

        with self.lock:  # a run asked for meanwhile waits here until the fork server is up
            p = self.ctx().Process(target=noop, daemon=True)
            p.start()
        p.join(120)

    def get(self, job_id: str) -> Job:
        job = self.jobs.get(job_id)
        if job is None:
            raise ApiError(404, f"no run {job_id!r}")
        job.poll(self.timeout)
        return job

    def shutdown(self) -> None:
        for j in self.jobs.values():
            if j.status == "running":
                j.cancel()


# ---------------------------------------------------------------------------------------- the app


async def _body(request: Request) -> Any:
    ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if ctype != "application/json":  # a cross-site form or no-cors fetch cannot send this without a preflight
        raise ApiError(415, f"request body must be sent as application/json, not {ctype or 'no content type'}")
    n = request.headers.get("content-length")
    if n is not None and n.isdigit() and int(n) > MAX_BODY:
        raise ApiError(413, f"request body larger than {MAX_BODY} bytes")
    raw = b""
    async for chunk in request.stream():
        raw += chunk
        if len(raw) > MAX_BODY:
            raise ApiError(413, f"request body larger than {MAX_BODY} bytes")
    try:
        return json.loads(raw or b"null")
    except (ValueError, RecursionError) as exc:
        raise ApiError(400, f"request body is not valid JSON: {_one_line(str(exc))}") from None


def _obj(body: Any) -> dict[str, Any]:
    if not isinstance(body, dict):
        raise ApiError(400, "request body must be a JSON object")
    return body


LOOPBACK_HOSTS = ("127.0.0.1", "localhost", "::1", "[::1]")


class HostCheck:
    """Answer only requests whose Host header names this server (DNS rebinding: a web page of another
    site that resolves its name to 127.0.0.1 gets a 421 JSON error). ``hosts`` None: any host."""

    def __init__(self, app: Any, hosts: tuple[str, ...] | None):
        self.app = app
        self.hosts = hosts

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        if scope["type"] == "http" and self.hosts is not None:
            host = dict(scope.get("headers") or []).get(b"host", b"").decode("latin-1")
            name = host.rsplit(":", 1)[0] if not host.endswith("]") else host
            if name.lower() not in self.hosts:
                resp = JSONResponse({"error": f"host {host!r} is not this server's address "
                                              f"(allowed: {', '.join(self.hosts)})"}, status_code=421)
                await resp(scope, receive, send)
                return
        await self.app(scope, receive, send)


def create_app(root: str | os.PathLike[str] = ".", scene: str | None = None, *,
               run_timeout: float = RUN_TIMEOUT, warm: bool = True,
               hosts: tuple[str, ...] | None = LOOPBACK_HOSTS) -> Starlette:
    """The ASGI app serving ``root``; ``scene`` (a file inside ``root`` or a built-in name) is shown
    first. ``hosts``: the names the Host header may give (None: any, for a server on all addresses)."""
    folder = Folder(root)
    jobs = Jobs(run_timeout)
    initial = None
    if scene:
        initial = _initial_scene(scene, folder)

    async def index(request: Request) -> Response:
        from bugnav.web.page import editor_page

        return HTMLResponse(editor_page())

    async def api_planners(request: Request) -> Response:
        return JSONResponse({"planners": planner_metadata()})

    async def api_scenes(request: Request) -> Response:
        from bugnav.scenes.generators import GENERATORS, generator_params
        from bugnav.scenes.library import builtin_names

        gens = [{"name": k, "params": {p: _param_default(v) for p, v in generator_params(k).items()}}
                for k in GENERATORS]
        return JSONResponse({"builtin": builtin_names(), "generators": gens, "files": folder.scene_files(),
                             "root": str(folder.root), "initial": initial})

    async def api_load(request: Request) -> Response:
        body = _obj(await _body(request))
        source = body.get("source")
        if source == "builtin":
            from bugnav.scenes.library import builtin_names, load_builtin

            name = body.get("name")
            if name not in builtin_names():
                raise ApiError(404, f"{name!r}: no such built-in scene")
            sc = load_builtin(name)
        elif source == "generate":
            sc = _generate(body)
        elif source == "file":
            sc = load_file_scene(body.get("path"), folder)
        elif source == "text":
            sc = _from_text(body, folder)
        else:
            raise ApiError(400, "source must be 'builtin', 'generate', 'file' or 'text'")
        return JSONResponse(scene_payload(sc))

    async def api_validate(request: Request) -> Response:
        body = _obj(await _body(request))
        sc = await asyncio.to_thread(build_scene, body.get("scene"), folder)
        from bugnav.io.scene_file import dump_scene_text

        return JSONResponse({"ok": True, "D": sc.D, "yaml": dump_scene_text(sc, "yaml")})

    async def api_shortest(request: Request) -> Response:
        body = _obj(await _body(request))
        sc = build_scene(body.get("scene"), folder)
        from bugnav import reachable, shortest_path

        length, path = await asyncio.to_thread(shortest_path, sc)
        ok = math.isfinite(length)
        return JSONResponse({"length": length if ok else None, "path": [list(p) for p in path] if ok else [],
                             "reachable": bool(reachable(sc)), "D": sc.D})

    async def api_save(request: Request) -> Response:
        body = _obj(await _body(request))
        sc = build_scene(body.get("scene"), folder)
        target = folder.resolve(body.get("path"), "path")
        if target.suffix.lower() not in SCENE_SUFFIXES:
            raise ApiError(400, f"{body.get('path')}: a scene file ends in .yaml, .yml or .json")
        if target.exists() and not body.get("overwrite"):
            raise ApiError(409, f"{folder.relative(target)} exists; save again with overwrite to replace it")
        if not target.parent.is_dir():
            raise ApiError(404, f"{folder.relative(target.parent)}: no such folder in the served folder")
        from bugnav.io.scene_file import dump_scene_text, save_scene

        try:
            save_scene(sc, target)
        except BugnavError as exc:
            raise ApiError(400, _one_line(str(exc))) from None
        return JSONResponse({"path": folder.relative(target), "yaml": dump_scene_text(sc, "yaml")})

    async def api_run(request: Request) -> Response:
        body = _obj(await _body(request))
        sc = await asyncio.to_thread(build_scene, body.get("scene"), folder)
        runs = check_runs(body.get("runs"))
        # in a thread: the first start may wait for the fork server's warm-up
        job = await asyncio.to_thread(jobs.start, _scene_file_data(sc), runs, bool(body.get("optimal", True)))
        if body.get("wait"):
            while job.status == "running":
                await asyncio.sleep(0.05)
                job.poll(jobs.timeout)
        return JSONResponse(job.view(), status_code=200 if job.status in ("running", "done") else 422)

    async def api_job(request: Request) -> Response:
        return JSONResponse(jobs.get(request.path_params["job"]).view())

    async def api_cancel(request: Request) -> Response:
        job = jobs.get(request.path_params["job"])
        if job.status == "running":
            job.cancel()
        return JSONResponse(job.view())

    async def api_error(request: Request, exc: Exception) -> Response:
        if isinstance(exc, ApiError):
            return JSONResponse({"error": exc.message, **exc.extra}, status_code=exc.status)
        if isinstance(exc, HTTPException):
            return JSONResponse({"error": _one_line(exc.detail or "error")}, status_code=exc.status_code)
        if isinstance(exc, BugnavError):
            return JSONResponse({"error": _one_line(str(exc))}, status_code=400)
        return JSONResponse({"error": f"internal error: {type(exc).__name__}: {_one_line(str(exc))}"},
                            status_code=500)

    routes = [
        Route("/", index),
        Route("/favicon.ico", lambda request: Response(status_code=204)),
        Route("/api/planners", api_planners),
        Route("/api/scenes", api_scenes),
        Route("/api/load", api_load, methods=["POST"]),
        Route("/api/validate", api_validate, methods=["POST"]),
        Route("/api/shortest", api_shortest, methods=["POST"]),
        Route("/api/save", api_save, methods=["POST"]),
        Route("/api/run", api_run, methods=["POST"]),
        Route("/api/job/{job}", api_job),
        Route("/api/job/{job}/cancel", api_cancel, methods=["POST"]),
    ]
    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette):
        # start the fork server (and its warm-up) now, in the background, rather than at the first run
        warming = asyncio.create_task(asyncio.to_thread(jobs.warm)) if warm else None
        yield
        if warming is not None and not warming.done():
            warming.cancel()
        jobs.shutdown()

    app = Starlette(routes=routes, exception_handlers={Exception: api_error, ApiError: api_error,
                                                       HTTPException: api_error},
                    lifespan=lifespan, middleware=[Middleware(HostCheck, hosts=hosts)])
    app.state.folder = folder
    app.state.jobs = jobs
    return app


def _scene_file_data(sc) -> dict[str, Any]:
    """A validated scene as scene-file data for the worker (which validates it again, as a file)."""
    d = sc.to_data()
    d.pop("meta", None)
    return _jsonable(d)


def _initial_scene(scene: str, folder: Folder) -> dict[str, Any]:
    from bugnav.scenes.library import builtin_names, load_builtin

    p = Path(scene)
    if not p.exists() and scene in builtin_names():
        return scene_payload(load_builtin(scene))
    from bugnav.io.files import missing_reason

    why = missing_reason(p)
    if why is not None and why != "does not exist":  # a symlink loop, a broken link: named as given
        raise BugnavError(f"{scene}: {why}")
    try:
        rel = folder.relative(Path(os.path.realpath(p)))
    except ValueError:
        raise BugnavError(f"{scene}: outside the served folder {folder.root} (serve its folder with --root)") \
            from None
    try:
        return scene_payload(load_file_scene(rel, folder))
    except ApiError as exc:
        raise BugnavError(exc.message) from None


def _generate(body: dict[str, Any]):
    from shapely.errors import GEOSException

    from bugnav.scenes.generators import GENERATORS, generate

    kind = body.get("generator")
    if kind not in GENERATORS:
        raise ApiError(400, f"unknown generator {kind!r}{did_you_mean(kind, list(GENERATORS))}; generators: "
                            f"{', '.join(GENERATORS)}")
    seed = body.get("seed", 0)
    if isinstance(seed, str) and seed.strip().isdigit():
        seed = int(seed)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise ApiError(400, f"generator: seed must be an integer >= 0, got {seed!r}")
    params = body.get("params") or {}
    if not isinstance(params, dict):
        raise ApiError(400, "generator: params must be a mapping")
    params = {k: _param_value(v, f"generator {kind}: {k}") for k, v in params.items() if v not in ("", None)}
    try:
        return generate(kind, seed, 1, **params)[0]
    except SceneError as exc:
        raise ApiError(422, _one_line(str(exc))) from None
    except (TypeError, ValueError, KeyError, ArithmeticError, GEOSException) as exc:
        raise ApiError(422, f"generator {kind!r} rejected its parameters {params}: {_one_line(str(exc))}") from None


def _from_text(body: dict[str, Any], folder: Folder):
    """A scene file's text the user picked in the browser (``name`` is its file name)."""
    from bugnav.io.scene_file import parse_scene_text

    text = body.get("text")
    name = body.get("name") or "upload.yaml"
    if not isinstance(text, str) or not isinstance(name, str):
        raise ApiError(400, "text and name must be strings")
    name = os.path.basename(name) or "upload.yaml"
    try:
        import yaml

        doc = yaml.safe_load(text) if name.lower().endswith((".yaml", ".yml")) else None
    except Exception:
        doc = None
    if isinstance(doc, dict) and "map" in doc and "image" not in doc:
        return _map_scene(doc, folder, name)
    try:
        return parse_scene_text(text, source=name, default_name=Path(name).stem)
    except SceneError as exc:
        msg = _one_line(str(exc))
        raise ApiError(422, msg, obstacles=offending_obstacles(msg.removeprefix(name + ":"))) from None
