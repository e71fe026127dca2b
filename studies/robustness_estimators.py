"""The estimation part of docs/robustness.md (issue 15): model-based controllers given an estimate of the road.

Called by studies/robustness.py. Each case runs a controller four ways: with the scenario's fixed belief
theta_hat, with the road's true theta handed to it (``oracle``), and with each FrictionEstimator
(``rls``, ``observer``; abs_cosim.analysis.estimators). What it measures: the stopping distance against the
true-theta stop, how fast theta_hat settles within 10 % of the road's theta (after a jump, from the first
braking on a uniform road), and what a wrong belief costs with and without an estimator.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np

from abs_cosim import simulate
from abs_cosim.analysis.controllers import with_controller
from abs_cosim.analysis.estimators import LABELS, with_estimator
from abs_cosim.system.loading import load

VARIANTS = ("none", "oracle", "rls", "observer")
ESTIMATORS = ("rls", "observer")
CORNERS = ("fl", "fr", "rl", "rr")
#: the goals of issue 15: a stop within this of the true-theta stop, by kind of road
GOALS = {"uniform": 0.03, "jump": 0.06}
SETTLE_BAND, SETTLE_GOAL = 0.10, 0.3


@dataclass(frozen=True)
class Case:
    label: str
    scenario: str
    kind: str                      # "uniform" or "jump"
    controller: str | None = None  # swapped in (None: the scenario's, the PI)
    belief: float | None = None    # the controller's theta_hat, if not the scenario's
    car: bool = False
    #: the controller's own tire model as the plant's: the quarter car's tire scales sigma2 by theta too (the
    #: scenarios' PI has it); the sliding-mode preset does not, and its curve then peaks at a locked wheel for
    #: theta >= 2.7 (the text says what that does)
    tire_model: tuple = (("theta_scales_sigma2", True),)


CASES = (
    Case("panic-dry", "panic-dry", "uniform"),
    Case("panic-dry", "panic-dry", "uniform", controller="smc"),
    Case("panic-ice, believes dry", "panic-ice", "uniform"),
    Case("panic-ice, believes dry", "panic-ice", "uniform", controller="smc"),
    Case("panic-ice, believes dry; σ2 not scaled", "panic-ice", "uniform", controller="smc", tire_model=()),
    Case("panic-dry, believes ice (θ̂ = 8)", "panic-dry", "uniform", belief=8.0),
    Case("dry-to-ice", "dry-to-ice", "jump"),
    Case("dry-to-ice", "dry-to-ice", "jump", controller="smc"),
    Case("ice-to-dry", "ice-to-dry", "jump"),
    Case("ice-to-dry", "ice-to-dry", "jump", controller="smc"),
    # the car's tires are Magic Formula tires: the PI's tire model stays the preset's (its theta is a LuGre model's)
    Case("car-split-mu-sides", "car-split-mu-sides", "uniform", controller="pi", car=True, tire_model=()),
    Case("car-split-mu (drifts across the line)", "car-split-mu", "jump", controller="pi", car=True, tire_model=()),
    Case("car-dry-to-ice", "car-dry-to-ice", "jump", controller="pi", car=True, tire_model=()),
    Case("car-ice-to-dry", "car-ice-to-dry", "jump", controller="pi", car=True, tire_model=()),
)


@dataclass
class Run:
    distance: float
    time: np.ndarray
    theta: dict = field(default_factory=dict)      # wheel -> the road's theta there over time
    estimate: dict = field(default_factory=dict)   # wheel -> theta_hat over time
    confidence: dict = field(default_factory=dict)


def scenario(case: Case, variant: str, parameters: dict | None = None):
    sc = load(case.scenario)
    if case.controller is not None:
        sc = with_controller(sc, case.controller)
    for name, comp in sc.components.items():
        if comp.fmu in ("PIController", "SlidingModeController"):
            comp.parameters = dict(comp.parameters, **dict(case.tire_model))
            if case.belief is not None:
                comp.parameters["theta_hat"] = case.belief
    return sc if variant == "none" else with_estimator(sc, variant, parameters)


def run(case: Case, variant: str, parameters: dict | None = None) -> Run:
    sc = scenario(case, variant, parameters)
    wheels = CORNERS if case.car else ("",)
    road = {w: (f"road_{w}.theta" if w else "road.theta") for w in wheels}
    result = simulate(sc, output=list(road.values()))
    out = Run(float(result.metrics["stopping_distance_m"]), np.asarray(result.time))
    for w in wheels:
        est = f"est_{w}" if w else "est"
        out.theta[w] = np.asarray(result[road[w]])
        if f"{est}.theta_hat" in result:
            out.estimate[w] = np.asarray(result[f"{est}.theta_hat"])
            out.confidence[w] = np.asarray(result[f"{est}.confidence"])
    return out


def settle_time(r: Run, wheel: str) -> float | None:
    """After the road's last change at this wheel (a jump) or from the first informative sample (a uniform
    road): the time from which theta_hat stays within 10 % of the road's theta; None if it never does."""
    theta, est, t = r.theta[wheel], r.estimate[wheel], r.time
    changed = np.flatnonzero(np.abs(np.diff(theta)) > 1e-9)
    if changed.size:
        start = changed[-1] + 1
    else:
        informed = np.flatnonzero(r.confidence[wheel] > 0.0)
        if not informed.size:
            return None
        start = informed[0]
    ok = np.abs(est / theta - 1.0) <= SETTLE_BAND
    bad = np.flatnonzero(~ok[start:])
    if not bad.size:
        return float(t[start] - t[start])
    last_bad = start + bad[-1]
    return None if last_bad + 1 >= len(t) else float(t[last_bad + 1] - t[start])


