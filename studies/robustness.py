#!/usr/bin/env python3
"""Robustness of the ABS controllers (docs/robustness.md): a wrong belief about the road, a road that
changes under the car, and a slower brake actuator.

    python studies/robustness.py

1. theta_hat mismatch: the PI controller's lambda* comes from its own tire model at theta_hat; run it
   on the panic stop over every road with every belief.
2. dry-to-ice: every controller on the changing road.
3. actuator lag: every controller on the dry panic stop with tau = 0 ... 30 ms.
4. estimating the road (issue 15, studies/robustness_estimators.py): the model-based controllers with a
   fixed belief, the true theta, and each friction estimator; the estimators' learning gates.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pages

import numpy as np

from abs_cosim.measure import plots
from abs_cosim.analysis.compare import compare
from abs_cosim.analysis.controllers import CONTROLLERS, with_controller
from abs_cosim import simulate
from abs_cosim.system.loading import load
from abs_cosim.apps.pages import write_block

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "robustness.md"
FIG = ROOT / "docs" / "figures"
ROADS = ("panic-dry", "panic-wet", "panic-snow", "panic-ice")
THETA_ROAD = {"panic-dry": 1.0, "panic-wet": 1.33, "panic-snow": 4.0, "panic-ice": 8.0}
BELIEFS = (0.6, 1.0, 1.33, 2.0, 4.0, 8.0)
LAGS = (0.0, 0.005, 0.01, 0.02, 0.03)
CHOICES = ("none", "pi", "smc", "rule-based", "bang-bang")


def stop(sc) -> dict:
    return simulate(sc).metrics


def belief_study():
    table = np.zeros((len(ROADS), len(BELIEFS)))
    for i, road in enumerate(ROADS):
        for j, belief in enumerate(BELIEFS):
            sc = load(road)
            sc.components["abs"].parameters["theta_hat"] = belief
            table[i, j] = stop(sc)["stopping_distance_m"]
            print(f"  {road} theta_hat = {belief:g}: {table[i, j]:.1f} m", file=sys.stderr)
    return table


def lag_study():
    table = np.zeros((len(CHOICES), len(LAGS)))
    for j, tau in enumerate(LAGS):
        base = load("panic-dry")
        base.components["actuator"].parameters["tau"] = tau
        for i, choice in enumerate(CHOICES):
            table[i, j] = stop(with_controller(base, choice))["stopping_distance_m"]
            print(f"  tau = {tau * 1e3:g} ms {choice}: {table[i, j]:.1f} m", file=sys.stderr)
    return table


def belief_markdown(table) -> str:
    head = "| road (θ) | " + " | ".join(f"θ̂ = {b:g}" for b in BELIEFS) + " |\n|---|" + "---|" * len(BELIEFS) + "\n"
    rows = []
    for road, values in zip(ROADS, table):
        best = np.argmin(values)
        cells = [f"**{v:.1f}**" if k == best else f"{v:.1f}" for k, v in enumerate(values)]
        rows.append(f"| {road} ({THETA_ROAD[road]:g}) | " + " | ".join(cells) + " |")
    return head + "\n".join(rows) + "\n"


def lag_markdown(table) -> str:
    head = "| controller | " + " | ".join(f"τ = {t * 1e3:g} ms" for t in LAGS) + " |\n|---|" + "---|" * len(LAGS) + "\n"
    return head + "\n".join(f"| {CONTROLLERS[c].label} | " + " | ".join(f"{v:.1f}" for v in row) + " |"
                            for c, row in zip(CHOICES, table)) + "\n"


def figures(beliefs, lags):
    plt = plots.plt
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    image = axes[0].imshow(beliefs / beliefs.min(axis=1, keepdims=True), cmap="viridis_r", aspect="auto")
    axes[0].set_xticks(range(len(BELIEFS)), [f"{b:g}" for b in BELIEFS])
    axes[0].set_yticks(range(len(ROADS)), [f"{r} ({THETA_ROAD[r]:g})" for r in ROADS])
    axes[0].set_xlabel("the PI controller's belief θ̂")
    axes[0].set_title("stopping distance / best for that road", fontsize=10)
    for i in range(len(ROADS)):
        for j in range(len(BELIEFS)):
            axes[0].text(j, i, f"{beliefs[i, j]:.0f}", ha="center", va="center", fontsize=8, color="w")
    fig.colorbar(image, ax=axes[0])
    for c, row in zip(CHOICES, lags):
        axes[1].plot(np.array(LAGS) * 1e3, row, "o-", label=CONTROLLERS[c].label)
    axes[1].set_xlabel("actuator time constant τ [ms]")
    axes[1].set_ylabel("stopping distance [m]")
    axes[1].set_title("panic-dry: every controller against actuator lag", fontsize=10)
    axes[1].grid(True, alpha=0.3)
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    path = FIG / "robustness.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    global DOC, FIG
    DOC, FIG = pages.target(argv, DOC, __doc__.splitlines()[0])
    print("theta_hat against the road ...", file=sys.stderr)
    beliefs = belief_study()
    write_block(DOC, "belief", belief_markdown(beliefs))
    print("dry-to-ice ...", file=sys.stderr)
    comparison = compare("dry-to-ice", ("scenario",) + CHOICES[:1] + CHOICES[2:])
    write_block(DOC, "dry-to-ice", comparison.table(markdown=True) + "\n")
    comparison_fig = FIG / "robustness-dry-to-ice.png"
    from abs_cosim.analysis.compare import overlay_figures
    written = overlay_figures(comparison, FIG)
    written[0].replace(comparison_fig)
    print("actuator lag ...", file=sys.stderr)
    lags = lag_study()
    write_block(DOC, "lag", lag_markdown(lags))
    figures(beliefs, lags)
    print("estimating the road ...", file=sys.stderr)
    import robustness_estimators as estimators

    runs = estimators.study()
    write_block(DOC, "estimators", estimators.table_markdown(runs))
    write_block(DOC, "estimator-goals", estimators.goals_markdown(estimators.goals(runs)))
    estimators.figure(runs, FIG / "robustness-estimators.png")
    write_block(DOC, "estimator-gates", estimators.gate_markdown(estimators.gate_study()))
    print(DOC.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
