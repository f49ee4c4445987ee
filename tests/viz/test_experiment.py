"""bugnav.viz.experiment: the M-Bug experiment's figures."""

from __future__ import annotations

from PIL import Image

from tests.viz.readable import check_readable


def test_figures_are_written(exp5, tmp_path):
    from bugnav.viz.experiment import write_figures

    paths = write_figures(exp5, tmp_path / "fig")
    assert [p.name for p in paths] == ["env5.png", "distance.png", "time.png"]
    sizes = {"distance.png": (1000, 500), "time.png": (1000, 500)}
    for p in paths:
        with Image.open(p) as im:
            assert im.format == "PNG"
            if p.name in sizes:
                assert im.size == sizes[p.name]
            rgb = im.convert("RGB")
            colours = {c for _, c in rgb.getcolors(maxcolors=1 << 20)}
        assert (0xD6, 0x27, 0x28) in colours, p.name  # M-Bug's red is drawn (path or bars)
        assert (0xFF, 0x7F, 0x0E) in colours, p.name  # and Bug2's orange


def test_environment_figure_is_one_panel_per_planner_on_one_view(exp5):
    """Small multiples: a panel per planner, in the experiment's order, each titled with the planner,
    its first run's outcome and length (from the records, not from the figure code), all panels the
    same view and scale, each with its own path only plus both optima; readable (tests/viz/readable.py)."""
    from bugnav.viz.experiment import plot_environment

    fig = plot_environment(exp5, "5")
    maps = [ax for ax in fig.axes if ax.get_visible()]
    assert len(maps) == len(exp5.planners) == 3
    views = {(ax.get_xlim(), ax.get_ylim()) for ax in maps}
    assert len(views) == 1  # same view
    widths = {round(ax.bbox.width / (ax.get_xlim()[1] - ax.get_xlim()[0]), 6) for ax in maps}
    assert len(widths) == 1  # same scale (pixels per metre)
    info = exp5.envs[0]
    for ax, p in zip(maps, exp5.planners, strict=True):
        rec = exp5.cell(p, "5").runs[0]
        title = ax.get_title()
        assert title.startswith(f"{p}: {rec.outcome}, L={rec.path_length:.3f}"), (title, p)
        labels = [ln.get_label() for ln in ax.get_lines()]
        assert sum(lab.startswith(f"{p}:") for lab in labels) == 1  # its own path
        assert not any(lab.startswith(f"{q}:") for q in exp5.planners if q != p for lab in labels)
        assert f"optimum (point): {info.optimal_point:.2f} m" in labels
        assert any(lab.startswith("optimum (disk") for lab in labels)
    legend = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    assert any(t.startswith("optimum (point)") for t in legend) and any(t.startswith("optimum (disk") for t in legend)
    check_readable(fig)
