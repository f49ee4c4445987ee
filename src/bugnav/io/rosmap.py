"""ROS map_server occupancy maps (YAML + PGM/PNG image) -> obstacles in metres, and map scene files.

Map YAML keys (as nav2's map_server reads them): ``image`` (path, relative to the YAML file unless
absolute), ``resolution`` (metres per pixel), ``origin`` ``[x, y, yaw]`` (the pose of the lower-left
pixel's lower-left corner), ``occupied_thresh``, ``free_thresh``, ``negate`` (0/1 or bool; default 0
when absent) and ``mode`` (``trinary`` - the default -, ``scale`` or ``raw``). Other keys are ignored.

Decoding follows nav2's ``loadMapFromFile`` pixel by pixel:

* ``shade`` = mean of the pixel's R, G, B values / 255 (a grey pixel: its value / 255). In trinary
  mode an image with an alpha channel also averages in the alpha value (255 = opaque), as nav2 does.
* ``p = shade`` if ``negate`` else ``p = 1 - shade`` (so with negate 0, ``p = (255 - v) / 255``).
* trinary: ``p > occupied_thresh`` -> 100 (occupied); ``p < free_thresh`` -> 0 (free); else -1 (unknown).
* scale: a pixel that is not fully opaque -> -1; ``p > occupied_thresh`` -> 100; ``p < free_thresh`` ->
  0; else ``rint(100 (p - free_thresh) / (occupied_thresh - free_thresh))`` (1..99).
* raw: ``v = round(255 shade)``; 0..100 -> v, else -1 (``negate`` does not apply).

The result (:attr:`RosMap.occupancy`, int8, row 0 = the image's TOP row) equals nav2's OccupancyGrid
``data`` after flipping rows (nav2 stores the BOTTOM row first: ``occupancy[::-1].ravel()``).

Obstacles: a cell is blocked when it is occupied (100). Unknown cells (-1) and, in scale/raw mode,
partly occupied cells (1..99) are blocked too by default (``unknown="blocked"``: the robot stays where
the map says free) or free with ``unknown="free"``. The grid becomes polygons by
:mod:`bugnav.io.grid` (corner contacts block, a one-pixel frame round the map) with
``cell_size = resolution`` and the map's lower-left corner at ``(origin.x, origin.y)``. A nonzero
``yaw`` rotates the whole map by ``yaw`` radians (counter-clockwise) about that corner, as the
OccupancyGrid origin pose means; start and goal are given in the same (world) frame.

Map scene file (read by :func:`load_ros_scene`): a small YAML mapping that references a map::

    map: maps/tb3_sandbox.yaml   # required; relative to this file unless absolute
    start: [-2.0, -0.5]          # required; metres, world frame
    goal: [1.5, 0.5]             # required
    name: sandbox                # optional; default: the file's stem
    unknown: blocked             # optional; blocked (default) or free
    frame: true                  # optional; enclose the map in a frame (default true)
    downsample: 1                # optional; K: plan on blocks of K x K pixels (default 1)

Big images: an image above ``max_pixels`` (default :data:`MAX_PIXELS`, 25 M pixels) is refused with
one line before any pixel is decoded (a PGM header may declare any size); below it, the image is
decoded in strips of rows, so memory is the image at its own depth plus one byte per pixel.
``downsample=K`` reduces the grid conservatively (a block is occupied if any pixel is).
"""

from __future__ import annotations

import math
import os
import threading
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely

from bugnav.errors import SceneError, did_you_mean
from bugnav.io.files import open_regular, read_regular
from bugnav.io.grid import grid_to_obstacles
from bugnav.io.yaml_load import AmbiguousNumber, load_yaml, plain
from bugnav.world.scene import Obstacle, Scene
from bugnav.world.validate import default_max_vertices

MODES = ("trinary", "scale", "raw")
OCCUPIED, FREE, UNKNOWN = 100, 0, -1


