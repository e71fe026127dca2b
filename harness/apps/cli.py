"""The abs-cosim command line.

    abs-cosim demo [--out DIR]
    abs-cosim run SCENARIO [--v0 V] [--step H] [--stop-time T] [--engine ENGINE] [--algorithm A] [--out DIR] [--json]
    abs-cosim compare SCENARIO [--controllers NAME ...] [--strategies NAME ...] [--v0 V] [--step H] [--engine ENGINE]
                      [--out DIR] [--json]
    abs-cosim scenarios [--json]
    abs-cosim mu-slip [--tire NAME] [--preset NAME] [--theta T] [--v V ...] [--json] [--plot FILE.png] [--compare]
    abs-cosim build [--dest DIR] [--force] [MODEL ...]
    abs-cosim export-ssp SCENARIO -o FILE.ssp
    abs-cosim export-container SCENARIO -o FILE.fmu
    abs-cosim validate [FMU ...] [--checks LIST] [--keep DIR] [--json]
    abs-cosim validate-ssp FILE.ssp [--json]      (also: abs-cosim validate FILE.ssp)
    abs-cosim fuzz [FMU ...] [--hosts fmpy,c] [--sequences N] [--seed S] [--page FILE.md] [--json]
    abs-cosim sweep GRID [--workers N] [--scheduler ADDR] [--out DIR] [--json]
    abs-cosim report [--out DIR] [--only PART ...] [--skip PART ...] [--quick] [--json]

A user mistake prints one line ``abs-cosim: error: ...`` on stderr and exits
with status 2; a run that fails (SimulationError, ImporterError) one line and status 1 (what it
computed is kept on disk); an interrupt status 130. Nothing is ever reported as a traceback.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from abs_physics.errors import ParameterError

from .._version import __version__


class UsageError(Exception):
    """A command-line mistake; its message is printed as one line."""


#: the messages our argument types refused a value with: shown as they are, without argparse's prefix
_OWN_MESSAGES: set[str] = set()


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        prefix, _, rest = message.partition(": ")
        if prefix.startswith("argument ") and rest in _OWN_MESSAGES:  # "argument --engine: engine = ..."
            raise UsageError(rest)
        raise UsageError(f"{message} (see '{self.prog} --help')")


def _fmus_or_dist(given) -> list[Path]:
    """The FMU files named on the command line (each must exist), or else every FMU of dist/, built first
    (idempotent: what dist/ holds, current)."""
    if given:
        fmus = [Path(f) for f in given]
        missing = [str(f) for f in fmus if not f.is_file()]
        if missing:
            raise UsageError(f"FMU not found: {', '.join(missing)}")
        return fmus
    from ..build.builder import DEFAULT_DEST, build_all

    build_all(DEFAULT_DEST, echo=None)
    fmus = sorted(DEFAULT_DEST.glob("*.fmu"))
    if not fmus:
        raise UsageError(f"no FMUs in {DEFAULT_DEST}")
    return fmus


def checked(name: str, check):
    """An argparse type from one of our checks (text -> value): a value it refuses is our one-line
    message (ParameterError, UsageError), not argparse's "invalid choice"."""
    def parse(text):
        try:
            return check(text)
        except (ParameterError, UsageError) as err:
            _OWN_MESSAGES.add(str(err))
            raise argparse.ArgumentTypeError(str(err)) from None

    parse.__name__ = name
    return parse


def choice(name: str, options):
    """An argparse type: one of ``options``, else "name = 'x' is not a known value: allowed one of ..."."""
    from abs_physics.errors import require_choice

    return checked(name, lambda text: require_choice(name, text, tuple(options)))


def one_of(options) -> str:
    """A metavar that shows the allowed values in --help."""
    return "{" + ",".join(options) + "}"


def positive(name: str):
    """An argparse type: a float > 0 ("v0 = -3 is out of range: allowed (0, inf)"); not a number is
    argparse's own "invalid float value: 'x'"."""
    from abs_physics.errors import require_range

    return checked("float", lambda text: require_range(name, float(text), 0.0, None, lo_open=True))


def _swapped_controller(name: str) -> str:
    """``name`` if it is one of the controllers a scenario can be given (``run --controller``)."""
    from ..analysis.controllers import CONTROLLERS

    if name not in CONTROLLERS:
        from abs_physics.errors import ParameterError

        raise ParameterError("controller", name, "one of " + ", ".join(CONTROLLERS), problem="is not known")
    return name


def _controller(name: str) -> str:
    from ..analysis.compare import check_controller  # (compare draws: matplotlib only when it is used)

    return check_controller(name)


def _part(name: str) -> str:
    from . import report

    if name not in report.NAMES:
        raise UsageError(f"part {name!r}: allowed {', '.join(report.NAMES)}")
    return name


