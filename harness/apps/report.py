"""``abs-cosim report``: every table and figure of the docs regenerated, as one report (markdown and HTML).

    abs-cosim report [--out results/report] [--only PART ...] [--skip PART ...] [--quick]

The docs' numbers come from generator scripts in the repository (``studies/*.py`` and
``benchmarks/*.py``), each of which rewrites the generated blocks (``<!-- name:begin -->`` ...
``<!-- name:end -->``) of its docs page and takes ``--docs DIR`` to write into another folder instead.
The report runs each of them, in its own process, on a copy of its page in ``OUT/pages/``, and the
controller comparison as ``abs-cosim demo`` does. Then ``OUT/report.md`` strings the pages together: a
header (date, machine, version, commit), a contents table, each page with its headings one level down
and its figures linked from ``OUT/pages/figures/``; ``OUT/report.html`` is the same as one page that
needs nothing beside it (``report_html``).

What the report claims is what it measured: inside a generated block everything is the run's (the
benchmarks' sentences with numbers and the goals' verdicts are computed from their tables by
``benchmarks/summary.py``); the docs' fixed prose around the blocks that has numbers is marked as the
docs', with the date they were measured. ``--quick`` runs the benchmarks at a reduced size (fewer
repetitions, steps and cases; about 10 minutes instead of 25 on two cores) and labels every table and
figure a reduced command wrote with what it reduced. Links between docs pages go to their sections in
the report (a linked page no part regenerates is included as it is in docs/), links to headings to the
anchors report.html gives them (GitHub's).

A part that fails does not stop the others: the report says which failed and where its log is
(``OUT/logs/PART.log``), and the command exits with status 1.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from .._version import __version__
from ..build.builder import REPO_ROOT
from .pages import ANY_BEGIN, blocks, map_blocks, markers
from .report_html import Slugs, heading_text, headings as _headings, write_html


class ReportError(RuntimeError):
    """The report cannot be made here (no clone); the message says why."""


@dataclass
class Part:
    name: str
    title: str
    page: str                       # the docs page the part regenerates
    commands: list = field(default_factory=list)   # [(script relative to the repository, args, quick args)]


PARTS = (
    Part("comparison", "Controller comparison", "comparison"),  # abs-cosim demo
    Part("reproduction", "The thesis's closed-loop results reproduced", "reproduction.md",
         [("studies/reproduction.py", [], [])]),
    Part("open-loop", "The thesis's open-loop narrative", "open-loop.md",
         [("studies/open_loop_narrative.py", [], [])]),
    Part("robustness", "Robustness: road belief, changing road, actuator lag", "robustness.md",
         [("studies/robustness.py", [], [])]),
    Part("car", "The four-wheel car", "car.md", [("studies/car.py", [], [])]),
    Part("full-vehicle", "ABS on the four-wheel car: per wheel or per axle", "full-vehicle.md",
         [("studies/full_vehicle.py", [], [])]),
    Part("importers", "The FMUs in other importers", "importers.md", [("studies/importers.py", [], [])]),
    Part("sweeps", "Sweeps", "sweeps.md", [("studies/sweeps.py", [], [])]),
    # every option a quick run reduces is also given explicitly for the full run: the report labels the
    # tables a reduced command wrote with both ("quick: --cases 200 instead of 1000")
    Part("benchmarks", "Benchmarks", "benchmarks.md", [
        ("benchmarks/engines.py", ["--repeat", "3"], ["--repeat", "1"]),
        ("benchmarks/step_accuracy.py", ["--steps", "1e-4", "2e-4", "5e-4", "1e-3", "2e-3", "5e-3"],
         ["--steps", "2e-3", "1e-3", "5e-4"]),
        ("benchmarks/step_accuracy.py",
         ["--section", "closed-loop-accuracy", "--algorithms", "gauss-seidel", "--scenarios", "thesis-pi",
          "panic-dry", "panic-dry+rule-based", "panic-dry+bang-bang", "--steps", "5e-3", "2e-3", "1e-3", "5e-4",
          "2.5e-4", "1e-4"],
         ["--section", "closed-loop-accuracy", "--algorithms", "gauss-seidel", "--scenarios", "thesis-pi",
          "panic-dry", "--steps", "2e-3", "1e-3", "5e-4"]),
        ("benchmarks/sweep_scaling.py", ["--throughput-cases", "40", "--cases", "1000"],
         ["--throughput-cases", "16", "--cases", "200"]),
        ("benchmarks/cost_growth.py", ["--cells", "10", "20", "40", "100", "200", "400", "--times", "0.5", "1", "2",
                                       "3.5", "--corners", "1", "2", "4", "8"],
         ["--cells", "10", "40", "200", "--times", "0.5", "2", "--corners", "1", "4"]),
        ("benchmarks/loop_evaluations.py", [], []),  # thesis-smc's µs a step: an issue 12 goal
        ("benchmarks/car.py", ["--horizon", "2", "--repeat", "3"], ["--horizon", "0.5", "--repeat", "1"]),  # issue 13's
        ("benchmarks/summary.py", [], []),     # the goals and the sentences with numbers, from the tables above
    ]),
)
NAMES = tuple(p.name for p in PARTS)


@dataclass
class PartResult:
    part: Part
    ok: bool
    seconds: float
    log: Path
    why: str = ""
    reduced: list = field(default_factory=list)    # the quick run's reductions, one per reduced command


def _check_clone() -> Path:
    missing = [d for d in ("studies", "benchmarks", "docs") if not (REPO_ROOT / d).is_dir()]
    if missing:
        raise ReportError(f"abs-cosim report regenerates the docs from the repository's {', '.join(missing)}: "
                          f"install abs-cosim from a clone (pip install -e .); not found under {REPO_ROOT}")
    return REPO_ROOT


def _options(args) -> dict:
    """{"--option": [values]} of a command's arguments."""
    out, key = {}, None
    for a in args:
        if a.startswith("--"):
            key = a
            out[key] = []
        elif key:
            out[key].append(a)
    return out