def study():
    """{case: {variant: Run}}."""
    runs = {}
    for case in CASES:
        runs[case] = {}
        for variant in VARIANTS:
            runs[case][variant] = run(case, variant)
            print(f"  {case.label} {case.controller or 'pi'} {variant}: {runs[case][variant].distance:.1f} m",
                  file=sys.stderr)
    return runs


def _controller(case: Case) -> str:
    return {"smc": "sliding mode", "pi": "PI", None: "PI"}[case.controller]


def table_markdown(runs) -> str:
    head = ("| case | controller | fixed belief [m] | true θ given [m] | slip-curve RLS [m] | LuGre observer [m] "
            "| θ̂ within 10 % after [s] (RLS / observer) | goal |\n|---|---|---|---|---|---|---|---|\n")
    rows = []
    for case, r in runs.items():
        oracle = r["oracle"].distance
        cells = []
        for v in ESTIMATORS:
            d = r[v].distance / oracle - 1.0
            mark = "" if abs(d) <= GOALS[case.kind] else " ✗"
            cells.append(f"{r[v].distance:.1f} ({100 * d:+.1f} %){mark}")
        if case.car:
            settle = "θ̂ at the stop: " + ", ".join(f"{w} {r['rls'].estimate[w][-1]:.2f}" for w in CORNERS)
        else:
            times = [settle_time(r[v], "") for v in ESTIMATORS]
            settle = " / ".join("never" if s is None else f"{s:.2f}" for s in times)
        rows.append(f"| {case.label} | {_controller(case)} | {r['none'].distance:.1f} | {oracle:.1f} | "
                    + " | ".join(cells) + f" | {settle} | ≤ {100 * GOALS[case.kind]:g} % |")
    return head + "\n".join(rows) + "\n"


def goals(runs) -> dict:
    """The goals' numbers: the worst stop per kind, the slowest settling after a jump, the wrong belief's cost."""
    worst = {kind: max(abs(r[v].distance / r["oracle"].distance - 1.0) for c, r in runs.items() if c.kind == kind
                       for v in ESTIMATORS) for kind in GOALS}
    settles = [settle_time(r[v], "") for c, r in runs.items() if c.kind == "jump" and not c.car for v in ESTIMATORS]
    costs = {}
    for c, r in runs.items():
        if c.car or c.controller is not None or r["none"].distance - r["oracle"].distance < 1.0:
            continue
        fixed_cost = r["none"].distance - r["oracle"].distance
        costs[c.label] = (fixed_cost, {v: 1.0 - (r[v].distance - r["oracle"].distance) / fixed_cost
                                       for v in ESTIMATORS})
    return {"worst": worst, "settle": settles, "costs": costs}


