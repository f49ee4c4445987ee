"""What makes a static figure readable, checked on the drawn matplotlib Figure (shared by the plot and
the `bugnav show` tests): every map has visible S and T labels, no two labels overlap, no label covers
a marker or leaves its map, the legend and the captions are outside every map."""

from __future__ import annotations

import re

import numpy as np


def _overlap(a, b) -> bool:
    """Strict overlap of two matplotlib Bboxes (touching edges do not count)."""
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def _inside(a, outer, tol: float = 0.5) -> bool:
    return outer.x0 - tol <= a.x0 and a.x1 <= outer.x1 + tol and outer.y0 - tol <= a.y0 and a.y1 <= outer.y1 + tol


def marker_boxes(ax, fig):
    """Display boxes of every drawn marker (S, T, H_i, L_i, the end X), (name, Bbox) pairs."""
    from matplotlib.transforms import Bbox

    out = []
    for ln in ax.get_lines():
        if ln.get_linestyle() not in ("None", "none", "") or ln.get_marker() in (None, "None", "", "none"):
            continue
        h = ln.get_markersize() * fig.dpi / 72.0 / 2
        for x, y in ax.transData.transform(np.asarray(ln.get_xydata(), dtype=float)):
            out.append((ln.get_label(), Bbox([[x - h, y - h], [x + h, y + h]])))
    return out


def map_axes(fig):
    return [ax for ax in fig.axes if ax.get_visible()]


def check_readable(fig) -> dict:
    """Draw ``fig`` and assert the readability rules; returns {axes index: [label texts]}."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    maps = map_axes(fig)
    assert maps
    page = fig.bbox
    for t in [*(ax.title for ax in maps), *([fig._suptitle] if fig._suptitle else [])]:
        if t.get_text():
            assert _inside(t.get_window_extent(r), page), f"title {t.get_text()!r} is cut off"
    for leg in fig.legends:
        assert _inside(leg.get_window_extent(r), page), "the legend is cut off"
    out = {}
    for k, ax in enumerate(maps):
        texts = list(ax.texts)
        names = [t.get_text() for t in texts]
        assert names.count("S") == 1 and names.count("T") == 1, names
        boxes = [t.get_window_extent(r) for t in texts]
        axb = ax.bbox
        top_line = max((ln.get_zorder() for ln in ax.get_lines()), default=0)
        for t, b in zip(texts, boxes, strict=True):
            assert t.get_visible() and _inside(b, axb), f"label {t.get_text()} leaves its map"
            assert t.get_zorder() > top_line, f"label {t.get_text()} is under a line"
        for i in range(len(boxes)):
            for j in range(i + 1, len(boxes)):
                assert not _overlap(boxes[i], boxes[j]), f"labels {names[i]} and {names[j]} overlap"
        for name, mb in marker_boxes(ax, fig):
            for t, b in zip(texts, boxes, strict=True):
                assert not _overlap(b, mb), f"label {t.get_text()} covers a marker ({name})"
        for leg in [*fig.legends, *([ax.get_legend()] if ax.get_legend() else [])]:
            lb = leg.get_window_extent(r)
            for other in maps:
                assert not _overlap(lb, other.bbox), "the legend is on a map"
            if ax.get_xlabel():
                assert not _overlap(lb, ax.xaxis.label.get_window_extent(r)), "the legend is on the caption"
        if ax.get_xlabel():
            cb = ax.xaxis.label.get_window_extent(r)
            assert not _overlap(cb, axb), "the caption is on the map"
            assert _inside(cb, page), "the caption is cut off"
        out[k] = names
    return out


def caption_names(caption: str) -> list[str]:
    """The labels a caption says were left out ("not labelled (crowded): H2-H4, L2 near H1; ..."),
    read independently of the code that wrote it."""
    body = " ".join(caption.split()).removeprefix("not labelled (crowded): ")
    if not body:  # no caption, or only the blank lines the layout reserved (a caption needed them earlier)
        return []
    out = []
    for part in body.split("; "):
        names, _near = part.rsplit(" near ", 1)
        for name in names.split(", "):
            m = re.fullmatch(r"([A-Z])(\d+)(?:-\1(\d+))?", name)
            assert m, f"unreadable caption item {name!r} in {caption!r}"
            out.extend(f"{m[1]}{i}" for i in range(int(m[2]), int(m[3] or m[2]) + 1))
    return out