def reduction(args, quick_args) -> str:
    """What a quick run changes against the full run, e.g. "`--cases 200` instead of `--cases 1000`"; ""."""
    full, quick = _options(args), _options(quick_args)

    def shown(opt, values):
        return f"`{opt} {' '.join(values)}`" + (f" ({len(values)} values)" if len(values) > 1 else "")

    return "; ".join(f"{shown(opt, values)} instead of " + (shown(opt, full[opt]) if opt in full else "its default")
                     for opt, values in quick.items() if full.get(opt) != values)


def _label_tables(block: str, label: str) -> str:
    """``label`` as a line of its own before every table and figure of a generated block."""
    lines, out = block.split("\n"), []
    for i, line in enumerate(lines):
        if (line.startswith("|") and (i == 0 or not lines[i - 1].startswith("|"))) or line.startswith("!["):
            if out and out[-1].strip():
                out.append("")
            out += [f"*{label}*", ""]
        out.append(line)
    return "\n".join(out)


def _label_reduced(page: Path, before: str, label: str) -> None:
    """Label the blocks of ``page`` that changed since ``before`` (those the last command wrote)."""
    old = blocks(before)
    page.write_text(map_blocks(page.read_text(),
                               lambda name, body: body if old.get(name) == body else _label_tables(body, label)))


def _run_part(part: Part, root: Path, pages: Path, logs: Path, quick: bool) -> PartResult:
    log = logs / f"{part.name}.log"
    start = time.perf_counter()
    reduced = []
    with log.open("w") as out:
        if part.name == "comparison":
            commands = [([sys.executable, "-m", "abs_cosim", "demo", "--out", str(pages / "comparison")], root, "")]
        else:
            shutil.copyfile(root / "docs" / part.page, pages / part.page)
            commands = [([sys.executable, str(root / script), *(quick_args if quick else args), "--docs", str(pages)],
                         (root / script).parent, reduction(args, quick_args) if quick else "")
                        for script, args, quick_args in part.commands]
        for command, cwd, reduced_by in commands:
            out.write(f"$ {' '.join(command)}\n")
            out.flush()
            before = (pages / part.page).read_text() if reduced_by else ""
            done = subprocess.run(command, cwd=cwd, stdout=out, stderr=subprocess.STDOUT)
            if done.returncode != 0:
                tail = [line for line in log.read_text().splitlines() if line.strip()][-1:] or ["(no output)"]
                return PartResult(part, False, time.perf_counter() - start, log,
                                  f"{Path(command[1]).name if command[1] != '-m' else 'demo'} exited with "
                                  f"status {done.returncode}: {tail[0]}")
            if reduced_by:
                label = f"quick: {Path(command[1]).name} {reduced_by}"
                _label_reduced(pages / part.page, before, label)
                reduced.append(label)
    return PartResult(part, True, time.perf_counter() - start, log, reduced=reduced)


def _demote(markdown: str, link_prefix: str) -> str:
    """Headings one level down (outside code blocks), relative figure links under ``link_prefix``."""
    lines, fenced = [], False
    for line in markdown.splitlines():
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and re.match(r"#{1,5} ", line):
            line = "#" + line
        lines.append(line)
    text = "\n".join(lines)
    return re.sub(r"\]\((?!https?:|/|#)([^)]+\.(?:png|svg|jpg))\)", lambda m: f"]({link_prefix}{m.group(1)})", text)


