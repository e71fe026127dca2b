"""abs-cosim demo, the README's quick start: it leaves every FMU in dist/."""

import shutil

import pytest

from abs_cosim.build import builder as build
from abs_cosim.apps import demo

#: FMUs that neither demo stop uses: the old demo left them unbuilt
UNUSED_BY_THE_DEMO = ("LuGreLumpedTire", "MagicFormulaTire", "SlipTableTire")


class _Stop(Exception):
    pass


def _no_runs(*args, **kwargs):
    raise _Stop


def test_demo_builds_every_fmu_before_it_runs(built_fmus, tmp_path, monkeypatch):
    dist = tmp_path / "dist"
    dist.mkdir()
    for model, path in built_fmus.items():
        if model not in UNUSED_BY_THE_DEMO:
            shutil.copy(path, dist)
    monkeypatch.setattr(build, "DEFAULT_DEST", dist)
    monkeypatch.setattr(demo.comparing, "compare", _no_runs)  # the build is what is tested, not the stops
    with pytest.raises(_Stop):
        demo.run(tmp_path / "out", echo=None)
    assert sorted(p.stem for p in dist.glob("*.fmu")) == build.discover_models()
    for model in UNUSED_BY_THE_DEMO:  # built here, and current
        assert build.read_build_info(dist / f"{model}.fmu")["digest"] == build.source_digest(model)


def test_a_repeated_controller_is_one_row_and_the_legend_covers_no_curve(built_fmus, tmp_path, monkeypatch):
    """panic-wet's own controller is the consistent PI: its row and "PI, consistent" drew one curve over
    the other. And the slip panel's legend sat on the slip curves."""
    from abs_cosim.measure import plots

    comparison = demo.comparing.compare("panic-wet", ["scenario", "pi", "none"])
    repeats = demo.drop_repeats(comparison)
    assert [e.name for e in repeats] == ["pi"]
    assert [e.name for e in comparison.entries] == ["scenario", "none"]
    assert comparison.entries[0].label.endswith("(scenario) = PI, lambda* reference (consistent)")
    figures = []
    monkeypatch.setattr(plots.plt, "close", figures.append)  # keep the figure to look at it
    demo.comparing.write(comparison, tmp_path)
    (fig,) = figures
    assert all(ax.get_legend() is None for ax in fig.axes)
    (legend,) = fig.legends
    fig.canvas.draw()
    box = legend.get_window_extent()
    assert not any(box.overlaps(ax.get_window_extent()) for ax in fig.axes)
    assert [t.get_text() for t in legend.get_texts()] == [e.label for e in comparison.entries] + ["λ* of the tire"]
