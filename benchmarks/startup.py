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

``--baseline PYTHON`` measures the same commands with another checkout's environment too (its venv's
python and abs-cosim), interleaved with this one's, for a before/after on the same moment of the machine.

    python benchmarks/startup.py [--repeat 15] [--run-repeat 3] [--scenario panic-dry]
                                 [--baseline OTHER/.venv/bin/python --baseline-label main]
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


def cli(python: Path) -> list[str]:
    """The ``abs-cosim`` console script of ``python``'s environment (else ``python -m abs_cosim``, the same
    main)."""
    script = Path(python).with_name("abs-cosim")
    return [str(script)] if script.is_file() else [str(python), "-m", "abs_cosim"]


def commands(python: Path, scenario: str, out: Path) -> dict[str, list[str]]:
    """What is measured: a label (as the table shows it) and its argv, in ``python``'s environment."""
    run = [*cli(python), "run", scenario, "--no-plots"]
    return {
        "python -c pass": [str(python), "-c", "pass"],
        'python -c "import abs_cosim"': [str(python), "-c", "import abs_cosim"],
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


def measure(pythons: dict[str, Path], scenario: str, repeat: int, run_repeat: int) -> dict:
    """{(checkout, command): wall median, runs, import profile} for each checkout's interpreter, every
    command of every checkout interleaved."""
    env = dict(os.environ)
    for name in ("PYTHONPROFILEIMPORTTIME", "PYTHONDONTWRITEBYTECODE"):  # bytecode caches as a user has them
        env.pop(name, None)
    with tempfile.TemporaryDirectory(prefix="abs_cosim_startup_") as tmp:
        cmds = {(checkout, label): argv for checkout, python in pythons.items()
                for label, argv in commands(python, scenario, Path(tmp) / checkout).items()}
        for argv in cmds.values():  # once unmeasured: FMUs built if stale, bytecode compiled, files cached
            _wall(argv, env)
        walls = {key: [] for key in cmds}
        for i in range(max(repeat, run_repeat)):
            for key, argv in cmds.items():
                if i < (run_repeat if "run" in argv else repeat):
                    walls[key].append(_wall(argv, env))
        profiles = {key: import_profile(argv, env) for key, argv in cmds.items()}
    return {key: {"wall_s": statistics.median(w), "runs": len(w), "imports_s": profiles[key][0],
                  "heavy": profiles[key][1]} for key, w in walls.items()}


def report(m: dict, scenario: str) -> str:
    checkouts = list(dict.fromkeys(checkout for checkout, _ in m))
    table = ["| checkout | command | runs | wall, median [s] | its imports (-X importtime, one run) [s] "
             "| heavy packages imported |", "|---|---|---|---|---|---|"]
    for (checkout, label), r in m.items():
        table.append(f"| {checkout} | `{label}` | {r['runs']} | {r['wall_s']:.3f} | {r['imports_s']:.3f} | "
                     f"{', '.join(r['heavy']) or 'none'} |")
    package, run, ssp = ('python -c "import abs_cosim"', f"abs-cosim run {scenario} --no-plots",
                         f"abs-cosim run {scenario} --no-plots --engine fmpy-ssp")
    sentences = []
    for checkout in checkouts:
        wall = {k: m[checkout, k]["wall_s"] for k in ("python -c pass", package, run, ssp)}
        verdict = ("met" if wall[package] <= TARGET_IMPORT_S
                   else f"**missed** by {wall[package] - TARGET_IMPORT_S:.3f} s")
        sentences.append(f"{checkout}: `import abs_cosim` in a new process {wall[package]:.3f} s, of which the "
                         f"interpreter alone {wall['python -c pass']:.3f} s (target ≤ {TARGET_IMPORT_S:g} s: "
                         f"{verdict}). The whole `run {scenario} --no-plots` process: {wall[run]:.2f} s in our "
                         f"master, {wall[ssp]:.2f} s in FMPy's simulate_ssp ({wall[ssp] / wall[run]:.2f}× ours).")
    if len(checkouts) == 2:
        base, this = checkouts
        faster = {k: m[base, k]["wall_s"] / m[this, k]["wall_s"] for k in (package, run)}
        sentences.append(f"{this} against {base}, side by side: `import abs_cosim` {faster[package]:.1f}× as "
                         f"fast, `run {scenario} --no-plots` {faster[run]:.2f}× as fast.")
    return "\n".join(table) + "\n\n" + "\n\n".join(sentences) + "\n"


def main(argv=None) -> int:
    global DOCS
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15, help="runs of each python -c command")
    parser.add_argument("--run-repeat", type=int, default=3, help="runs of each abs-cosim run command")
    parser.add_argument("--scenario", default="panic-dry")
    parser.add_argument("--baseline", type=Path, metavar="PYTHON",
                        help="also measure, interleaved, the python of another checkout's environment")
    parser.add_argument("--baseline-label", default="baseline", help="that checkout's name in the table")
    parser.add_argument("--label", default="this checkout", help="this checkout's name in the table")
    parser.add_argument("--docs", type=Path, default=DOCS, help="the docs folder to write into")
    args = parser.parse_args(argv)
    DOCS = args.docs
    pythons = {args.baseline_label: args.baseline} if args.baseline else {}
    pythons[args.label] = Path(sys.executable)
    m = measure(pythons, args.scenario, args.repeat, args.run_repeat)
    body = (f"{measured()}. Each command a new process, median of its runs, every command interleaved "
            f"(after one unmeasured run of each):\n\n" + report(m, args.scenario))
    write_page(DOCS, SECTION, body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