def _mark_fixed(markdown: str, note: str) -> str:
    """Mark the docs' fixed prose that has numbers: every paragraph, list or table outside the generated
    blocks and code that has a digit (headings, figures and link targets aside) gets ``note`` before it."""
    lines, out, block, inside, fenced = markdown.split("\n"), [], [], None, False

    def flush():
        text = re.sub(r"\]\([^)]*\)|<!--.*?-->|<[^>]+>", "", "\n".join(block))
        if block and re.search(r"\d", text) and not all(line.startswith(("#", "![")) for line in block):
            if block[0].startswith(("* ", "- ", "|")) or re.match(r"\d+\. ", block[0]):
                out.extend([f"*({note}:)*", ""])
            else:
                block[0] = f"*({note})* {block[0]}"
        out.extend(block)
        block.clear()

    for line in lines:
        begin = ANY_BEGIN.search(line)
        if inside is None and not fenced and begin and markers(begin[1])[1] not in line:
            flush()
            inside = begin[1]
            out.append(line)
        elif inside is not None:
            out.append(line)
            if markers(inside)[1] in line:
                inside = None
        elif line.startswith("```"):
            flush()
            fenced = not fenced
            out.append(line)
        elif fenced:
            out.append(line)
        elif not line.strip() or line.startswith("#"):
            flush()
            if line.startswith("#"):
                block.append(line)
                flush()
            else:
                out.append(line)
        else:
            block.append(line)
    flush()
    return "\n".join(out)


def _docs_date(root: Path, page: str) -> str:
    """When the docs' copy of a page was measured: its first "Measured <date>", else its last commit's date."""
    found = re.search(r"(?:Measured|Generated .*? on) (\d{4}-\d{2}-\d{2})", (root / "docs" / page).read_text())
    if found:
        return found[1]
    try:
        done = subprocess.run(["git", "-C", str(root), "log", "-1", "--format=%cs", "--", f"docs/{page}"],
                              capture_output=True, text=True, timeout=10)
        return done.stdout.strip() or "on an unknown date"
    except (OSError, subprocess.TimeoutExpired):
        return "on an unknown date"


def _copy_missing_figures(text: str, pages: Path, docs: Path) -> None:
    """A page may show a figure its script does not make (another script's): take the docs' copy."""
    for name in re.findall(r"\]\((figures/[^)]+)\)", text):
        if not (pages / name).exists() and (docs / name).is_file():
            shutil.copyfile(docs / name, pages / name)


def _commit(root: Path) -> str:
    try:
        done = subprocess.run(["git", "-C", str(root), "describe", "--always", "--dirty"], capture_output=True,
                              text=True, timeout=10)
        return done.stdout.strip() or "unknown"
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"


def make_report(out: Path, only=None, skip=(), quick: bool = False, echo=print) -> tuple[Path, list[PartResult]]:
    """Regenerate the chosen parts into ``out`` and write ``out/report.md`` and ``out/report.html``;
    (report.md, results)."""
    from .machine import describe

    root = _check_clone()
    chosen = [p for p in PARTS if (not only or p.name in only) and p.name not in skip]
    out = Path(out)
    pages, logs = out / "pages", out / "logs"
    (pages / "figures").mkdir(parents=True, exist_ok=True)
    logs.mkdir(parents=True, exist_ok=True)
    results = []
    for i, part in enumerate(chosen, 1):
        if echo:
            echo(f"[{i}/{len(chosen)}] {part.name}: {part.title} ...")
        r = _run_part(part, root, pages, logs, quick)
        results.append(r)
        if echo:
            echo(f"[{i}/{len(chosen)}] {part.name}: {'done' if r.ok else 'FAILED'} in {r.seconds:.0f} s"
                 + ("" if r.ok else f" ({r.why}; log {r.log})"))
        report = _write(out, results, describe(), root, quick)  # after every part: nothing finished is lost
    return report, results


@dataclass
class _Section:
    page: str          # the docs page ("comparison" for the demo's report)
    title: str
    text: str          # its markdown, headings demoted, figure links under pages/


