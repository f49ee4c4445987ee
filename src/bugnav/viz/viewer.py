"""Self-contained HTML viewers of runs: one file, scripts and styles inline, no network.

``html(results, scene)`` returns the text of one page that plays back every run on the scene (SVG, zoom
and pan, a slider, play/pause/speed, the robot, what a range sensor or the LIDAR senses at that
instant, the events H_i / L_i / Q_m in a clickable list, outcome, length beside bound and optimum).
``write_viewers(out, groups)`` writes one page per scene and an ``index.html`` linking them.

The page stores the runs, not frames: the path (and, for the vehicle, headings, times and a budget of
LIDAR scans), so a 300 s vehicle run stays well under 2 MB. This module never imports matplotlib.
"""

from __future__ import annotations

import html as _html
import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

from bugnav.bench.results import display_text

__all__ = ["html", "viewer_data", "run_data", "scene_data", "write_viewers", "index_html", "page",
           "asset", "SCAN_BUDGET"]

# At most this many LIDAR range values are stored per vehicle run (scans are subsampled in time to
# fit): 150 000 values in centimetres are about 0.6 MB of JSON.
SCAN_BUDGET = 150_000
# Vehicle paths are stored to this many decimals (1e-6 m); point-robot paths at full precision.
VEHICLE_DECIMALS = 6


def asset(name: str) -> str:
    """The text of a bundled asset (``viewer.js``, ``viewer.css``)."""
    return resources.files("bugnav.viz").joinpath("assets", name).read_text(encoding="utf-8")


def _finite(x: Any) -> float | None:
    if x is None:
        return None
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def scene_data(scene: Any) -> dict[str, Any]:
    return {
        "name": scene.name,
        "start": [float(scene.start[0]), float(scene.start[1])],
        "goal": [float(scene.goal[0]), float(scene.goal[1])],
        "obstacles": [{"shell": [[float(x), float(y)] for x, y in o.shell],
                       "holes": [[[float(x), float(y)] for x, y in h] for h in o.holes]} for o in scene.obstacles],
    }


def _spec(name: str) -> Any:
    from bugnav import planners

    reg = planners()
    return reg.get(name) if name in reg else None