@dataclass(frozen=True, eq=False)
class RosMap:
    """A decoded map_server map. ``occupancy``: int8 (H, W), row 0 = the image's top row."""

    source: str
    image: str
    resolution: float
    origin: tuple[float, float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str
    occupancy: np.ndarray = field(repr=False)
    downsample: int = 1  # K: each cell is K x K pixels of the image (resolution is already K times coarser)

    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.occupancy.shape[0]), int(self.occupancy.shape[1]))

    def blocked(self, unknown: str = "blocked") -> np.ndarray:
        """Bool grid (row 0 = top): occupied cells, plus unknown/partial ones if ``unknown="blocked"``."""
        _check_unknown(unknown, self.source)
        if unknown == "blocked":
            return self.occupancy != FREE
        return self.occupancy == OCCUPIED

    def obstacles(self, unknown: str = "blocked", frame: bool = True,
                  max_vertices: int | None = None) -> list[Obstacle]:
        """Obstacles in metres (world frame, ``yaw`` applied); more than ``max_vertices`` (default: the
        validation limit) is a one-line SceneError suggesting ``downsample``."""
        limit = default_max_vertices() if max_vertices is None else max_vertices
        obs = grid_to_obstacles(self.blocked(unknown), cell_size=self.resolution,
                                origin=self.origin[:2], row0="top", frame=frame, max_vertices=limit,
                                source=f"{self.source} (try downsample=K / --downsample K)")
        yaw = self.origin[2]
        if yaw == 0.0:
            return obs
        return [_rotate(o, self.origin[0], self.origin[1], yaw) for o in obs]

    def to_world(self, col: float, row_from_bottom: float) -> tuple[float, float]:
        """World point of map coordinates (in pixels from the lower-left corner)."""
        ox, oy, yaw = self.origin
        u, v = col * self.resolution, row_from_bottom * self.resolution
        c, s = math.cos(yaw), math.sin(yaw)
        return (ox + c * u - s * v, oy + s * u + c * v)

    def to_map(self, x: float, y: float) -> tuple[float, float]:
        """Map coordinates (pixels from the lower-left corner: column, row from bottom) of a world point."""
        ox, oy, yaw = self.origin
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = x - ox, y - oy
        return ((c * dx + s * dy) / self.resolution, (-s * dx + c * dy) / self.resolution)


def _rotate(o: Obstacle, ox: float, oy: float, yaw: float) -> Obstacle:
    c, s = math.cos(yaw), math.sin(yaw)

    def rot(ring):
        return tuple((ox + c * (x - ox) - s * (y - oy), oy + s * (x - ox) + c * (y - oy)) for x, y in ring)

    return Obstacle(rot(o.shell), tuple(rot(h) for h in o.holes))


def _check_unknown(unknown: str, source: str) -> None:
    if unknown not in ("blocked", "free"):
        raise SceneError(f"{source}: unknown must be 'blocked' or 'free', got {unknown!r}")


def decode_occupancy(pixels: np.ndarray, *, mode: str = "trinary", negate: bool = False,
                     occupied_thresh: float = 0.65, free_thresh: float = 0.196,
                     alpha: np.ndarray | None = None) -> np.ndarray:
    """nav2's pixel rule on an image: ``pixels`` (H, W) grey or (H, W, 3) RGB in 0..255, ``alpha``
    (H, W) 0..255 (255 = opaque) or None. Returns int8 (H, W): 100, 0, -1 or (scale/raw) 1..99."""
    px = np.asarray(pixels, dtype=np.float64)
    if px.ndim == 2:
        chans = [px, px, px]
    elif px.ndim == 3 and px.shape[2] == 3:
        chans = [px[..., 0], px[..., 1], px[..., 2]]
    else:
        raise SceneError(f"map image: expected grey (H, W) or RGB (H, W, 3) pixels, got shape {px.shape}")
    if mode not in MODES:
        raise SceneError(f"map image: mode must be one of {', '.join(MODES)}, got {mode!r}")
    if mode == "trinary" and alpha is not None:
        chans.append(np.asarray(alpha, dtype=np.float64))
    shade = (sum(chans) / len(chans)) / 255.0
    out = np.empty(px.shape[:2], dtype=np.int8)
    if mode == "raw":
        v = np.floor(shade * 255.0 + 0.5)
        ok = (v >= 0) & (v <= 100)
        out[...] = UNKNOWN
        out[ok] = v[ok].astype(np.int8)
        return out
    p = shade if negate else 1.0 - shade
    occ = p > occupied_thresh
    free = ~occ & (p < free_thresh)
    out[...] = UNKNOWN
    if mode == "scale":
        mid = ~occ & ~free
        if mid.any():
            frac = (p[mid] - free_thresh) / (occupied_thresh - free_thresh)
            out[mid] = np.rint(frac * 100.0).astype(np.int8)
    out[occ] = OCCUPIED
    out[free] = FREE
    if mode == "scale" and alpha is not None:
        out[np.asarray(alpha) != 255] = UNKNOWN
    return out