def _check_list(text: str) -> tuple[str, ...]:
    from ..conformance.checks import CHECKS

    checks = tuple(text.split(","))
    unknown = [c for c in checks if c not in CHECKS]
    if unknown:
        raise UsageError(f"--checks: unknown check {', '.join(unknown)}; allowed: {', '.join(CHECKS)}")
    return checks


def _mu_slip(args) -> int:
    from abs_physics.peak import peak

    from ..measure import mu_slip, plots

    tire = mu_slip.tire(args.tire)
    preset = args.preset or tire.default_preset
    check = mu_slip.preset_in_range(tire.name, preset)
    if not check:
        print(f"abs-cosim: warning: preset {preset} violates the models' ranges (thesis erratum 8); "
              "evaluated as printed", file=sys.stderr)
    options = {"cells": args.cells, "check": check}
    rows = mu_slip.peak_table(tire.name, preset, args.theta, args.v, args.slip_max, **options)
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        print(mu_slip.format_table(rows, f"{tire.title}, preset {preset}, theta = {args.theta:g}, "
                                         f"slip in [0, {args.slip_max:g}]"))
    compare = None
    if args.compare:
        lugre = preset if tire.presets is mu_slip.LUGRE_PRESETS else mu_slip.DEFAULT_LUGRE_PRESET
        curves = {
            f"LuGre steady state, {lugre}": mu_slip.curve(
                "lugre-steady", lugre, args.theta, check=mu_slip.preset_in_range("lugre-steady", lugre)),
            "Magic Formula, table-b.5": mu_slip.curve("magic-formula", None, args.theta),
        }
        compare = {"v": mu_slip.COMPARE_SPEED, "curves": curves}
        if not args.json:
            print(f"\nAt v = {mu_slip.COMPARE_SPEED:g} m/s (Fig. 3.4):")
            for label, mu_of in curves.items():
                slip, mu = peak(mu_of, mu_slip.COMPARE_SPEED, args.slip_max)
                print(f"  {label:<36} mu_peak {float(mu):.4f} at lambda {float(slip):.4f}")
    if args.plot:
        family = {"curve": mu_slip.curve(tire.name, preset, args.theta, **options)}
        title = f"{tire.title}, {preset}, θ = {args.theta:g} (cf. Fig. 4.10)"
        path = plots.mu_slip_figure(args.plot, family, rows, title, compare)
        if not args.json:
            print(f"\nplot written to {path}")
    return 0


def _scenarios(args) -> int:
    from ..system.loading import load
    from ..system.scenario import available

    rows = []
    for name, path in available().items():
        sc = load(name)
        rows.append({"name": name, "description": " ".join(sc.description.split()), "file": str(path)})
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        from ..measure.tables import wrapped_list

        print(wrapped_list([(r["name"], first_sentence(r["description"])) for r in rows]))
        print("\nFirst sentences only: 'abs-cosim scenarios --json' gives the whole descriptions.")
    return 0


#: abbreviations whose full stop ends no sentence ("the Ch. V car", "Fig. 4.2")
_ABBREVIATIONS = ("Ch.", "Fig.", "Figs.", "eq.", "Eq.", "e.g.", "i.e.", "cf.", "vs.", "Sec.")


def first_sentence(text: str) -> str:
    """The text up to its first full stop that ends a sentence."""
    import re

    for match in re.finditer(r"[.!?](?=\s+[A-Z(\"'])", text):
        head = text[:match.end()]
        if not head.endswith(_ABBREVIATIONS):
            return head
    return text


def format_metrics(values: dict) -> str:
    """The run's metrics as the aligned list ``abs-cosim run`` prints (every entry of metrics.METRICS, or of
    car_metrics.METRICS for a four-wheel car)."""
    from ..measure import car_metrics
    from ..measure.metrics import METRICS

    table, width = (car_metrics.METRICS, 34) if "mfdd_mps2" in values else (METRICS, 30)
    return "\n".join(f"  {m.label:<{width}} {format(values[m.key], m.format):>10} {m.unit}"
                     for m in table if values.get(m.key) is not None)


