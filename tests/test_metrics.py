"""One metric table: ``metrics.METRICS`` names every number ``metrics.compute`` gives, and the
commands (run's list, compare's table, the sweep's columns) take their headings and digits from it."""

from abs_cosim.measure import metrics
from abs_cosim import simulate
from abs_cosim.sweep import run as sweep
from abs_cosim.apps.cli import format_metrics
from abs_cosim.analysis.compare import COLUMNS, Comparison, Entry


def test_compute_gives_exactly_the_table_s_metrics(built_fmus):
    result = simulate("panic-dry", stop_time=0.5)  # a car with ax and a tire: every metric applies
    assert list(result.metrics) and set(result.metrics) == {m.key for m in metrics.METRICS} | set(metrics.FLAGS)
    assert all(isinstance(result.metrics[m.key], float) for m in metrics.METRICS)


def test_the_commands_select_from_the_table(built_fmus):
    result = simulate("thesis-open-loop", stop_time=0.5)
    lines = format_metrics(result.metrics).splitlines()
    assert [line.split("  ")[1].strip() for line in lines] == [m.label for m in metrics.METRICS
                                                                if result.metrics.get(m.key) is not None]
    assert lines[0] == f"  {'stopping distance':<30} {result.metrics['stopping_distance_m']:>10.2f} m"
    from abs_cosim.measure import car_metrics

    # the quarter car's table, then the four-wheel car's metrics it lacks (a sweep's rows hold both)
    assert sweep.METRICS == tuple(dict.fromkeys([m.key for m in metrics.METRICS]
                                                + [m.key for m in car_metrics.METRICS]))
    assert sweep.METRICS[:len(metrics.METRICS)] == tuple(m.key for m in metrics.METRICS)
    assert set(COLUMNS) <= set(metrics.METRICS)
    table = Comparison("x", "cosim", [Entry("none", "no ABS", result, None, "car", "tire")]).table(markdown=True)
    assert table.splitlines()[0] == ("| controller | distance [m] | time [s] | peak torque [N m] | mean decel [g] | "
                                     "mu used | slip RMS to lambda* | locked [s] |")  # as docs/robustness.md shows
    assert table.splitlines()[2].endswith(f"| {result.metrics['slip_rms_error']:.3f} | "
                                          f"{result.metrics['locked_time_s']:.3f} |")