def _sections(out: Path, results: list[PartResult], root: Path) -> list[_Section]:
    """The regenerated pages, then every docs page they link to that no part regenerates (as in docs/)."""
    sections = []
    for r in results:
        if not r.ok:
            sections.append(_Section(r.part.page, r.part.title,
                                     f"## {r.part.title}\n\nThis part failed: {r.why}. Its log: `{r.log}`.\n"))
        elif r.part.name == "comparison":
            sections.append(_Section("comparison", r.part.title,
                                     _demote((out / "pages" / "comparison" / "report.md").read_text(),
                                             "pages/comparison/")))
        else:
            text = (out / "pages" / r.part.page).read_text()
            _copy_missing_figures(text, out / "pages", root / "docs")
            note = f"from docs/{r.part.page}, measured {_docs_date(root, r.part.page)}"
            sections.append(_Section(r.part.page, r.part.title, _demote(_mark_fixed(text, note), "pages/")))
    have = {s.page for s in sections}
    i = 0
    while i < len(sections):   # pages linked from the report (and from those) that no part regenerates
        for page in re.findall(r"\]\(([\w.-]+\.md)(?:#[^)]*)?\)", sections[i].text):
            if page not in have and (root / "docs" / page).is_file():
                have.add(page)
                text = (root / "docs" / page).read_text()
                _copy_missing_figures(text, out / "pages", root / "docs")
                note = f"from docs/{page}, measured {_docs_date(root, page)}"
                title = next((t for _, t in _headings(text)), page)
                first, _, rest = _demote(_mark_fixed(text, note), "pages/").partition("\n")
                sections.append(_Section(page, heading_text(title),
                                         f"{first}\n\n*This page is docs/{page} as it is in the repository: no "
                                         f"part of the report regenerates it; it is here because the report links "
                                         f"to it.*\n{rest}"))
        i += 1
    return sections


def _link_sections(sections: list[_Section], intro: str) -> tuple[str, dict]:
    """The sections as one markdown document whose links between pages and to headings go to the
    report's own anchors; (markdown, {page: the anchor of its first heading})."""
    slugs, local = Slugs(), {}
    for _, text in _headings(intro):
        slugs(text)
    for s in sections:
        page_slugs, mine = Slugs(), {}
        for _, text in _headings(s.text):
            anchor = slugs(text)
            mine.setdefault(page_slugs(text), anchor)   # the page's own anchor for it, as on GitHub
            mine.setdefault("", anchor)                  # the page itself: its first heading
        local[s.page] = mine

    def target(page: str, fragment: str, m) -> str:
        mine = local.get(page)
        if mine is None or fragment not in mine:
            return m[0]          # not ours to resolve: left as written (the link check reports it)
        return f"](#{mine[fragment]})"

    body = []
    for s in sections:
        text = re.sub(r"\]\(#([^)]+)\)", lambda m, p=s.page: target(p, m[1], m), s.text)
        text = re.sub(r"\]\(([\w.-]+\.md)(?:#([^)]*))?\)", lambda m: target(m[1], m[2] or "", m), text)
        body.append(text)
    return "\n\n".join(body), {page: mine.get("", "") for page, mine in local.items()}


def _write(out: Path, results: list[PartResult], machine: str, root: Path, quick: bool) -> Path:
    sections = _sections(out, results, root)
    intro = ["# abs-cosim report", "",
             f"Generated {time.strftime('%Y-%m-%d %H:%M')} by `abs-cosim report{' --quick' if quick else ''}`, "
             f"abs-cosim {__version__} (commit {_commit(root)}), on {machine}.", "",
             "Every table and figure below was computed for this report by the script named in its section, "
             "and so was every sentence inside a generated block (the goals' verdicts among them: computed from "
             "the measured numbers). The docs' own prose is kept around them to explain what they show; where "
             "it has numbers it is marked *(from docs/PAGE, measured DATE)*: those numbers are the docs', of "
             "that date, not this run's. Wall times are of this machine at that moment."]
    if quick:
        intro += ["", "This is a quick run: every table and figure computed at a reduced size is labelled "
                      "*quick: SCRIPT what instead of what*."]
    by_page = {r.part.page: r for r in results}
    sections_md, firsts = _link_sections(sections, "\n".join(intro))
    table = ["", "| part | status | wall [s] | reduced in this quick run |", "|---|---|---|---|"]
    for s in sections:
        r = by_page.get(s.page)
        link = f"[{s.title}](#{firsts[s.page]})"
        if r is None:
            table.append(f"| {link} | as in docs/ (linked from the report) | — | — |")
        else:
            table.append(f"| {link} | {'ok' if r.ok else 'failed: ' + r.why} | {r.seconds:.0f} | "
                         f"{'; '.join(x.split(': ', 1)[1] for x in r.reduced) if r.reduced else '—'} |")
    text = "\n".join(intro + table) + "\n\n" + sections_md + "\n"
    report = out / "report.md"
    report.write_text(text)
    write_html(text, out / "report.html", out, title="abs-cosim report")
    return report