def _event_names(d: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Events with the papers' names: hit -> H_i, leave -> L_i (Bug1: L_i = Q_m, and Q_m where the
    loop first passed it), the rest by kind."""
    path = d.get("path") or []
    out: list[dict[str, Any]] = []
    counts: dict[str, int] = {}
    titles = {"hit": "H", "leave": "L"}
    bug1 = str(d.get("planner", "")).startswith("bug1")
    last_hit = None
    for e in d.get("events") or []:
        kind = str(e.get("kind", "?"))
        counts[kind] = counts.get(kind, 0) + 1
        n = counts[kind]
        idx = int(e.get("path_index", 0))
        idx = max(0, min(idx, len(path) - 1)) if path else 0
        pt = e.get("point") or (path[idx] if path else [0, 0])
        note = str(e.get("note", "") or "")
        if kind in titles:
            name = f"{titles[kind]}_{n}"
        elif kind == "unreachable":
            name = "T unreachable"
        elif kind == "vertex":
            name = f"V_{n}"
        else:
            name = kind if n == 1 else f"{kind} {n}"
        if kind == "hit":
            last_hit = idx
        if kind == "leave" and bug1:
            q = _first_visit(path, pt, last_hit if last_hit is not None else 0, idx)
            if q is not None and q[1] < _arc(path, idx) - 1e-12:
                out.append({"kind": "qm", "name": f"Q_m ({n})", "index": q[0], "s": q[1], "x": float(pt[0]),
                            "y": float(pt[1]),
                            "note": "first pass of the point of the loop closest to T (later L_i)"})
            name = f"L_{n} = Q_m"
        out.append({"kind": kind, "name": name, "index": idx, "x": float(pt[0]), "y": float(pt[1]), "note": note})
    out.sort(key=lambda e: e["index"])
    return out


def _arc(path: Sequence[Any], idx: int) -> float:
    return math.fsum(math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(path[:idx], path[1:idx + 1], strict=False))


def _first_visit(path: Sequence[Any], pt: Sequence[float], lo: int, hi: int) -> tuple[int, float] | None:
    """The first point of ``path`` between vertices ``lo`` and ``hi`` that passes ``pt``: (segment start
    index, arc length at ``pt``); None if it does not."""
    span = max((abs(float(c)) for p in path for c in p), default=1.0)
    tol = 1e-9 * max(span, 1.0)
    s = _arc(path, max(lo, 0))
    for j in range(max(lo, 0), min(hi, len(path) - 1)):
        a, b = path[j], path[j + 1]
        dx, dy = b[0] - a[0], b[1] - a[1]
        seg = math.hypot(dx, dy)
        u = 0.0 if seg == 0 else max(0.0, min(seg, ((pt[0] - a[0]) * dx + (pt[1] - a[1]) * dy) / seg))
        qx, qy = (a[0], a[1]) if seg == 0 else (a[0] + u * dx / seg, a[1] + u * dy / seg)
        if math.hypot(qx - pt[0], qy - pt[1]) <= tol:
            return j, s + u
        s += seg
    return None


def _vehicle_times(n: int, extra: Mapping[str, Any]) -> list[float]:
    dt = float(extra.get("dt", 0.1))
    end = float(extra.get("sim_time", dt * max(n - 1, 0)))
    t = [round(i * dt, 6) for i in range(n)]
    if n:
        t[-1] = round(end, 6)
    return t


def _lidar(extra: Mapping[str, Any], npath: int, budget: int) -> dict[str, Any] | None:
    scans = extra.get("scans")
    lid = extra.get("lidar") or {}
    if not scans:
        return None
    index = list(extra.get("scan_index") or range(len(scans)))
    beams = len(scans[0][1]) if len(scans[0]) > 1 else 0
    if beams == 0:
        return None
    stride = max(1, math.ceil(len(scans) * beams / budget))
    keep = list(range(0, len(scans), stride))
    if keep[-1] != len(scans) - 1:
        keep.append(len(scans) - 1)
    angles = [round(float(a), 6) for a in scans[0][0]]
    max_range = float(lid.get("max_range", 10.0))
    ranges = []
    for k in keep:
        ranges.append([int(round(100.0 * min(max(float(r), 0.0), max_range))) if math.isfinite(float(r))
                       else int(round(100 * max_range)) for r in scans[k][1]])
    dt = float(extra.get("dt", 0.1))
    return {
        "kind": "lidar", "index": [min(int(index[k]), npath - 1) for k in keep], "angles": angles,
        "ranges": ranges, "scale": 0.01, "max_range": max_range, "ray_every": max(1, beams // 90),
        "note": f"LIDAR: {beams} beams, range {max_range:g} m; the scan shown is the one the planner "
                f"received (every {stride * dt:g} s of simulated time stored, in cm)",
    }


def run_data(result: Any, label: str | None = None, scan_budget: int = SCAN_BUDGET) -> dict[str, Any]:
    """One run as the viewer's JSON data (``result``: a Result or its ``to_dict()``)."""
    d = result.to_dict() if hasattr(result, "to_dict") else dict(result)
    extra = d.get("extra") or {}
    vehicle = "sim_time" in extra
    path = [[float(p[0]), float(p[1])] for p in d.get("path") or []]
    if vehicle:
        path = [[round(x, VEHICLE_DECIMALS), round(y, VEHICLE_DECIMALS)] for x, y in path]
    spec = _spec(str(d.get("planner", "")))
    direction = d.get("direction")
    out: dict[str, Any] = {
        "label": label or (str(d.get("planner")) + (f" ({direction})" if direction else "")),
        "planner": d.get("planner"),
        "robot": "vehicle" if vehicle else "point",
        "direction": direction,
        "outcome": d.get("outcome"),
        "reason": d.get("reason") or "",
        "length": _finite(d.get("path_length")),
        "bound": _finite(d.get("bound")),
        "bound_text": spec.bound_text if spec is not None else "",
        "universal_lower_bound": _finite(d.get("universal_lower_bound")),
        "optimal": _finite(d.get("optimal_length")),
        "ratio": _finite(d.get("ratio")),
        "D": _finite(d.get("D")),
        "wall_time": _finite(d.get("wall_time")),
        "params": _plain(d.get("params") or {}),
        "path": path,
        "t": None,
        "events": _event_names(d),
        "sensor": None,
    }
    if vehicle:
        out["t"] = _vehicle_times(len(path), extra)
        for e in out["events"]:
            e["t"] = out["t"][e["index"]] if out["t"] else 0.0
        out["robot_radius"] = _finite((extra.get("robot") or {}).get("radius"))
        sensor = _lidar(extra, len(path), scan_budget) or {
            "kind": "none", "note": "no LIDAR scans recorded for this run"}
        poses = extra.get("poses")
        if poses and len(poses) == len(path):
            sensor["headings"] = [round(float(p[2]), 5) for p in poses]
        out["sensor"] = sensor
        out["sim_time"] = _finite(extra.get("sim_time"))
    else:
        cum = [0.0]
        for a, b in zip(path, path[1:], strict=False):
            cum.append(cum[-1] + math.hypot(b[0] - a[0], b[1] - a[1]))
        for e in out["events"]:
            e["t"] = e.pop("s", None) if "s" in e else (cum[e["index"]] if cum and path else 0.0)
        params = d.get("params") or {}
        if "max_range" in params:
            R = _finite(params.get("max_range"))
            out["sensor"] = {"kind": "range", "R": R,
                             "note": ("range sensor R = " + (f"{R:g}" if R is not None else "∞")
                                      + "; shaded: what it sees from here (rays cast on the exact scene)")}
    return out


