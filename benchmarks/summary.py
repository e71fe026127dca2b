"""The sentences of docs/benchmarks.md that carry numbers, and its goals table, computed from the
tables the other benchmarks wrote into the same page:

    python benchmarks/summary.py [--docs DIR]

Run it after them (``abs-cosim report`` does): every number in a summary is read from a table of the
same page, so the prose cannot disagree with the tables beside it, and whether a goal is met is
decided here from the measured value, not written by hand. A table that is missing (its benchmark
was not run) makes its sentences say so.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from machine import PAGE, read_tables, write_page

DOCS = Path(__file__).resolve().parent.parent / "docs"

# the goals issue 6 set for the benchmarks
GOAL_SPEED_VS_SSP = 2.0         # our master at least 2x as fast as fmpy.ssp.simulate_ssp
GOAL_SPEED_VS_LIBCOSIM = 1.0    # not slower than libcosim
GOAL_OVERHEAD = 0.25            # wall time outside FMU calls at most 25 % of the time inside them
GOAL_EFFICIENCY = 0.85          # parallel efficiency on 2 workers
GOAL_MEMORY_CASES = 1000        # flat memory over 1000 cases ...
GOAL_MEMORY_GROWTH = 1.0        # ... read as: at most 1 MiB per 100 cases per worker after warm-up
# the goals issue 12 added
GOAL_PANIC_DRY_US = 100.0       # panic-dry stepping at most 100 µs a step (our master, Gauss-Seidel)
GOAL_THESIS_SMC_US = 40.0       # thesis-smc (4 FMUs, lumped tire) at most 40 µs a step
# the goal issue 13 added
GOAL_CAR_S_PER_S = 1.0          # car-split-mu (about 20 FMUs) at 1 ms: wall seconds per simulated second


def number(cell: str) -> float:
    return float(cell.replace("×", "").replace("%", "").replace("+", "").replace("−", "-").strip())


def row(table: list[dict], prefix: str) -> dict | None:
    first = next(iter(table[0])) if table else None
    return next((r for r in table if r[first].startswith(prefix)), None)


def tables(page: Path, name: str, count: int) -> list[list[dict]] | None:
    found = read_tables(page, name)
    return found if len(found) >= count else None


def verdict(met: bool, how: str = "") -> str:
    return "met" if met else f"**missed**{', ' + how if how else ''}"


def engines(page: Path) -> dict | None:
    t = tables(page, "engines", 2)
    if t is None:
        return None
    ours, ssp, lib = row(t[0], "our master, Gauss-Seidel (warm"), row(t[0], "fmpy.ssp"), row(t[0], "libcosim")
    over = row(t[1], "ours, gauss-seidel")
    jacobi = row(t[1], "ours, jacobi")
    step = "wall, stepping only [s]"
    m = {"ours_s": number(ours[step]), "ours_us": number(ours["per step [µs]"]),
         "ssp_s": number(ssp[step]), "ssp_us": number(ssp["per step [µs]"]),
         "overhead": number(over["overhead / inside FMU"]) / 100, "inside_s": number(over["inside FMU calls [s]"]),
         "calls": number(over["FMI calls per step"]),
         "overhead_jacobi": number(jacobi["overhead / inside FMU"]) / 100 if jacobi else None}
    if lib is not None:
        m.update(lib_s=number(lib[step]), lib_us=number(lib["per step [µs]"]))
    return m


def sweeps(page: Path) -> dict | None:
    t = tables(page, "sweep-scaling", 2)
    if t is None:
        return None
    alone, one, two = row(t[0], "this process"), row(t[0], "LocalCluster, 1"), row(t[0], "LocalCluster, 2")
    workers = t[1]
    return {"cases": int(number(two["cases"])),
            "one_s": number(one["running [s]"]), "two_s": number(two["running [s]"]),
            "alone_rate": number(alone["cases per s"]), "one_rate": number(one["cases per s"]),
            "efficiency": number(two["parallel efficiency"]) / 100,
            "memory_cases": sum(int(number(w["cases"])) for w in workers),
            "growth": [number(w["growth per 100 cases after warm-up [MiB]"]) for w in workers],
            "warm": [number(w["after warm-up"]) for w in workers], "last": [number(w["last"]) for w in workers]}


def thesis_smc_us(page: Path) -> float | None:
    """thesis-smc's µs a step with the FMUs' derivatives, from the loop-evaluations table."""
    t = tables(page, "loop-evaluations", 1)
    found = [r for r in t[0] if r["scenario"] == "thesis-smc" and r["the loop's Jacobian"] == "directional derivatives"] \
        if t else []
    return number(found[0]["µs a step (calls timed)"]) if found else None


def car_s_per_s(page: Path) -> tuple[float, float] | None:
    """(lagged, quasi-static) wall seconds per simulated second of car-split-mu, from the car table."""
    t = tables(page, "car", 1)
    found = {r["car"].strip("`"): number(r["wall s per simulated s"]) for r in t[0]} if t else {}
    if "TwoAxleCarLagged" not in found or "TwoAxleCar" not in found:
        return None
    return found["TwoAxleCarLagged"], found["TwoAxleCar"]


def goals(e: dict | None, s: dict | None, page: Path) -> str:
    lines = ["| goal | measured in this run | |", "|---|---|---|"]
    if e is None:
        lines.append("| our master vs `simulate_ssp`, libcosim; its overhead | not measured (no engines table) | — |")
    else:
        speed = e["ssp_s"] / e["ours_s"]
        lines.append(f"| our master ≥ {GOAL_SPEED_VS_SSP:g}× faster than `fmpy.ssp.simulate_ssp` on the same stop | "
                     f"{speed:.2f}× its speed ({e['ours_us']:.0f} against {e['ssp_us']:.0f} µs a step) | "
                     + verdict(speed >= GOAL_SPEED_VS_SSP, f"by a factor {GOAL_SPEED_VS_SSP / speed:.1f}") + " |")
        if "lib_s" in e:
            speed = e["lib_s"] / e["ours_s"]
            lines.append(f"| not slower than libcosim | {speed:.2f}× libcosim's speed ({e['ours_s']:.2f} against "
                         f"{e['lib_s']:.2f} s of stepping) | "
                         + verdict(speed >= GOAL_SPEED_VS_LIBCOSIM, f"{1 - speed:.0%} slower") + " |")
        else:
            lines.append("| not slower than libcosim | not measured (libcosim not installed) | — |")
        worst = max(e["overhead"], e["overhead_jacobi"] or 0.0)
        jacobi = f", Jacobi {e['overhead_jacobi']:.0%}" if e["overhead_jacobi"] is not None else ""
        lines.append(f"| master overhead ≤ {GOAL_OVERHEAD:.0%} of the time inside FMU calls | Gauss-Seidel "
                     f"{e['overhead']:.0%}{jacobi} ({e['calls']:.1f} FMI calls a step) | "
                     + verdict(worst <= GOAL_OVERHEAD, f"by {100 * (worst - GOAL_OVERHEAD):.0f} points") + " |")
        lines.append(f"| panic-dry stepping ≤ {GOAL_PANIC_DRY_US:g} µs a step (issue 12) | {e['ours_us']:.0f} µs "
                     "(our master, Gauss-Seidel) | "
                     + verdict(e["ours_us"] <= GOAL_PANIC_DRY_US, f"by a factor {e['ours_us'] / GOAL_PANIC_DRY_US:.1f}")
                     + " |")
    smc = thesis_smc_us(page)
    if smc is None:
        lines.append(f"| thesis-smc ≤ {GOAL_THESIS_SMC_US:g} µs a step (issue 12) | not measured (no loop-evaluations "
                     "table) | — |")
    else:
        lines.append(f"| thesis-smc ≤ {GOAL_THESIS_SMC_US:g} µs a step (issue 12) | {smc:.0f} µs (every FMI call timed: "
                     "a little above the untimed cost) | "
                     + verdict(smc <= GOAL_THESIS_SMC_US, f"by a factor {smc / GOAL_THESIS_SMC_US:.1f}") + " |")
    car = car_s_per_s(page)
    if car is None:
        lines.append(f"| car-split-mu at 1 ms in ≤ {GOAL_CAR_S_PER_S:g} s of wall time per simulated s (issue 13) | "
                     "not measured (no car table) | — |")
    else:
        lagged, quasi = car
        lines.append(f"| car-split-mu at 1 ms in ≤ {GOAL_CAR_S_PER_S:g} s of wall time per simulated s (issue 13) | "
                     f"{lagged:.2f} s/s with the shipped `TwoAxleCarLagged` ({quasi:.2f} with the quasi-static "
                     "`TwoAxleCar`) | " + verdict(lagged <= GOAL_CAR_S_PER_S, f"by a factor {lagged / GOAL_CAR_S_PER_S:.1f}")
                     + " |")
    if s is None:
        lines.append("| parallel efficiency; flat memory | not measured (no sweep-scaling tables) | — |")
    else:
        lines.append(f"| parallel efficiency ≥ {GOAL_EFFICIENCY:.0%} on 2 workers | {s['efficiency']:.0%} "
                     f"({s['cases']} panic stops: {s['one_s']:.1f} s on 1 worker, {s['two_s']:.1f} s on 2) | "
                     + verdict(s["efficiency"] >= GOAL_EFFICIENCY,
                               f"by {100 * (GOAL_EFFICIENCY - s['efficiency']):.0f} points") + " |")
        growth = " and ".join(f"{g:+.1f}" for g in s["growth"])
        measured = (f"{growth} MiB per 100 cases per worker after warm-up "
                    f"({' and '.join(f'{a:.1f} → {b:.1f}' for a, b in zip(s['warm'], s['last']))} MiB, "
                    f"{s['memory_cases']} cases)")
        if s["memory_cases"] < GOAL_MEMORY_CASES:
            judged = f"not judged: {s['memory_cases']} cases, the goal is over {GOAL_MEMORY_CASES}"
        else:
            judged = verdict(max(s["growth"]) <= GOAL_MEMORY_GROWTH,
                             f"more than {GOAL_MEMORY_GROWTH:g} MiB per 100 cases")
        lines.append(f"| flat memory over {GOAL_MEMORY_CASES} cases (≤ {GOAL_MEMORY_GROWTH:g} MiB per 100 cases "
                     f"per worker) | {measured} | {judged} |")
    return "\n".join(lines) + "\n"


def engines_summary(e: dict | None) -> str:
    if e is None:
        return "Not measured in this run.\n"
    text = (f"In this run our master (Gauss-Seidel) stepped in {e['ours_s']:.2f} s ({e['ours_us']:.0f} µs a step), "
            f"`simulate_ssp` in {e['ssp_s']:.2f} s ({e['ssp_us']:.0f} µs): ours is "
            f"{e['ssp_s'] / e['ours_s']:.2f}× its speed")
    if "lib_s" in e:
        ratio = e["lib_s"] / e["ours_s"]
        text += (f"; libcosim stepped in {e['lib_s']:.2f} s, so ours is {ratio:.2f}× libcosim's speed "
                 + ("(on par: within 10 %)" if abs(ratio - 1) <= 0.1 else "(faster)" if ratio > 1 else "(slower)"))
    return (text + f". Of our master's wall time, {e['inside_s']:.2f} s is inside FMU calls; the rest, "
            f"its overhead, is {e['overhead']:.0%} of that.\n")


def sweeps_summary(s: dict | None) -> str:
    if s is None:
        return "Not measured in this run.\n"
    growth = " and ".join(f"{g:+.1f}" for g in s["growth"])
    return (f"In this run: parallel efficiency {s['efficiency']:.0%} on 2 workers ({s['cases']} cases, "
            f"{s['one_s']:.1f} s running on 1 worker, {s['two_s']:.1f} s on 2); one worker against this process "
            f"alone: {s['one_rate']:.2f} against {s['alone_rate']:.2f} cases a second. Memory over "
            f"{s['memory_cases']} cases: {growth} MiB per 100 cases per worker after warm-up.\n")


def cost_summary(page: Path) -> str:
    t = tables(page, "cost-growth", 3)
    if t is None:
        return "Not measured in this run.\n"
    cells, times, fmus = t
    first, last = cells[0], cells[-1]
    n0, n1 = int(number(first["cells N"])), int(number(last["cells N"]))
    c0, c1 = number(first["per step [µs]"]), number(last["per step [µs]"])
    per_t = [number(r["per step [µs]"]) for r in times]
    x = [number(r["FMUs"]) for r in fmus]
    y = [number(r["per step [µs]"]) for r in fmus]
    mx, my = sum(x) / len(x), sum(y) / len(y)
    spread = sum((a - mx) ** 2 for a in x)
    per_fmu = (f"each FMU adds about {sum((a - mx) * (b - my) for a, b in zip(x, y)) / spread:.0f} µs a step "
               f"(least squares over {x[0]:g} to {x[-1]:g} FMUs)" if spread > 0 else
               f"what each FMU adds is not known (one system size measured: {x[0]:g} FMUs)")
    change = c1 / c0 - 1
    return (f"In this run: {n1 // n0 if n1 % n0 == 0 else round(n1 / n0, 1)} times the cells ({n0} to {n1}) cost "
            f"{abs(change):.0%} {'more' if change >= 0 else 'less'} a step ({c0:.0f} against {c1:.0f} µs); over "
            f"{times[0]['simulated [s]']} to {times[-1]['simulated [s]']} s simulated a step costs {min(per_t):.0f} "
            f"to {max(per_t):.0f} µs; and {per_fmu}.\n")


def _errors(table: list[dict]) -> dict:
    """{(scenario, algorithm): [(step ms, error in x)]} of the co-simulation rows."""
    out: dict = {}
    for r in table:
        if r["engine"].startswith("co-simulation, "):
            out.setdefault((r["scenario"], r["engine"].split(", ", 1)[1]), []).append(
                (number(r["step [ms]"]), number(r["error in x(end)"])))
    return out


def accuracy_summary(page: Path, name: str) -> str:
    t = tables(page, name, 1)
    if t is None:
        return "Not measured in this run.\n"
    parts = []
    for (scenario, algorithm), points in _errors(t[0]).items():
        points.sort()
        listed = ", ".join(f"{e * 100:.2g} % at {h:g} ms" for h, e in points)
        (h0, e0), (h1, e1) = points[0], points[-1]
        order = (f"; observed order {math.log(e1 / e0) / math.log(h1 / h0):.2f}"
                 if len(points) > 1 and e0 > 0 and e1 > 0 and h1 != h0 else "")
        parts.append(f"{scenario} ({algorithm}): {listed}{order}")
    return "In this run, the error in the distance at the end: " + "; ".join(parts) + ".\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--docs", type=Path, default=DOCS, help="the docs folder to write into")
    docs = parser.parse_args(argv).docs
    page = docs / PAGE
    e, s = engines(page), sweeps(page)
    for name, body in (("goals", goals(e, s, page)), ("engines-summary", engines_summary(e)),
                       ("sweep-scaling-summary", sweeps_summary(s)), ("cost-growth-summary", cost_summary(page)),
                       ("step-accuracy-summary", accuracy_summary(page, "step-accuracy")),
                       ("closed-loop-accuracy-summary", accuracy_summary(page, "closed-loop-accuracy"))):
        write_page(docs, name, body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