# The largest map image decoded by default: 25 million pixels (e.g. 5000 x 5000, 250 m x 250 m at
# 5 cm). Raise it with max_pixels= (bugnav import ros --max-pixels N); shrink a big map with
# downsample= (--downsample K). Decoding holds the image at its own depth (1 byte per pixel for grey)
# plus one byte per pixel of occupancy (1/K^2 with downsampling) and a strip of about a million
# pixels in float64 at a time.
MAX_PIXELS = 25_000_000
_STRIP_PIXELS = 1 << 20
_PIL_LOCK = threading.Lock()


def _pixel_limit_error(path: str, w: int, h: int, max_pixels: int) -> SceneError:
    return SceneError(f"{path}: image is {w} x {h} = {w * h:,} pixels, more than the limit of "
                      f"{max_pixels:,} pixels (raise it with --max-pixels N or max_pixels=N; "
                      f"--downsample K / downsample=K then plans on K x K blocks)")


def _open_image(f, path: str, max_pixels: int):
    """Pillow's lazy image (header read, no pixels decoded), refused above ``max_pixels``."""
    from PIL import Image

    with _PIL_LOCK, warnings.catch_warnings():
        warnings.simplefilter("ignore", Image.DecompressionBombWarning)
        saved = Image.MAX_IMAGE_PIXELS
        Image.MAX_IMAGE_PIXELS = None  # our own limit below, with a message that says what to do
        try:
            im = Image.open(f)
        finally:
            Image.MAX_IMAGE_PIXELS = saved
    w, h = im.size
    if w <= 0 or h <= 0:
        raise SceneError(f"{path}: image has no pixels ({w} x {h})")
    if w * h > max_pixels:
        im.close()
        raise _pixel_limit_error(path, w, h, max_pixels)
    return im


def _normalise(im):
    """The image in one of the modes decode handles: L, LA, RGB, RGBA, I;16*, I."""
    mode = im.mode
    if mode == "P":
        return im.convert("RGBA" if "transparency" in im.info else "RGB")
    if mode == "1":
        return im.convert("L")
    if mode == "PA":
        return im.convert("RGBA")
    return im


def _strip_pixels(arr: np.ndarray, mode: str, path: str) -> tuple[np.ndarray, np.ndarray | None]:
    if mode == "L":
        return arr.astype(np.float64), None
    if mode == "LA":
        return arr[..., 0].astype(np.float64), arr[..., 1].astype(np.float64)
    if mode == "RGB":
        return arr.astype(np.float64), None
    if mode == "RGBA":
        return arr[..., :3].astype(np.float64), arr[..., 3].astype(np.float64)
    if mode in ("I;16", "I;16B", "I;16L", "I"):
        return arr.astype(np.float64) * (255.0 / 65535.0), None
    raise SceneError(f"{path}: unsupported image mode {mode!r} (use grey, grey+alpha, RGB or RGBA)")


_SUPPORTED_MODES = ("L", "LA", "RGB", "RGBA", "I;16", "I;16B", "I;16L", "I")