def goals_markdown(g) -> str:
    lines = []
    for kind, limit in GOALS.items():
        ok = "met" if g["worst"][kind] <= limit else "**missed**"
        lines.append(f"- Within {100 * limit:g} % of the true-θ stop on {'uniform roads' if kind == 'uniform' else 'a jump'}: "
                     f"{ok} (worst {100 * g['worst'][kind]:.2f} %).")
    slowest = max((s for s in g["settle"] if s is not None), default=None)
    never = sum(s is None for s in g["settle"])
    ok = "met" if never == 0 and slowest is not None and slowest <= SETTLE_GOAL else "**missed**"
    lines.append(f"- θ̂ within 10 % of θ within {SETTLE_GOAL:g} s after a jump (quarter car): {ok} (slowest "
                 f"{slowest:.2f} s{'' if not never else f'; {never} never'}).")
    for label, (cost, cut) in g["costs"].items():
        ok = "met" if min(cut.values()) >= 0.75 else "**missed**"
        lines.append(f"- The wrong belief's cost on {label} ({cost:.1f} m with the fixed belief) cut by at least "
                     f"three quarters: {ok} (" + ", ".join(f"{LABELS[v]} {100 * c:.0f} %" for v, c in cut.items())
                     + ").")
    return "\n".join(lines) + "\n"


#: the learning gates compared (excitation_slip, excitation_sensitivity)
GATES = ((0.02, 0.0), (0.005, 0.0), (0.005, 0.25), (0.005, 0.1))


def gate_study():
    cases = [c for c in CASES if not c.car and c.controller is None]
    table = {}
    for case in cases:
        oracle = run(case, "oracle").distance
        table[case.label] = [run(case, "rls", {"excitation_slip": s, "excitation_sensitivity": r}).distance / oracle - 1
                             for s, r in GATES]
        print(f"  gates {case.label}: " + ", ".join(f"{100 * x:+.1f} %" for x in table[case.label]), file=sys.stderr)
    return table


def gate_markdown(table) -> str:
    names = [f"slip ≥ {100 * s:g} %" + (f", r² ≥ {r:g}" if r else "") for s, r in GATES]
    head = "| case (PI, slip-curve RLS) | " + " | ".join(names) + " |\n|---|" + "---|" * len(GATES) + "\n"
    return head + "\n".join(f"| {label} | " + " | ".join(f"{100 * x:+.1f} %" for x in row) + " |"
                            for label, row in table.items()) + "\n"


def figure(runs, path):
    from abs_cosim.measure import plots

    plt = plots.plt
    shown = [c for c in runs if c.controller is None and not c.car] + [c for c in runs if c.car][:3]
    fig, axes = plt.subplots(2, 4, figsize=(17, 7), sharey=False)
    for ax, case in zip(axes.flat, shown):
        r = runs[case]
        wheels = ("fl", "fr") if case.scenario.startswith("car-split") else ("fl",) if case.car else ("",)
        for w in wheels:
            tag = f" {w}" if w else ""
            ax.plot(r["oracle"].time, r["oracle"].theta[w], "k-", lw=2.2, alpha=0.35, label=f"road θ{tag}")
            for v, style in (("rls", "-"), ("observer", "--")):
                ax.plot(r[v].time, r[v].estimate[w], style, lw=1.1, label=f"{LABELS[v]}{tag}")
        ax.set_yscale("log")
        ax.set_ylim(0.4, 25)
        ax.set_xlim(0, min(3.0, r["oracle"].time[-1]))
        ax.set_title(f"{case.label} ({_controller(case)})", fontsize=9)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("θ, θ̂")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, loc="best")
    for ax in list(axes.flat)[len(shown):]:
        ax.axis("off")
    fig.suptitle("θ̂ of the two estimators against the road's θ (first 3 s)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