def _run(args) -> int:
    from ..measure import metrics
    from ..engines.master import SimulationError
    from .progress import progress
    from ..engines.simulation import prepare, simulate
    from ..system.assembly import build_system

    name = args.scenario
    suffix = ("" if args.controller is None else f"+{args.controller}") \
        + ("" if args.strategy is None else f"+{args.strategy}") + ("+ymb" if args.ymb else "") \
        + ("" if args.estimator is None else f"+{args.estimator}") \
        + ("" if args.engine == "cosim" else f"-{args.engine}")
    out = args.out or Path("results") / (Path(name).stem + suffix)
    if (args.strategy is not None or args.ymb) and args.controller in (None, "none"):
        raise UsageError("--strategy and --ymb coordinate the wheels' ABS controllers: give --controller NAME too")
    sc = prepare(name, step_size=args.step, stop_time=args.stop_time, algorithm=args.algorithm)
    shipped = sc  # as shipped, without ABS: what --approval searches k_M on
    if args.controller is not None:  # swapped in (a four-wheel car: one per wheel)
        from ..analysis.controllers import with_controller

        sc = with_controller(sc, args.controller)
    if args.strategy is not None or args.ymb:  # a brake coordinator between the controllers and the brakes
        from ..analysis.car_controllers import with_strategy

        sc = with_strategy(sc, args.strategy or "individual", ymb=args.ymb)
    if args.estimator is not None:  # an estimate of theta for the model-based controllers
        from ..analysis.estimators import with_estimator

        sc = with_estimator(sc, args.estimator)
    with build_system(sc) as system:
        if args.animate:
            from ..system.roles import find
            from ..system.scenario import ScenarioError

            if find(system, "car") is None:
                raise ScenarioError(f"--animate: scenario {sc.name} has no four-wheel car to draw from above")
        if args.approval:
            from ..system.roles import find
            from ..system.scenario import ScenarioError

            if find(system, "car") is None:
                raise ScenarioError(f"--approval: scenario {sc.name} has no four-wheel car to judge")
        try:
            with progress(f"{Path(name).stem} ({args.engine})", quiet=args.json) as bar:
                result = simulate(system, engine=args.engine, v0=args.v0, progress=bar)
        except SimulationError as err:  # what was computed stays on disk; main names the file
            if err.result is not None:
                err.written = err.result.write(out)["results"]
            raise
        result.files = dict(result.write(out), figures=[])
        if not args.no_plots:
            from ..measure import plots  # matplotlib only when there are figures to draw

            result.files["figures"] = plots.stop_figures(result, system, out, metrics.reference_slip(result, system))
        if args.animate:
            from ..measure import car_plots

            result.files["animation"] = car_plots.animate(result, system, Path(out) / "top_view.gif")
        card = _scorecard(args, shipped, result, system, out) if args.approval else None
    summary = result.summary()
    if card is not None:
        summary["scorecard"] = card
    if args.json:
        files = {k: [str(Path(p).resolve()) for p in v] if isinstance(v, list) else str(Path(v).resolve())
                 for k, v in result.files.items()}
        print(json.dumps(_jsonable({**summary, "output_dir": str(Path(out).resolve()), "files": files}), indent=2))
        return 0
    stopped = result.metrics.get("stopped")
    print(f"{result.scenario}: {args.engine}, step {result.step:g} s, "
          + (f"stopped at t = {summary.get('t_end_s', 0):.3f} s" if stopped else
             f"did not stop by t = {summary.get('t_end_s', 0):.3f} s\n  (distance and time are to the end of the run)"))
    print(format_metrics(result.metrics))
    if card is not None:
        print(format_scorecard(card))
    print(f"written to {out}/:\n  results.csv, metrics.json" + (", figures (*.png)" if not args.no_plots else "")
          + (", top_view.gif" if args.animate else "") + (", scorecard.json" if card is not None else ""))
    return 0


def _scorecard(args, shipped, result, system, out) -> list[dict]:
    """The type-approval scorecard of a car run (``measure.approval``), k_M searched on the scenario as
    shipped (without ABS: ``analysis.adhesion``); written to OUT/scorecard.json."""
    from ..analysis.adhesion import max_braking_rate
    from ..measure import approval
    from .progress import progress

    with progress("k_M: constant demands without ABS", quiet=args.json) as bar:
        search = max_braking_rate(shipped, progress=bar)
    split = any(c.model == "Road" and c.effective_parameters().get("layout") == "split-y"
                for c in system.components.values())  # the mu-split's criteria: steering, lane
    card = [c.row() for c in approval.scorecard(result.metrics, search.k_m, split)]
    payload = {"scenario": result.scenario, "k_M": search.k_m, "k_M_level_Nm": search.level,
               "k_M_trials": [list(t) for t in search.trials], "criteria": card}
    (Path(out) / "scorecard.json").write_text(json.dumps(_jsonable(payload), indent=2) + "\n")
    return card


def format_scorecard(card: list[dict]) -> str:
    lines = ["type approval (UN ECE R13-H Annex 6, ISO 14512):"]
    for c in card:
        value = "–" if c["value"] is None else f"{c['value']:.3g} {c['unit']}"
        verdict = "not measured" if c["passed"] is None else "pass" if c["passed"] else "FAIL"
        limit = f"<= {c['limit']:g}" if c["name"] != "adhesion utilisation" else f">= {c['limit']:g}"
        lines.append(f"  {c['name']:<46} {value:>12}  ({limit})  {verdict}")
    return "\n".join(lines)