def _reduce_blocks(occ: np.ndarray, k: int) -> np.ndarray:
    """Downsample occupancy by ``k`` (rows already aligned to whole blocks except at the top, columns
    from the left): a block is occupied if any pixel is, else unknown if any is, else the largest
    partial value, else free. Missing pixels of partial blocks do not count."""
    h, w = occ.shape
    rank = occ.astype(np.int16)
    rank[occ == OCCUPIED] = 300
    rank[occ == UNKNOWN] = 200
    hb, wb = -(-h // k), -(-w // k)
    pad = np.full((hb * k, wb * k), -1, dtype=np.int16)
    pad[hb * k - h:, :w] = rank  # a partial block is at the top (rows count from the top)
    red = pad.reshape(hb, k, wb, k).max(axis=(1, 3))
    out = np.empty(red.shape, dtype=np.int8)
    out[...] = np.clip(red, 0, 100)
    out[red == 300] = OCCUPIED
    out[red == 200] = UNKNOWN
    return out


def decode_image(path: str, *, mode: str = "trinary", negate: bool = False, occupied_thresh: float = 0.65,
                 free_thresh: float = 0.196, max_pixels: int = MAX_PIXELS, downsample: int = 1) -> np.ndarray:
    """Occupancy (int8, row 0 = top) of a map image, decoded in strips of rows with nav2's rule
    (:func:`decode_occupancy`) and, with ``downsample=K``, reduced to blocks of K x K pixels (a block
    is occupied if any of its pixels is, else unknown if any is, else the largest partial value, else
    free; blocks are aligned at the image's bottom-left corner, so the top row and the right column of
    blocks may be partial). Only regular files are opened; images above ``max_pixels`` are refused
    before any pixel is decoded."""
    from PIL import UnidentifiedImageError

    if isinstance(downsample, bool) or not isinstance(downsample, int) or downsample < 1:
        raise SceneError(f"{path}: downsample must be a whole number >= 1, got {downsample!r}")
    if isinstance(max_pixels, bool) or not isinstance(max_pixels, int) or max_pixels < 1:
        raise SceneError(f"{path}: max_pixels must be a whole number >= 1, got {max_pixels!r}")
    k = downsample
    try:
        with open_regular(path, "map image") as f, _open_image(f, path, max_pixels) as raw:
            im = _normalise(raw)
            if im.mode not in _SUPPORTED_MODES:
                raise SceneError(f"{path}: unsupported image mode {im.mode!r} (use grey, grey+alpha, RGB or RGBA)")
            im.load()
            w, h = im.size
            rows = max(1, _STRIP_PIXELS // w)
            if k > 1:
                rows = max(k, rows - rows % k)
            out = np.empty((-(-h // k), -(-w // k)), dtype=np.int8)
            # strip boundaries: the top partial block first, then whole blocks down to the bottom
            y, ob = 0, 0
            first = h % k
            while y < h:
                y1 = min(h, y + (first if (y == 0 and first) else rows))
                arr = np.asarray(im.crop((0, y, w, y1)))
                px, alpha = _strip_pixels(arr, im.mode, path)
                occ = decode_occupancy(px, mode=mode, negate=negate, occupied_thresh=occupied_thresh,
                                       free_thresh=free_thresh, alpha=alpha)
                if k > 1:
                    occ = _reduce_blocks(occ, k)
                out[ob:ob + occ.shape[0]] = occ
                ob += occ.shape[0]
                y = y1
            return out
    except UnidentifiedImageError:
        raise SceneError(f"{path}: not an image Pillow can read (PGM, PNG, BMP, ...)") from None
    except MemoryError:
        raise SceneError(f"{path}: not enough memory to decode the image (try --downsample K)") from None
    except (OSError, SyntaxError, ValueError) as exc:
        if isinstance(exc, SceneError):
            raise
        raise SceneError(f"{path}: cannot read image ({' '.join(str(exc).split())})") from None


def read_image(path: str, max_pixels: int = MAX_PIXELS) -> tuple[np.ndarray, np.ndarray | None]:
    """Pixels of a PGM/PNG/... image as (grey (H, W) or RGB (H, W, 3) float 0..255, alpha or None).
    Holds the whole image in float64: for small images and tests; maps use :func:`decode_image`."""
    from PIL import UnidentifiedImageError

    try:
        with open_regular(path, "map image") as f, _open_image(f, path, max_pixels) as raw:
            im = _normalise(raw)
            im.load()
            return _strip_pixels(np.asarray(im), im.mode, path)
    except UnidentifiedImageError:
        raise SceneError(f"{path}: not an image Pillow can read (PGM, PNG, BMP, ...)") from None
    except (OSError, SyntaxError, ValueError) as exc:
        if isinstance(exc, SceneError):
            raise
        raise SceneError(f"{path}: cannot read image ({' '.join(str(exc).split())})") from None


def _load_yaml(path: str) -> Any:
    raw = read_regular(path, "YAML file")
    if not raw.strip():
        raise SceneError(f"{path}: empty file")
    if b"\0" in raw:
        raise SceneError(f"{path}: binary file, not YAML")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise SceneError(f"{path}: not UTF-8 text") from None
    return load_yaml(text, path)


def _bad_number(v: Any) -> str:
    """Why ``v`` is not a finite number, or '' if it is one."""
    if isinstance(v, AmbiguousNumber):
        return f"{v.reason}: write the number in decimal"
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return f"expected a number, got {v!r}"
    if not math.isfinite(v):
        return f"non-finite number {v!r}"
    return ""


def _number(doc: dict, key: str, path: str, *, required: bool = True, default: float | None = None) -> float:
    if key not in doc:
        if required:
            raise SceneError(f"{path}: missing key '{key}'")
        return float(default)  # type: ignore[arg-type]
    v = doc[key]
    why = _bad_number(v)
    if why:
        raise SceneError(f"{path}: '{key}' must be a finite number: {why}")
    return float(v)


def read_map_yaml(path: str | os.PathLike) -> dict[str, Any]:
    """The validated parameters of a map_server YAML file (image path resolved)."""
    p = os.fspath(path)
    doc = _load_yaml(p)
    if not isinstance(doc, dict):
        raise SceneError(f"{p}: a map YAML must be a mapping with keys image, resolution, origin, ...")
    image = doc.get("image")
    if not isinstance(image, str) or not image.strip():
        raise SceneError(f"{p}: 'image' must be a non-empty file name")
    if not os.path.isabs(image):
        image = os.path.join(os.path.dirname(p), image)
    res = _number(doc, "resolution", p)
    if res <= 0:
        raise SceneError(f"{p}: 'resolution' must be positive, got {res}")
    origin = doc.get("origin")
    if origin is None:
        raise SceneError(f"{p}: missing key 'origin'")
    if not isinstance(origin, list) or len(origin) != 3:
        raise SceneError(f"{p}: 'origin' must be a list [x, y, yaw], got {origin!r}")
    for i, v in enumerate(origin):
        why = _bad_number(v)
        if why:
            raise SceneError(f"{p}: 'origin' {'xyz'[i] if i < 2 else 'yaw'} (item {i}) must be a finite number: {why}")
    occ = _number(doc, "occupied_thresh", p)
    free = _number(doc, "free_thresh", p)
    if not (0.0 <= free <= occ <= 1.0):
        raise SceneError(f"{p}: thresholds must satisfy 0 <= free_thresh <= occupied_thresh <= 1, "
                         f"got free_thresh={free}, occupied_thresh={occ}")
    neg = doc.get("negate", 0)
    if isinstance(neg, bool):
        negate = neg
    elif isinstance(neg, int) and neg in (0, 1):
        negate = bool(neg)
    else:
        raise SceneError(f"{p}: 'negate' must be 0, 1, true or false, got {neg!r}")
    mode = doc.get("mode", "trinary")
    if not isinstance(mode, str) or mode.lower() not in MODES:
        raise SceneError(f"{p}: 'mode' must be one of {', '.join(MODES)}, got {mode!r}")
    return {"image": image, "resolution": res, "origin": tuple(float(v) for v in origin),
            "occupied_thresh": occ, "free_thresh": free, "negate": negate, "mode": mode.lower()}


def load_ros_map(path: str | os.PathLike, *, max_pixels: int = MAX_PIXELS, downsample: int = 1) -> RosMap:
    """Read a map_server YAML and its image, decoded as nav2 does (see the module docstring).

    ``max_pixels``: the largest image accepted (default :data:`MAX_PIXELS`, 25 M pixels); a bigger one
    is refused with one line before any pixel is decoded. ``downsample=K`` reduces the map to blocks of
    K x K pixels (conservatively: a block is occupied if any of its pixels is, unknown if any is; the
    resolution becomes K times coarser), for maps too big to plan on at full resolution.
    """
    p = os.fspath(path)
    prm = read_map_yaml(p)
    try:
        occ = decode_image(prm["image"], mode=prm["mode"], negate=prm["negate"],
                           occupied_thresh=prm["occupied_thresh"], free_thresh=prm["free_thresh"],
                           max_pixels=max_pixels, downsample=downsample)
    except SceneError as exc:
        raise SceneError(f"{p}: image: {exc}") from None
    if downsample > 1:
        prm["resolution"] = prm["resolution"] * downsample
    _check_extent(p, occ.shape, prm["resolution"], prm["origin"])
    return RosMap(source=p, occupancy=occ, downsample=downsample, **prm)


def _check_extent(p: str, shape: tuple[int, ...], res: float, origin: tuple[float, float, float]) -> None:
    """The map's coordinates must lie in the supported range of a scene (``docs/file-formats.md``):
    |x|, |y| <= MAX_COORDINATE and <= MAX_OFFSET_RATIO x its extent, and a cell must be at least
    100 length tolerances wide, or the cells' corners could not be told apart."""
    from bugnav.geometry.tolerance import MAX_COORDINATE, MAX_OFFSET_RATIO, Tolerance

    h, w = shape[:2]
    diag = math.hypot(w, h) * res
    far = max(abs(origin[0]), abs(origin[1])) + diag
    if not (math.isfinite(diag) and math.isfinite(far)) or far > MAX_COORDINATE:
        raise SceneError(f"{p}: the map ({w} x {h} pixels of {res:g} m from origin [{origin[0]:g}, {origin[1]:g}]) "
                         f"reaches "
                         f"coordinate {far:.3g}, outside the supported range |x|, |y| <= {MAX_COORDINATE:g}")
    if far > MAX_OFFSET_RATIO * max(1.0, diag):
        raise SceneError(f"{p}: 'origin' [{origin[0]:g}, {origin[1]:g}] is too far from the origin for a map of extent "
                         f"{diag:.3g} m: |x|, |y| <= {MAX_OFFSET_RATIO:.2g} x extent")
    tol = Tolerance.from_extent(max(1.0, diag), far).length
    if res < 100 * tol:
        raise SceneError(f"{p}: 'resolution' {res:g} is too fine for a map of extent {diag:.3g} m from "
                         f"origin [{origin[0]:g}, {origin[1]:g}]: a cell must be at least {100 * tol:.3g} m "
                         f"(100 x the length tolerance)")


def _point(v: Any, what: str, where: str) -> tuple[float, float]:
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise SceneError(f"{where}: '{what}' must be [x, y] with finite numbers, got {v!r}")
    for i, c in enumerate(v):
        why = _bad_number(c)
        if why:
            raise SceneError(f"{where}: {what}: {'xy'[i]}: {why}")
    return (float(v[0]), float(v[1]))


def ros_scene(map_or_path: RosMap | str | os.PathLike, start: Sequence[float], goal: Sequence[float], *,
              name: str | None = None, unknown: str = "blocked", frame: bool = True,
              source: str | None = None, max_pixels: int = MAX_PIXELS, downsample: int = 1) -> Scene:
    """A Scene on a ROS map with ``start`` and ``goal`` in metres (world frame).

    Raises SceneError (naming ``source`` or the map) if start or goal is outside the map or not in
    free space (on an occupied or - with ``unknown="blocked"`` - unknown pixel, or on a boundary).
    """
    m = (map_or_path if isinstance(map_or_path, RosMap)
         else load_ros_map(map_or_path, max_pixels=max_pixels, downsample=downsample))
    where = source or m.source
    _check_unknown(unknown, where)
    s = _point(start, "start", where)
    g = _point(goal, "goal", where)
    obs = m.obstacles(unknown=unknown, frame=frame)
    tree = shapely.STRtree([shapely.Polygon(o.shell, o.holes) for o in obs])
    h, w = m.shape
    for what, pt in (("start", s), ("goal", g)):
        col, row = m.to_map(*pt)
        if not (0 < col < w and 0 < row < h):
            raise SceneError(f"{where}: {what} ({pt[0]:g}, {pt[1]:g}) is outside the map "
                             f"({w} x {h} pixels of {m.resolution:g} m from origin {list(m.origin)})")
        if len(tree.query(shapely.Point(pt), predicate="intersects")):
            cell = f"pixel column {int(math.floor(col))}, row {h - 1 - int(math.floor(row))} from the top"
            raise SceneError(f"{where}: {what} ({pt[0]:g}, {pt[1]:g}) is not in free space "
                             f"({cell}; unknown cells are {unknown})")
    stem = os.path.splitext(os.path.basename(m.source))[0]
    meta = {"source": "ros", "map": m.source, "resolution": m.resolution, "origin": list(m.origin),
            "mode": m.mode, "unknown": unknown}
    if m.downsample > 1:
        meta["downsample"] = m.downsample
    return Scene(start=s, goal=g, obstacles=obs, name=name or stem, meta=meta)


MAP_SCENE_MAX_BYTES = 1_000_000
SCENE_KEYS = frozenset({"map", "start", "goal", "name", "unknown", "frame", "downsample"})


def read_ros_scene_file(path: str | os.PathLike) -> dict[str, Any]:
    """The checked contents of a map scene file: ``map`` (path resolved against the file's folder),
    ``start``, ``goal``, ``name`` (default: the file's stem), ``unknown`` and ``frame``."""
    p = os.fspath(path)
    doc = _load_yaml(p)
    if not isinstance(doc, dict):
        raise SceneError(f"{p}: a map scene file must be a mapping with keys map, start, goal")
    extra = sorted(set(map(str, doc)) - SCENE_KEYS)
    if extra:
        hint = did_you_mean(extra[0], SCENE_KEYS) or f" (allowed: {', '.join(sorted(SCENE_KEYS))})"
        raise SceneError(f"{p}: unknown key '{extra[0]}'{hint}")
    for key in ("map", "start", "goal"):
        if key not in doc:
            raise SceneError(f"{p}: missing key '{key}'")
    mp = doc["map"]
    if not isinstance(mp, str) or not mp.strip():
        raise SceneError(f"{p}: 'map' must be the path of a map_server YAML file")
    if not os.path.isabs(mp):
        mp = os.path.join(os.path.dirname(p), mp)
    name = plain(doc.get("name", os.path.splitext(os.path.basename(p))[0]))
    if not isinstance(name, str):
        raise SceneError(f"{p}: 'name' must be a string, got {name!r}")
    unknown = doc.get("unknown", "blocked")
    if unknown not in ("blocked", "free"):
        raise SceneError(f"{p}: 'unknown' must be 'blocked' or 'free', got {unknown!r}")
    frame = doc.get("frame", True)
    if not isinstance(frame, bool):
        raise SceneError(f"{p}: 'frame' must be true or false, got {frame!r}")
    ds = doc.get("downsample", 1)
    if isinstance(ds, bool) or not isinstance(ds, int) or ds < 1:
        raise SceneError(f"{p}: 'downsample' must be a whole number >= 1, got {plain(ds)!r}")
    return {"map": mp, "start": _point(doc["start"], "start", p), "goal": _point(doc["goal"], "goal", p),
            "name": name, "unknown": unknown, "frame": frame, "downsample": ds}


def load_ros_scene(path: str | os.PathLike, *, max_pixels: int = MAX_PIXELS) -> Scene:
    """Read a map scene file (``map``, ``start``, ``goal``, optional ``name``, ``unknown``, ``frame``,
    ``downsample``) and build its Scene; errors name the file."""
    d = read_ros_scene_file(path)
    p = os.fspath(path)
    try:
        same = os.path.samefile(d["map"], p)
    except OSError:
        same = False
    if same:
        raise SceneError(f"{p}: map: {d['map']} is this file itself (map: names a map_server YAML or a "
                         f"MovingAI .map)")
    try:
        m = load_ros_map(d["map"], max_pixels=max_pixels, downsample=d["downsample"])
    except SceneError as exc:
        raise SceneError(f"{p}: map: {exc}") from None
    return ros_scene(m, d["start"], d["goal"], name=d["name"], unknown=d["unknown"], frame=d["frame"],
                     source=p, max_pixels=max_pixels, downsample=d["downsample"])


def is_map_scene_file(path: str | os.PathLike) -> bool:
    """True when ``path`` is a map scene file (a mapping with a ``map`` key and no ``image`` key).
    A file over 1 MB is not one (map scene files are a few lines; this keeps a big scene file from
    being parsed twice)."""
    p = os.fspath(path)
    try:
        if os.stat(p).st_size > MAP_SCENE_MAX_BYTES:
            return False
    except OSError:
        pass  # _load_yaml gives the one-line error
    doc = _load_yaml(p)
    return isinstance(doc, dict) and "map" in doc and "image" not in doc
