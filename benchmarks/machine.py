"""What machine a benchmark ran on (abs_cosim.apps.machine), and writing its results into a section of
docs/benchmarks.md (a generated block, abs_cosim.apps.pages)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from abs_cosim.apps.machine import describe
from abs_cosim.apps.pages import read_block, write_block

PAGE = "benchmarks.md"


def measured() -> str:
    """"Measured <today> on <this machine>", the opening of every section a benchmark writes."""
    return f"Measured {time.strftime('%Y-%m-%d')} on {describe()}"


def write_page(docs: Path, section: str, body: str) -> None:
    """Write ``body`` between <!-- section:begin --> and <!-- section:end --> of benchmarks.md under
    ``docs`` (appending the section if the page lacks it) and print it."""
    write_block(docs / PAGE, section, body, append=True)
    print(body)


def read_section(page: Path, name: str) -> str:
    """The text between <!-- name:begin --> and <!-- name:end -->, or "" if the page has no such section."""
    try:
        return read_block(page.read_text(), name, source=str(page))
    except (FileNotFoundError, ValueError):  # the benchmark that writes the section was not run
        return ""


def read_tables(page: Path, name: str) -> list[list[dict]]:
    """The markdown tables of a section, in order: each a list of rows {header: cell text}."""
    tables, rows, header = [], None, None
    for line in read_section(page, name).splitlines() + [""]:
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else None
        if cells is None:
            if rows is not None:
                tables.append(rows)
            rows, header = None, None
        elif header is None:
            header, rows = cells, []
        elif not all(set(c) <= set("-: ") for c in cells):
            rows.append(dict(zip(header, cells)))
    return tables


def scenario_arguments(description: str, docs: Path, scenario: str, argv=None) -> argparse.Namespace:
    """--scenario, --horizon [s], --repeat and --docs: the arguments of a benchmark that times one scenario's
    variants side by side (benchmarks/car.py, benchmarks/estimators.py)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--scenario", default=scenario)
    parser.add_argument("--horizon", type=float, default=2.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--docs", type=Path, default=docs)
    return parser.parse_args(argv)


def interleaved_walls(masters: dict, repeat: int) -> dict:
    """{key: [wall seconds]} of ``repeat`` runs of every master, interleaved (A, B, A, B, ...), so that a busy
    moment of a shared machine falls on all of them; each master has run once before (instantiated)."""
    walls = {key: [] for key in masters}
    for _ in range(repeat):
        for key, master in masters.items():
            start = time.perf_counter()
            master.run()
            walls[key].append(time.perf_counter() - start)
    return walls


def timed_run(system, signals) -> tuple:
    """(CallTimer of one run with every FMI call timed, that run's wall seconds), after an untimed warm-up."""
    from abs_cosim.engines.master import CoSimulation
    from abs_cosim.fmi import fmu as fmi

    timer = fmi.CallTimer()
    fmi.time_calls(timer)
    try:
        with CoSimulation(system, signals) as timed:
            timed.run()
            timer.reset()
            start = time.perf_counter()
            timed.run()
            return timer, time.perf_counter() - start
    finally:
        fmi.time_calls(None)