def _jsonable(value):
    from ..system.results import plain

    return plain(value)


def _compare(args) -> int:
    from ..analysis import compare as comparing
    from .progress import progress

    with progress(f"{Path(args.scenario).stem}: controllers", quiet=args.json) as bar:
        comparison = comparing.compare(args.scenario, args.controllers, engine=args.engine, v0=args.v0,
                                       step=args.step, strategies=args.strategies, progress=bar)
    out = args.out or Path("results") / f"{Path(args.scenario).stem}-compare"
    written = comparing.write(comparison, out)
    if args.json:
        print(json.dumps(_jsonable(comparison.rows()), indent=2))
    else:
        print(comparison.table())
        print(f"written to {out}/ ({written['markdown'].name}, {written['json'].name}, "
              + ", ".join(p.name for p in written["figures"]) + ")")
    return 0


def _demo(args) -> int:
    from . import demo
    from .progress import progress

    with progress("controllers") as bar:
        report = demo.run(args.out, progress=bar)
    print(f"report written to {report}")
    return 0


def _report(args) -> int:
    from . import report

    try:
        path, results = report.make_report(args.out, args.only, args.skip or (), args.quick,
                                           echo=None if args.json else print)
    except report.ReportError as err:
        raise UsageError(str(err)) from None
    failed = [r for r in results if not r.ok]
    if args.json:
        print(json.dumps({"report": str(path), "html": str(path.with_suffix(".html")),
                          "parts": [{"name": r.part.name, "ok": r.ok, "seconds": r.seconds,
                                                          "log": str(r.log), "error": r.why or None}
                                                         for r in results]}, indent=2))
    else:
        print(f"report written to {path} and {path.with_suffix('.html')}")
    if failed:
        print(f"abs-cosim: error: {len(failed)} part(s) failed: " + "; ".join(f"{r.part.name} ({r.why})" for r in failed),
              file=sys.stderr)
        return 1
    return 0


def _build(args) -> int:
    from ..build.builder import build_all

    build_all(args.dest, args.force, args.models)
    return 0


def _load_system(scenario: str):
    from ..system.assembly import System

    return System.load(scenario)


def _export_ssp(args) -> int:
    from ..system.ssp import validate_ssp
    from ..engines.ssp_export import export_ssp
    from ..engines.ssp_starts import copies_in

    with _load_system(args.scenario) as system:
        path = export_ssp(system, args.output)
    problems = validate_ssp(path)
    if problems:  # our own export must be valid: say so loudly, keep the file for inspection
        print(f"abs-cosim: error: {path} does not validate: {problems[0]}", file=sys.stderr)
        return 1
    copies = len(copies_in(path))
    print(f"{path}: SSP 1.0, {len(system.components)} components, {len(system.connections)} connections, "
          f"valid against the SSP schemas; {copies} FMU copies start at the scenario's values, for importers "
          "that ignore the bindings (see: abs-cosim validate-ssp)")
    return 0


def _export_container(args) -> int:
    from ..engines.importers.container import export_container
    from ..engines.importers.libcosim import ImporterError

    with _load_system(args.scenario) as system:
        try:
            path = export_container(system, args.output)
        except ImporterError as err:
            raise UsageError(str(err)) from None
        sc = system.scenario
    print(f"{path}: one FMU of {sc.name} ({len(system.components)} FMUs, Gauss-Seidel at {sc.step:g} s); "
          f"run it with: fmpy simulate {path} --stop-time {sc.stop_time:g} --output-interval {sc.step:g}")
    return 0


def _validate_ssp(args) -> int:
    return _check_ssp(Path(args.ssp), args.json)


def _check_ssp(path: Path, as_json: bool) -> int:
    """validate-ssp (and validate FILE.ssp): which importer of the archive would see which values."""
    from ..system import ssp_check

    if not path.is_file():
        raise UsageError(f"SSP file {path} not found")
    report = ssp_check.check(path)
    print(json.dumps(report.as_json(), indent=2, default=str) if as_json else ssp_check.table(report))
    return 0 if report.ok else 1


def _validate(args) -> int:
    from ..conformance.checks import CHECKS, as_json, run_checks, table
    from .progress import progress

    archives = [f for f in args.fmus if f.lower().endswith(".ssp")]
    if archives:  # an SSP archive: which importer would see which values (validate-ssp)
        if len(args.fmus) != 1 or args.checks or args.keep:
            raise UsageError("validate FILE.ssp takes one .ssp file and --json only (FMUs are checked apart)")
        return _check_ssp(Path(archives[0]), args.json)
    checks = args.checks or CHECKS
    fmus = _fmus_or_dist(args.fmus)
    with progress("validate", quiet=args.json) as bar:
        results = run_checks(fmus, checks, work=args.keep, progress=bar)
    if args.json:
        print(json.dumps(as_json(results), indent=2))
    else:
        print(table(results))
        if args.keep:
            print(f"cross-check folders and logs kept in {args.keep}/")
    return 0 if all(r.passed for r in results) else 1


