"""What run, scenarios, compare and demo print fits an 80-column terminal; run --json says where
its files are."""

import json
from pathlib import Path
from types import SimpleNamespace

from abs_cosim.apps.cli import first_sentence, main
from abs_cosim.analysis.compare import Comparison, Entry
from abs_cosim.analysis.controllers import CONTROLLERS
from abs_cosim.system.loading import load
from abs_cosim.system.scenario import available
from abs_cosim.measure.tables import text_table

WIDTH = 80
FIGURES = {"speed", "wheel_speed", "slip", "torque", "distance", "deceleration", "overview"}


def _widest(text: str) -> int:
    return max(len(line) for line in text.splitlines())


def test_run_prints_within_80_columns_and_json_names_the_files(built_fmus, tmp_path, capsys):
    out = tmp_path / "ch5"
    assert main(["run", "thesis-open-loop-ch5", "--out", str(out)]) == 0  # a run that does not stop
    text = capsys.readouterr().out
    assert "did not stop" in text and "stopping distance" in text
    assert _widest(text.replace(str(out), "results/thesis-open-loop-ch5")) <= WIDTH

    assert main(["run", "thesis-open-loop-ch5", "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert Path(summary["output_dir"]) == out.resolve()
    files = summary["files"]
    assert Path(files["results"]) == out.resolve() / "results.csv"
    assert Path(files["metrics"]) == out.resolve() / "metrics.json"
    assert {Path(p).stem for p in files["figures"]} == FIGURES
    assert all(Path(p).is_file() for p in [files["results"], files["metrics"], *files["figures"]])
    assert json.loads(Path(files["metrics"]).read_text())["stopping_distance_m"] == summary["stopping_distance_m"]

    assert main(["run", "thesis-open-loop-ch5", "--out", str(out), "--json", "--no-plots"]) == 0
    assert json.loads(capsys.readouterr().out)["files"]["figures"] == []


def test_scenarios_is_a_readable_list(capsys):
    assert main(["scenarios"]) == 0
    text = capsys.readouterr().out
    assert _widest(text) <= WIDTH
    starts = [line.split()[0] for line in text.splitlines() if line and not line.startswith(" ")]
    names = list(available())
    assert starts[:len(names)] == names  # one entry per scenario, each starting at its name
    flat = " ".join(text.split())
    for name in names:
        assert " ".join(first_sentence(" ".join(load(name).description.split())).split()) in flat
    assert main(["scenarios", "--json"]) == 0  # the whole descriptions stay in --json
    rows = {r["name"]: r["description"] for r in json.loads(capsys.readouterr().out)}
    assert rows["panic-dry"] == " ".join(load("panic-dry").description.split())


def test_first_sentence_ends_at_a_sentence_not_an_abbreviation():
    text = "Fig. 5.1's variant: the Ch. V car (eq. 4.3). Second sentence. Third."
    assert first_sentence(text) == "Fig. 5.1's variant: the Ch. V car (eq. 4.3)."
    assert first_sentence("no full stop at all") == "no full stop at all"


def test_comparison_table_fits_80_columns():
    metrics = dict(stopping_distance_m=123.456, stop_time_s=12.345, peak_torque_Nm=12345.0, mean_decel_g=0.672,
                   mu_utilization=0.912, slip_rms_error=0.1234, locked_time_s=10.5)
    labels = ["PIController thesis-as-coded (scenario)"] + [c.label for c in CONTROLLERS.values()]
    comparison = Comparison("thesis-pi", "cosim", [Entry(label, label, SimpleNamespace(metrics=metrics), None,
                                                         "car", "tire") for label in labels])
    table = comparison.table()
    assert _widest(table) <= WIDTH
    lines = table.splitlines()
    rows = [line for line in lines if "123.46" in line]
    assert len(rows) == len(labels)  # each controller's values on one line
    assert all(r.split()[-7:] == ["123.46", "12.345", "12345", "0.672", "0.912", "0.123", "10.500"] for r in rows)
    assert "[N m]" in table  # a unit is not split across lines
    assert all(label in lines for label in labels if len(label) > 24)  # a long label whole, on its own line


def test_text_table_wraps_headers_and_puts_a_long_label_above_its_values():
    table = text_table(["name", "a long header [N m]"], [["a label of many words in a row", "1.0"], ["short", "2.0"]],
                       width=20)
    assert table.splitlines() == ["              a long", "              header", "name           [N m]",
                                  "------------  ------", "a label of many", "  words in a row", "                 1.0",
                                  "short            2.0"]
