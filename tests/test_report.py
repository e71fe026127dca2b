"""abs-cosim report: each generator runs into OUT/pages/ on a copy of its page, the pages are strung
together with headings one level down and figure links that resolve, a failing part is reported
and the others kept; and the real parts are the repository's scripts, each taking --docs."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from abs_cosim.apps import report
from abs_cosim.build.builder import REPO_ROOT
from abs_cosim.apps.cli import main

GENERATOR = '''
import argparse, sys
from pathlib import Path
p = argparse.ArgumentParser(); p.add_argument("--docs", type=Path); p.add_argument("--value", default="1")
a = p.parse_args()
page = a.docs / ("fake-bad.md" if a.value == "fail" else "fake.md")
text = page.read_text().replace("<!-- n -->", f"measured {a.value}")
page.write_text(text)
(a.docs / "figures" / "fake.png").write_bytes(b"png")
if a.value == "fail":
    print("the model refused: tau = -1 is out of range", file=sys.stderr)
    sys.exit(3)
'''


@pytest.fixture
def fake_clone(fake_report_repo):
    return fake_report_repo({
        "studies/fake.py": GENERATOR,
        "docs/fake.md": "# Fake page\n\nResult: <!-- n -->\n\n## Detail\n\n```\n# not a heading\n```\n\n"
                        "![plot](figures/fake.png) [web](https://example.org/x.png) ![made elsewhere](figures/other.png)\n",
        "docs/figures/other.png": b"other",
        "docs/fake-bad.md": "# Bad page\n",
    }, (
        report.Part("good", "A good part", "fake.md", [("studies/fake.py", ["--value", "42"], ["--value", "7"])]),
        report.Part("bad", "A failing part", "fake-bad.md", [("studies/fake.py", ["--value", "fail"], [])]),
    ), names=("good", "bad"))


def test_the_report_strings_regenerated_pages_together(fake_clone, tmp_path):
    out = tmp_path / "report"
    path, results = report.make_report(out, only=["good"], echo=None)
    text = path.read_text()
    assert [r.ok for r in results] == [True]
    assert "measured 42" in text and "(fake_clone)" not in text
    assert "\n## Fake page\n" in text and "\n### Detail\n" in text and "\n# not a heading\n" in text
    assert "![plot](pages/figures/fake.png)" in text and "(https://example.org/x.png)" in text
    assert (out / "pages" / "figures" / "fake.png").is_file()
    assert (out / "pages" / "figures" / "other.png").read_bytes() == b"other"  # shown, made by another script
    assert (fake_clone / "docs" / "fake.md").read_text().count("<!-- n -->") == 1  # the docs are untouched
    quick, _ = report.make_report(tmp_path / "quick", only=["good"], quick=True, echo=None)
    assert "measured 7" in quick.read_text()


def test_a_failing_part_is_reported_and_the_others_kept(fake_clone, tmp_path, capsys):
    out = tmp_path / "report"
    assert main(["report", "--out", str(out), "--json"]) == 1
    captured = capsys.readouterr()
    said = json.loads(captured.out)
    parts = said["parts"]
    assert [(p["name"], p["ok"]) for p in parts] == [("good", True), ("bad", False)]
    assert said["report"] == str(out / "report.md") and said["html"] == str(out / "report.html")
    assert (out / "report.html").is_file()  # what --json names is there
    assert "exited with status 3: the model refused: tau = -1 is out of range" in parts[1]["error"]
    line = captured.err.strip()
    assert line.startswith("abs-cosim: error: 1 part(s) failed: bad (") and "\n" not in line
    text = (out / "report.md").read_text()
    assert "measured 42" in text and "This part failed" in text and "bad.log" in text


def test_an_unknown_part_is_a_one_line_error(fake_clone, capsys):
    assert main(["report", "--only", "nope"]) == 2
    assert capsys.readouterr().err.strip() == "abs-cosim: error: part 'nope': allowed good, bad"


def test_every_real_part_is_a_script_of_the_repository_that_takes_docs():
    for part in report.PARTS:
        if part.name == "comparison":
            continue
        assert (REPO_ROOT / "docs" / part.page).is_file(), part.page
        for script, _, _ in part.commands:
            done = subprocess.run([sys.executable, str(REPO_ROOT / script), "--help"], cwd=(REPO_ROOT / script).parent,
                                  capture_output=True, text=True, timeout=120)
            assert done.returncode == 0 and "--docs" in done.stdout, (script, done.stderr[-500:])


# --- what the report says it measured -------------------------------------------------------------

BLOCKS = '''
import argparse
from pathlib import Path
p = argparse.ArgumentParser(); p.add_argument("--docs", type=Path); p.add_argument("--cases", default="1000")
a = p.parse_args()
page = a.docs / "blocks.md"
head, rest = page.read_text().split("<!-- t:begin -->")
page.write_text(head + "<!-- t:begin -->\\nMeasured today: " + a.cases + " cases.\\n\\n| cases | s |\\n|---|---|\\n| "
                + a.cases + " | 1.5 |\\n<!-- t:end -->" + rest.split("<!-- t:end -->")[1])
'''


@pytest.fixture
def blocks_clone(fake_report_repo):
    return fake_report_repo({
        "studies/blocks.py": BLOCKS,
        "docs/blocks.md":
            "# Blocks\n\nWhat it shows: 97 % parallel efficiency (goal met).\n\n* a list with 3 items\n\n"
            "<!-- t:begin -->\nMeasured 2026-12-13: 1000 cases.\n<!-- t:end -->\n\n## No digit here\n\nPlain words.\n\n"
            "```\nx = 12\n```\n",
    }, (report.Part("blocks", "Blocks", "blocks.md", [("studies/blocks.py", ["--cases", "1000"], ["--cases", "200"])]),))


def test_fixed_prose_with_numbers_is_marked_with_its_page_and_date(blocks_clone, tmp_path):
    text = report.make_report(tmp_path / "full", echo=None)[0].read_text()
    note = "*(from docs/blocks.md, measured 2026-12-13)*"
    assert f"{note} What it shows: 97 % parallel efficiency (goal met)." in text
    assert "*(from docs/blocks.md, measured 2026-12-13:)*\n\n* a list with 3 items" in text
    assert "\nMeasured today: 1000 cases." in text and "\nPlain words." in text and "\nx = 12\n" in text
    assert "quick:" not in text.split("| part |")[1]         # a full run labels nothing reduced


def test_a_quick_run_labels_each_reduced_table(blocks_clone, tmp_path):
    text = report.make_report(tmp_path / "quick", quick=True, echo=None)[0].read_text()
    label = "*quick: blocks.py `--cases 200` instead of `--cases 1000`*"
    assert f"Measured today: 200 cases.\n\n{label}\n\n| cases | s |" in text
    assert "| ok | 0 | blocks.py `--cases 200` instead of `--cases 1000` |" in text
    assert "This is a quick run" in text


def test_the_reduction_names_each_changed_option():
    assert report.reduction(["--steps", "1e-3", "5e-4", "--repeat", "3"], ["--steps", "1e-3", "--repeat", "3"]) == \
        "`--steps 1e-3` instead of `--steps 1e-3 5e-4` (2 values)"
    assert report.reduction(["--a", "1"], ["--a", "1"]) == ""
    # every option a quick run of the real report reduces is given for the full run too
    for part in report.PARTS:
        for script, args, quick_args in part.commands:
            assert "its default" not in report.reduction(args, quick_args), script


def _summary(docs: Path):
    done = subprocess.run([sys.executable, str(REPO_ROOT / "benchmarks" / "summary.py"), "--docs", str(docs)],
                          cwd=REPO_ROOT / "benchmarks", capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-800:]
    return (docs / "benchmarks.md").read_text()


def test_the_docs_goals_and_summaries_are_what_their_tables_give(tmp_path):
    """docs/benchmarks.md as committed: rerunning the summary on its own tables changes nothing."""
    (tmp_path / "benchmarks.md").write_text((REPO_ROOT / "docs" / "benchmarks.md").read_text())
    assert _summary(tmp_path) == (REPO_ROOT / "docs" / "benchmarks.md").read_text()


def test_the_goals_are_decided_from_the_measured_numbers(tmp_path):
    """The issue's quick run: 84 % efficiency and +3.2 MiB per 100 cases over 200 cases; libcosim 2.03 s."""
    engines = ("| engine | wall, whole call [s] | wall, stepping only [s] | per step [µs] | stepping vs our master (GS) | x(end) [m] |\n"
               "|---|---|---|---|---|---|\n"
               "| our master, Gauss-Seidel (warm: reset, not re-instantiated) | 1.0 | 0.990 | 283 | 1.00× | 49.26 |\n"
               "| fmpy.ssp.simulate_ssp (extract, instantiate, run) | 0.8 | 0.396 | 113 | 0.40× | 49.31 |\n"
               "| libcosim 0.11 (child process; stepping timed inside it) | 2.6 | 2.030 | 580 | 2.05× | 49.31 |\n\n"
               "| master | wall [s] | inside FMU calls [s] | overhead [s] | overhead / inside FMU | FMI calls per step |\n"
               "|---|---|---|---|---|---|\n| ours, gauss-seidel | 0.9 | 0.75 | 0.15 | 20% | 34.1 |\n"
               "| ours, jacobi | 0.9 | 0.70 | 0.20 | 29% | 33.0 |\n")
    sweeps = ("| run | cases | whole sweep [s] | cluster start-up [s] | running [s] | cases per s | parallel efficiency |\n"
              "|---|---|---|---|---|---|---|\n| this process, one by one (no Dask) | 16 | 9.0 | 0.0 | 9.0 | 1.78 | — |\n"
              "| LocalCluster, 1 worker | 16 | 11.0 | 0.7 | 10.3 | 1.55 | 100% |\n"
              "| LocalCluster, 2 workers | 16 | 6.8 | 0.7 | 6.1 | 2.61 | 84% |\n\n"
              "| worker | cases | RSS after its first case [MiB] | after warm-up | last | max | growth per 100 cases after warm-up [MiB] |\n"
              "|---|---|---|---|---|---|---|\n| 1 | 100 | 140.0 | 141.0 | 144.2 | 144.3 | +3.20 |\n"
              "| 2 | 100 | 140.0 | 141.0 | 143.0 | 143.1 | +2.00 |\n")
    (tmp_path / "benchmarks.md").write_text(f"# B\n\n<!-- goals:begin -->\n<!-- goals:end -->\n\n<!-- engines:begin -->\n"
                                            f"{engines}<!-- engines:end -->\n\n<!-- sweep-scaling:begin -->\n{sweeps}"
                                            "<!-- sweep-scaling:end -->\n")
    text = _summary(tmp_path)
    goals = text.split("<!-- goals:begin -->")[1].split("<!-- goals:end -->")[0]
    assert "| 0.40× its speed (283 against 113 µs a step) | **missed**, by a factor 5.0 |" in goals
    assert "| 2.05× libcosim's speed (0.99 against 2.03 s of stepping) | met |" in goals
    # judged on the worse of the two algorithms
    assert "| Gauss-Seidel 20%, Jacobi 29% (34.1 FMI calls a step) | **missed**, by 4 points |" in goals
    assert "| 283 µs (our master, Gauss-Seidel) | **missed**, by a factor 2.8 |" in goals  # panic-dry ≤ 100 µs
    assert "| thesis-smc ≤ 40 µs a step (issue 12) | not measured (no loop-evaluations table) | — |" in goals
    assert "| 84% (16 panic stops: 10.3 s on 1 worker, 6.1 s on 2) | **missed**, by 1 points |" in goals
    assert "+3.2 and +2.0 MiB per 100 cases" in goals and "not judged: 200 cases, the goal is over 1000" in goals
    assert "ours is 2.05× libcosim's speed (faster)" in text
    assert "parallel efficiency 84% on 2 workers (16 cases" in text
    assert "Not measured in this run." in text.split("cost-growth-summary:begin -->")[1]


def test_the_thesis_smc_goal_is_read_from_the_loop_table(tmp_path):
    loops = ("| scenario | the loop's Jacobian | loop evaluations a step | FMI calls a step | µs a step (calls timed) |\n"
             "|---|---|---|---|---|\n| thesis-smc | differences | 2.00 | 14.21 | 41 |\n"
             "| thesis-smc | directional derivatives | 2.00 | 14.21 | 38 |\n")
    (tmp_path / "benchmarks.md").write_text("# B\n\n<!-- goals:begin -->\n<!-- goals:end -->\n\n"
                                            f"<!-- loop-evaluations:begin -->\n{loops}<!-- loop-evaluations:end -->\n")
    goals = _summary(tmp_path).split("<!-- goals:begin -->")[1].split("<!-- goals:end -->")[0]
    assert "| thesis-smc ≤ 40 µs a step (issue 12) | 38 µs (every FMI call timed" in goals and "| met |" in goals