def _host_list(text: str) -> tuple[str, ...]:
    from ..conformance.fuzz import HOSTS

    hosts = tuple(dict.fromkeys(text.split(",")))
    unknown = [h for h in hosts if h not in HOSTS]
    if unknown or not hosts:
        raise UsageError(f"--hosts: unknown host {', '.join(unknown) or repr(text)}; allowed: {', '.join(HOSTS)}")
    return hosts


def _fuzz_run(fuzz, fmus, work, args, progress):
    """(row outcomes, failing sequences as (model, host, run), the plan) of every FMU on every host."""
    targets = fuzz.open_targets(fmus, work)
    plan = [(t, h, fuzz.rows(t), fuzz.random_units(t, args.seed, args.sequences)) for t in targets for h in args.hosts]
    total, done = sum(len(r) + len(s) for _, _, r, s in plan), 0
    found, failing = [], []
    with progress("fuzz", quiet=args.json) as bar:
        for target, host, rows, sequences in plan:
            found += fuzz.outcomes(target, host, progress=lambda k, n, base=done: bar(base + k, total))
            done += len(rows)
            for run in fuzz.run_units(target, sequences, host, progress=lambda k, n, base=done: bar(base + k, total)):
                if run.violations:
                    failing.append((target.model, host, run))
            done += len(sequences)
    return found, failing, plan


def _fuzz(args) -> int:
    from ..conformance import fuzz
    from .fuzz_page import fuzz_page
    from .pages import write_block
    from .progress import progress

    if args.sequences < 0:
        raise UsageError(f"--sequences = {args.sequences}: allowed 0 (the rows only) or more")
    if args.page and not args.page.is_file():
        raise UsageError(f"--page {args.page}: no such page (it must hold the <!-- {fuzz.REPORT_BLOCK}:begin --> block)")
    fmus = _fmus_or_dist(args.fmus)
    work = fuzz.work_folder()
    try:
        found, failing, plan = _fuzz_run(fuzz, fmus, work, args, progress)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    bad_rows = [o for o in found if o.violations]
    if args.page:
        write_block(args.page, fuzz.REPORT_BLOCK, fuzz_page(found, args.hosts))
    if args.json:
        print(json.dumps({"seed": args.seed, "sequences": args.sequences,
                          "rows": [vars(o) for o in found],
                          "sequences_failing": [{"model": m, "host": h, "sequence": r.unit.name,
                                                 "violations": [str(v) for v in r.violations]}
                                                for m, h, r in failing]}, indent=2))
    else:
        for o in bad_rows:
            print(f"{o.model} ({o.host}) {o.row}: {o.violations[0]}")
        for model, host, run in failing:
            print(f"{model} ({host}) {run.unit.name}: {run.violations[0]}")
        print(f"{len(found) - len(bad_rows)} of {len(found)} rows pass; "
              f"{sum(len(s) for *_, s in plan) - len(failing)} of {sum(len(s) for *_, s in plan)} random sequences "
              f"(seed {args.seed}) pass" + (f"; table written to {args.page}" if args.page else ""))
    return 0 if not bad_rows and not failing else 1


def _sweep(args) -> int:
    from ..sweep import run as sweep, grid as sweep_grid
    from .progress import progress

    if args.list:
        for name, path in sweep_grid.available().items():
            grid = sweep_grid.load(str(path))
            print(f"{name:<20} {grid.size():>5} cases  {grid.description}")
        return 0
    if not args.grid:
        raise UsageError("a grid is required: a .toml file or a shipped grid (see 'abs-cosim sweep --list')")
    if args.workers < 0:
        raise UsageError(f"--workers = {args.workers}: allowed 0 (here, no Dask) or more")
    grid = sweep_grid.load(args.grid)
    out = args.out or Path("results") / "sweeps" / grid.name
    try:
        with progress(f"sweep {grid.name}", quiet=args.json) as bar:
            summary = sweep.run_sweep(grid, out, workers=args.workers, scheduler=args.scheduler, progress=bar)
    except KeyboardInterrupt:
        table = sweep.read_table(out)
        print(f"abs-cosim: sweep interrupted; {0 if table is None else table.num_rows} cases recorded in "
              f"{Path(out) / sweep.TABLE}; run the same command again to resume", file=sys.stderr)
        return 130
    if args.json:
        print(json.dumps(summary.as_dict(), indent=2))
        return 0
    print(sweep.table_text(out))
    print(f"\n{summary.ran} cases run ({summary.failed} failed), {summary.skipped} already in the table, "
          f"{summary.seconds:.1f} s; table {Path(out) / sweep.TABLE}"
          + (f"; figures {', '.join(p.name for p in summary.figures)}" if summary.figures else ""))
    return 0


