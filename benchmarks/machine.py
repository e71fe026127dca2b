"""What machine a benchmark ran on (abs_cosim.apps.machine), and writing its results into a section of
docs/benchmarks.md (a generated block, abs_cosim.apps.pages)."""

from __future__ import annotations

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
