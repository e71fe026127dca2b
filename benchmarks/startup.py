#!/usr/bin/env python3
"""Start-up and whole-process cost of the command line, side by side in one run (run on demand; issue 12
items 5 and 7).

Each command is run as a child process, as a user runs it, ``--repeat`` times interleaved (A, B, C, A, B,
C, ...), and the median wall time is reported, so a slow moment of the shared machine hits every command
alike:

* ``python -c pass``: the interpreter alone (with this environment's site, the editable install's finder);
* ``python -c "import abs_cosim"``: the package (issue 12's target: <= 0.25 s);
* ``abs-cosim run panic-dry --no-plots``: a whole stop in our master, FMUs up to date, no figures;
* ``abs-cosim run panic-dry --no-plots --engine fmpy-ssp``: the same system in FMPy's ``simulate_ssp``
  (on the SSP we export), the whole process too.

Then each command once more under ``python -X importtime``: the time its imports took (the sum of the
top-level imports, as CPython reports them; importtime's own overhead included) and which of the heavy
packages it imported (matplotlib, scipy.integrate, ...), which ``run --no-plots`` should not need.

    python benchmarks/startup.py [--repeat 15] [--run-repeat 3] [--scenario panic-dry]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import measured, write_page

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"  # --docs: where the page goes
SECTION = "startup"
TARGET_IMPORT_S = 0.25  # issue 12, item 5
#: packages (or subpackages) a command imports only when it uses them; the table shows which ones it did
HEAVY = ("matplotlib", "scipy.integrate", "scipy.optimize", "scipy.special", "pandas", "pyarrow", "dask",
         "distributed", "jinja2", "markdown", "PIL")


def cli() -> list[str]:
    """The ``abs-cosim`` console script of this environment (else ``python -m abs_cosim``, the same main)."""
    script = Path(sys.executable).with_name("abs-cosim")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "abs_cosim"]


def commands(scenario: str, out: Path) -> dict[str, list[str]]:
    """What is measured: a label (as the table shows it) and its argv."""
    run = [*cli(), "run", scenario, "--no-plots"]
    return {
        "python -c pass": [sys.executable, "-c", "pass"],
        'python -c "import abs_cosim"': [sys.executable, "-c", "import abs_cosim"],
        f"abs-cosim run {scenario} --no-plots": [*run, "--out", str(out / "cosim")],
        f"abs-cosim run {scenario} --no-plots --engine fmpy-ssp": [*run, "--engine", "fmpy-ssp",
                                                                   "--out", str(out / "fmpy-ssp")],
    }


def _wall(argv: list[str], env: dict) -> float:
    start = time.perf_counter()
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    return time.perf_counter() - start


def import_profile(argv: list[str], env: dict) -> tuple[float, list[str]]:
    """One run under ``-X importtime``: (seconds its top-level imports took, the HEAVY ones it imported)."""
    proc = subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          env=dict(env, PYTHONPROFILEIMPORTTIME="1"))
    total_us, names = 0, set()
    for line in proc.stderr.splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        _, cumulative, name = line[len("import time:"):].split("|")
        names.add(name.strip())
        if not name[1:].startswith(" "):  # a top-level import (nested ones are indented further)
            total_us += int(cumulative)
    return total_us * 1e-6, [h for h in HEAVY if h in names]


def measure(scenario: str, repeat: int, run_repeat: int) -> dict:
    env = dict(os.environ)
    for name in ("PYTHONPROFILEIMPORTTIME", "PYTHONDONTWRITEBYTECODE"):  # bytecode caches as a user has them
        env.pop(name, None)
    with tempfile.TemporaryDirectory(prefix="abs_cosim_startup_") as tmp:
        cmds = commands(scenario, Path(tmp))
        for argv in cmds.values():  # once unmeasured: FMUs built if stale, bytecode compiled, files cached
            _wall(argv, env)
        walls = {label: [] for label in cmds}
        for i in range(max(repeat, run_repeat)):
            for label, argv in cmds.items():
                if i < (run_repeat if "run" in argv else repeat):
                    walls[label].append(_wall(argv, env))
        profiles = {label: import_profile(argv, env) for label, argv in cmds.items()}
    return {label: {"wall_s": statistics.median(w), "runs": len(w), "imports_s": profiles[label][0],
                    "heavy": profiles[label][1]} for label, w in walls.items()}


def report(m: dict, scenario: str) -> str:
    lines = ["| command | runs | wall, median [s] | its imports (-X importtime, one run) [s] | heavy packages imported |",
             "|---|---|---|---|---|"]
    for label, r in m.items():
        lines.append(f"| `{label}` | {r['runs']} | {r['wall_s']:.3f} | {r['imports_s']:.3f} | "
                     f"{', '.join(r['heavy']) or 'none'} |")
    bare, package = (m[k]["wall_s"] for k in ("python -c pass", 'python -c "import abs_cosim"'))
    ours, ssp = (m[k]["wall_s"] for k in (f"abs-cosim run {scenario} --no-plots",
                                          f"abs-cosim run {scenario} --no-plots --engine fmpy-ssp"))
    verdict = "met" if package <= TARGET_IMPORT_S else f"**missed** by {package - TARGET_IMPORT_S:.3f} s"
    lines += ["", f"`import abs_cosim` in a new process: {package:.3f} s, of which the interpreter alone "
                  f"{bare:.3f} s (target ≤ {TARGET_IMPORT_S:g} s: {verdict}). The whole `run {scenario} --no-plots` "
                  f"process in our master: {ours:.2f} s, in FMPy's simulate_ssp {ssp:.2f} s: "
                  f"{ssp / ours:.2f}× ours."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    global DOCS
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15, help="runs of each python -c command")
    parser.add_argument("--run-repeat", type=int, default=3, help="runs of each abs-cosim run command")
    parser.add_argument("--scenario", default="panic-dry")
    parser.add_argument("--docs", type=Path, default=DOCS, help="the docs folder to write into")
    args = parser.parse_args(argv)
    DOCS = args.docs
    m = measure(args.scenario, args.repeat, args.run_repeat)
    body = (f"{measured()}. Each command a new process, median of its runs, the commands interleaved "
            f"(after one unmeasured run of each):\n\n" + report(m, args.scenario))
    write_page(DOCS, SECTION, body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