def _plain(x: Any) -> Any:
    if isinstance(x, Mapping):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_plain(v) for v in x]
    if isinstance(x, float):
        return x if math.isfinite(x) else str(x)
    if x is None or isinstance(x, bool | int | str):
        return x
    return str(x)


def viewer_data(scene: Any, results: Iterable[Any], *, optimal: bool = True, title: str | None = None,
                optimum: tuple[float, list[Any]] | None = None) -> dict[str, Any]:
    """The viewer's data: the scene, every run and (``optimal``) the exact shortest path."""
    runs = [run_data(r) for r in results]
    opt = None
    if optimum is None and optimal:
        from bugnav import shortest_path

        optimum = shortest_path(scene)
    if optimum is not None and math.isfinite(optimum[0]):
        opt = {"length": float(optimum[0]), "path": [[float(p[0]), float(p[1])] for p in optimum[1]]}
        for r in runs:
            if r["optimal"] is None:
                r["optimal"] = opt["length"]
                if r["outcome"] == "reached" and r["length"] is not None and opt["length"] > 0:
                    r["ratio"] = r["length"] / opt["length"]
    return {"title": title or scene.name, "scene": scene_data(scene), "D": float(scene.D), "optimum": opt,
            "runs": runs}


def _json_for_script(data: Any) -> str:
    text = json.dumps(data, allow_nan=False, separators=(",", ":"), ensure_ascii=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _text(value: Any) -> str:
    """Text in a page: control characters escaped (:func:`~bugnav.bench.results.display_text`, the one
    helper of every renderer: a name may come from a results file), then HTML-escaped."""
    return _html.escape(display_text(value))


def page(title: str, body: str, *, scripts: Sequence[str] = (), styles: Sequence[str] = ()) -> str:
    """A complete HTML page with the given inline scripts and styles."""
    css = "\n".join(f"<style>\n{s}\n</style>" for s in styles)
    js = "\n".join(f"<script>\n{s}\n</script>" for s in scripts)
    return (f"<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
            f"<title>{_text(title)}</title>\n{css}\n</head>\n<body>\n{body}\n{js}\n</body>\n</html>\n")


_PAGE_CSS = "body { margin: 12px; } h1 { font: 600 18px system-ui, sans-serif; margin: 0 0 8px 0; }"


def html(results: Any, scene: Any = None, *, title: str | None = None, optimal: bool = True) -> str:
    """One self-contained HTML page playing back ``results`` (a Result or a list of them, all on one
    scene). ``scene``: the Scene they ran on (default: the built-in scene named by the first result)."""
    if hasattr(results, "to_dict") or isinstance(results, Mapping):
        results = [results]
    results = list(results)
    if not results:
        raise ValueError("html(): no results to show")
    if scene is None:
        from bugnav.scenes.library import resolve_scene

        name = results[0]["scene"] if isinstance(results[0], Mapping) else results[0].scene
        scene = resolve_scene(name)
    data = viewer_data(scene, results, optimal=optimal, title=title)
    head = f"<h1>bugnav — {_text(data['title'])}</h1>"
    body = (f"{head}\n<div id=\"bn-root\"></div>\n"
            f"<script id=\"bn-data\" type=\"application/json\">{_json_for_script(data)}</script>")
    boot = ("window.viewer = BugnavViewer.create(document.getElementById('bn-root'), "
            "JSON.parse(document.getElementById('bn-data').textContent));")
    return page(f"bugnav: {data['title']}", body, scripts=[asset("viewer.js"), boot],
                styles=[asset("viewer.css"), _PAGE_CSS])


def _safe_name(name: str) -> str:
    keep = "".join(c if c.isalnum() or c in "-_." else "_" for c in name).strip(".")
    return keep or "scene"


def index_html(title: str, rows: Sequence[Mapping[str, Any]], notes: Sequence[str] = ()) -> str:
    """An index page: one row per scene (``href``, ``scene``, ``runs``: [(label, outcome, length)])."""
    out = [f"<h1>{_text(title)}</h1>"]
    if notes:
        out.append("<ul class=\"notes\">" + "".join(f"<li>{_text(n)}</li>" for n in notes) + "</ul>")
    out.append("<table><thead><tr><th>scene</th><th>runs (outcome, length)</th></tr></thead><tbody>")
    for r in rows:
        runs = "; ".join(f"{_text(str(lab))}: {_text(str(oc))}"
                         + (f" {ln:.3f}" if isinstance(ln, int | float) and math.isfinite(ln) else "")
                         for lab, oc, ln in r.get("runs", ()))
        cell = (f"<a href=\"{_html.escape(r['href'], quote=True)}\">{_text(r['scene'])}</a>" if r.get("href")
                else _text(r["scene"]) + (f" <i>({_text(r['why'])})</i>" if r.get("why") else ""))
        out.append(f"<tr><td>{cell}</td><td>{runs}</td></tr>")
    out.append("</tbody></table>")
    css = ("body { font: 14px/1.4 system-ui, sans-serif; margin: 16px; } table { border-collapse: collapse; } "
           "td, th { border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; } "
           "h1 { font-size: 20px; }")
    return page(title, "\n".join(out), styles=[css])


def write_viewers(out_dir: str | os.PathLike[str], groups: Iterable[tuple[Any, Sequence[Any]]], *,
                  title: str = "bugnav runs", optimal: bool = True, notes: Sequence[str] = (),
                  skipped: Sequence[tuple[str, str]] = (), pages: str = "") -> Path:
    """Write ``<scene>.html`` for each ``(scene, results)`` (in the subfolder ``pages`` of ``out_dir`` if
    given) and ``out_dir/index.html`` linking them all. ``skipped``: (scene name, why) rows listed
    without a viewer. Returns the index's path."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    folder = out / pages if pages else out
    folder.mkdir(parents=True, exist_ok=True)
    rows = []
    used: set[str] = set()
    for scene, results in groups:
        base = _safe_name(scene.name)
        k = 2
        while base.lower() in used or base.lower() == "index":
            base = f"{_safe_name(scene.name)}-{k}"
            k += 1
        used.add(base.lower())
        fname = f"{base}.html"
        (folder / fname).write_text(html(list(results), scene, optimal=optimal), encoding="utf-8")
        href = f"{pages}/{fname}" if pages else fname
        rows.append({"scene": scene.name, "href": href, "runs": [_row(r) for r in results]})
    rows += [{"scene": name, "href": None, "why": why, "runs": []} for name, why in skipped]
    index = out / "index.html"
    index.write_text(index_html(title, rows, notes), encoding="utf-8")
    return index


def _row(r: Any) -> tuple[str, str, float | None]:
    d = r if isinstance(r, Mapping) else r.to_dict()
    direction = d.get("direction")
    return (str(d.get("planner")) + (f" ({direction})" if direction else ""), str(d.get("outcome")),
            _finite(d.get("path_length")))