def _parents() -> dict[str, argparse.ArgumentParser]:
    """The options several commands share, each declared once."""
    from ..engines.simulation import ENGINES

    def parent():
        return argparse.ArgumentParser(add_help=False)

    json_ = parent()
    json_.add_argument("--json", action="store_true", help="print JSON on stdout (and no progress)")
    scenario = parent()
    scenario.add_argument("scenario", help="a shipped scenario (see 'abs-cosim scenarios'), a .toml or an .ssp file")
    settings = parent()
    settings.add_argument("--v0", type=positive("v0"), metavar="V", help="initial speed [m/s]")
    settings.add_argument("--step", type=positive("step"), metavar="H",
                          help="base communication step [s] (default: the scenario's)")
    settings.add_argument("--engine", type=choice("engine", ENGINES), default="cosim", metavar=one_of(ENGINES),
                          help="cosim (our master, default), reference (one stiff ODE), or another importer of the "
                               "same FMUs: libcosim, fmpy-ssp (fmpy.ssp.simulate_ssp), container")
    return {"json": json_, "scenario": scenario, "settings": settings}


def out_option(default_text: str, default: Path | None = None) -> argparse.ArgumentParser:
    """--out, the one definition; each command says its default."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--out", type=Path, default=default, metavar="DIR", help=f"output folder (default: {default_text})")
    return p


def fuzz_defaults() -> tuple[int, int]:
    from ..conformance.fuzz import SEED, SEQUENCES

    return SEQUENCES, SEED


def make_parser() -> argparse.ArgumentParser:
    from . import report
    from ..build.builder import add_arguments as add_build_arguments
    from ..conformance.checks import CHECKS
    from ..analysis.car_controllers import STRATEGY_CHOICES
    from ..analysis.estimators import ESTIMATORS
    from ..analysis.controllers import CONTROLLERS
    from ..measure.mu_slip import TABLE_4_3_SPEEDS, TIRES
    from ..system.scenario import ALGORITHMS

    P = _parents()
    parser = _Parser(prog="abs-cosim", description="Antilock-braking simulation from FMI 2.0 FMUs.")
    parser.add_argument("--version", action="version", version=f"abs-cosim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("mu-slip", parents=[P["json"]], help="peak friction table (Table 4.3) and mu-slip curves of a tire",
                       description="Peak adhesion mu_max and the slip at the peak for a tire model "
                                   "(Table 4.3), with the mu-slip family (Fig. 4.10); --json: a list of "
                                   "{v, mu_peak, slip_peak}.")
    p.add_argument("--tire", type=choice("tire", TIRES), default="lugre-steady", metavar=one_of(TIRES),
                   help="tire model (default lugre-steady)")
    p.add_argument("--preset", help="parameter preset (default: the tire's, e.g. table-4.2)")
    p.add_argument("--theta", type=float, default=1.0, help="road factor theta > 0 (default 1)")
    p.add_argument("--v", type=float, nargs="+", default=list(TABLE_4_3_SPEEDS), metavar="V",
                   help="speeds in m/s (default: Table 4.3's 30 26 22 18 14 10)")
    p.add_argument("--slip-max", type=float, default=1.0, help="upper slip bound of the search (default 1)")
    p.add_argument("--cells", type=int, default=200, help="patch cells for lugre-distributed (default 200)")
    p.add_argument("--plot", metavar="FILE.png", help="draw the mu-lambda family into FILE.png")
    p.add_argument("--compare", action="store_true",
                   help="also compare LuGre steady state with the Magic Formula at 20 m/s (Fig. 3.4)")
    p.set_defaults(run=_mu_slip)

    p = sub.add_parser("run", parents=[P["scenario"], P["settings"], out_option("results/SCENARIO[-ENGINE]"),
                                       P["json"]],
                       help="simulate a scenario: results.csv, metrics.json and figures",
                       description="Simulate a braking scenario by co-simulation of its FMUs (or with the "
                                   "monolithic reference solver) and write results.csv, metrics.json and the "
                                   "thesis's figure set.")
    p.add_argument("--stop-time", type=float, metavar="T", help="stop time [s] (default: the scenario's)")
    p.add_argument("--algorithm", type=choice("algorithm", ALGORITHMS), metavar=one_of(ALGORITHMS),
                   help="the master's algorithm (default: the scenario's)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument("--animate", action="store_true", help="also write top_view.gif, the car seen from above "
                                                           "(a four-wheel car's scenario)")
    p.add_argument("--controller", type=checked("controller", _swapped_controller), metavar=one_of(CONTROLLERS),
                   help="swap this ABS controller in (a four-wheel car: one instance at every wheel)")
    p.add_argument("--strategy", type=choice("strategy", STRATEGY_CHOICES), metavar=one_of(STRATEGY_CHOICES),
                   help="a four-wheel car: the controllers' commands through a BrakeCoordinator with this "
                        "strategy, or one controller per axle (per-axle); needs --controller")
    p.add_argument("--ymb", action="store_true",
                   help="the coordinator's yaw-moment build-up delay on the front axle (with --controller)")
    p.add_argument("--estimator", type=choice("estimator", tuple(ESTIMATORS)), metavar=one_of(ESTIMATORS),
                   help="give the model-based controllers (PI, sliding mode) the road: a friction estimator FMU "
                        "beside each (rls, observer), or the road's true theta (oracle)")
    p.add_argument("--approval", action="store_true",
                   help="a four-wheel car: the type-approval scorecard (R13-H adhesion utilisation with k_M "
                        "searched on the scenario without ABS, wheel lock, steering, lane)")
    p.set_defaults(run=_run)

    controllers = ("scenario", *CONTROLLERS)
    p = sub.add_parser("compare", parents=[P["scenario"], P["settings"], out_option("results/SCENARIO-compare"),
                                           P["json"]],
                       help="every ABS controller (and none) on one scenario",
                       description="Run a scenario (it must have an ABS controller) with each ABS controller "
                                   "swapped in: a metrics table (terminal and markdown) and overlay plots of speed, "
                                   "slip, torque, distance.")
    p.add_argument("--controllers", nargs="+", type=checked("controllers", _controller),
                   metavar=(one_of(controllers), "NAME"),
                   help="scenario: as shipped (default: scenario none pi smc rule-based bang-bang)")
    p.add_argument("--strategies", nargs="+", type=choice("strategies", STRATEGY_CHOICES),
                   metavar=(one_of(STRATEGY_CHOICES), "NAME"),
                   help="a four-wheel car: every controller with each of these strategies (a BrakeCoordinator, "
                        "or per-axle)")
    p.set_defaults(run=_compare)

    p = sub.add_parser("demo", parents=[out_option("results/demo", Path("results/demo"))],
                       help="the main job: controllers compared on the thesis's PI stop and a wet panic stop",
                       description="Compare every controller on thesis-pi (30 m/s) and panic-wet and write a "
                                   "report (markdown and PNGs).")
    p.set_defaults(run=_demo)

    p = sub.add_parser("report", parents=[out_option("results/report", Path("results/report")), P["json"]],
                       help="regenerate every table and figure of the docs into one markdown report",
                       description="Run the repository's study and benchmark scripts into OUT/pages/ and write "
                                   "OUT/report.md: thesis reproduction, controller comparison, robustness, "
                                   "importers, sweeps and benchmarks (about 25 minutes on 2 cores; --quick: about 10).")
    parts = checked("part", _part)
    p.add_argument("--only", nargs="+", type=parts, metavar=(one_of(report.NAMES), "PART"), help="only these parts")
    p.add_argument("--skip", nargs="+", type=parts, metavar=(one_of(report.NAMES), "PART"), help="all parts but these")
    p.add_argument("--quick", action="store_true", help="the benchmarks at a reduced size")
    p.set_defaults(run=_report)

    p = sub.add_parser("scenarios", parents=[P["json"]], help="list the shipped scenarios")
    p.set_defaults(run=_scenarios)

    p = sub.add_parser("export-ssp", parents=[P["scenario"]],
                       help="write a scenario as an SSP 1.0 archive (SystemStructure.ssd + FMUs)",
                       description="Write a scenario as an SSP 1.0 archive: SystemStructure.ssd with components, "
                                   "typed connectors with units, connections and parameter bindings, and the FMUs "
                                   "under resources/, each component's copy starting at its values (for importers "
                                   "that ignore the bindings: FMPy simulate_ssp, ecospy). 'abs-cosim run FILE.ssp' "
                                   "runs it back.")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="FILE.ssp", help="the archive to write")
    p.set_defaults(run=_export_ssp)

    p = sub.add_parser("export-container", parents=[P["scenario"]],
                       help="the whole system as one FMU (FMU Manipulation Toolbox container)",
                       description="Build one FMI 2.0 FMU of a scenario's whole system with FMU Manipulation "
                                   "Toolbox, from its SSP: the FMUs embedded, connected and parameterised, "
                                   "stepped in Gauss-Seidel order at the scenario's step.")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="FILE.fmu", help="the FMU to write")
    p.set_defaults(run=_export_container)

    p = sub.add_parser("validate", parents=[P["json"]], help="conformance and portability checks of FMUs, a pass/fail table",
                       description="Run every check on the given FMUs (default: all of dist/): fmpy validate, "
                                   "fmutool -check, fmpy simulate, a C host without Python (normal and bare PATH), "
                                   "libcosim, an FMI Cross-Check folder, the documentation. Exit status 1 if any "
                                   "check fails.")
    p.add_argument("fmus", nargs="*", metavar="FMU",
                   help="FMU files (default: dist/*.fmu, built if needed); one .ssp file: see validate-ssp")
    p.add_argument("--checks", type=checked("checks", _check_list), metavar=one_of(CHECKS) + "[,...]",
                   help="comma-separated subset of the checks")
    p.add_argument("--keep", type=Path, metavar="DIR", help="keep the cross-check folders in DIR")
    p.set_defaults(run=_validate)

    p = sub.add_parser("fuzz", parents=[P["json"]], help="hostile calls on FMUs (issue 11): what each returns",
                       description="Run issue 11's rows (unknown value references, bad URIs, illegal call "
                                   "sequences, hostile times and values) and seeded random call sequences on the "
                                   "given FMUs (default: all of dist/), each in a child process, in FMPy and in a C "
                                   "host; --page writes what each FMU returns for each hostile call into a docs page. "
                                   "Exit status 1 if any FMU crashes, hangs, returns Fatal or accepts what it must "
                                   "refuse.")
    p.add_argument("fmus", nargs="*", metavar="FMU", help="FMU files (default: dist/*.fmu, built if needed)")
    p.add_argument("--hosts", type=checked("hosts", _host_list), default=("fmpy", "c"), metavar="{fmpy,c}[,...]",
                   help="where the calls run (default both: fmpy,c)")
    p.add_argument("--sequences", type=int, default=fuzz_defaults()[0], metavar="N",
                   help=f"random sequences per FMU and host (default {fuzz_defaults()[0]}, ABS_FUZZ_SEQUENCES; 0: rows only)")
    p.add_argument("--seed", type=int, default=fuzz_defaults()[1], help="the sequences' seed (default ABS_FUZZ_SEED or 11)")
    p.add_argument("--page", type=Path, metavar="FILE.md",
                   help="write the table of what each FMU returns into FILE.md's fuzz block (docs/importers.md)")
    p.set_defaults(run=_fuzz)

    p = sub.add_parser("validate-ssp", parents=[P["json"]],
                       help="which importer of an SSP archive would see which parameter values",
                       description="For every parameter the SSD binds: its binding, the FMU's start value, and "
                                   "what importers that read the bindings (abs-cosim, libcosim) and that ignore "
                                   "them (FMPy simulate_ssp, ecospy) would run with. Exit status 1 if an importer "
                                   "that ignores the bindings would see another value.")
    p.add_argument("ssp", metavar="FILE.ssp", help="the archive")
    p.set_defaults(run=_validate_ssp)

    p = sub.add_parser("sweep", parents=[out_option("results/sweeps/GRID"), P["json"]],
                       help="run a grid of cases (full factorial or Monte Carlo) on Dask",
                       description="Run a sweep grid: every combination of the [grid] values and [random] "
                                   "draws, on a Dask LocalCluster of process workers (or an existing cluster), "
                                   "results streamed to OUT/cases.parquet, resumable, with summary plots.")
    p.add_argument("grid", nargs="?", help="a sweep grid .toml, or a shipped one (see --list)")
    p.add_argument("--workers", type=int, default=2, help="local worker processes (default 2; 0: no Dask)")
    p.add_argument("--scheduler", metavar="ADDR", help="an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--list", action="store_true", help="list the shipped grids")
    p.set_defaults(run=_sweep)

    p = sub.add_parser("build", help="build the FMUs into dist/ (same as build_fmu.py)")
    add_build_arguments(p)
    p.set_defaults(run=_build)
    parser.set_defaults(commands=tuple(sub.choices))  # for the message when none is given
    return parser


def main(argv=None) -> int:
    from ..build.builder import BuildError
    from ..system.scenario import ScenarioError
    from ..fmi.fmu import FmuError
    from ..engines.importers.libcosim import ImporterError
    from ..engines.master import SimulationError

    try:
        args = make_parser().parse_args(argv)
        if not getattr(args, "run", None):
            *others, last = args.commands
            raise UsageError(f"a command is required: {', '.join(others)} or {last} (see 'abs-cosim --help')")
        return args.run(args)
    except (UsageError, ParameterError, BuildError, ScenarioError, FmuError) as err:
        print(f"abs-cosim: error: {err}", file=sys.stderr)
        return 2
    except SimulationError as err:  # a run that failed; what it computed is on disk if a command wrote it
        print(f"abs-cosim: error: {err}" + (f"; partial results in {err.written}" if err.written else ""),
              file=sys.stderr)
        return 1
    except ImporterError as err:  # another importer failed to run what we gave it
        print(f"abs-cosim: error: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("abs-cosim: interrupted", file=sys.stderr)
        return 130
