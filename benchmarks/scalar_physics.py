#!/usr/bin/env python3
"""Cost of the physics on one value: the numpy code before issue 12 against the plain-math code (run on demand).

The old numpy versions are the copies in tests/test_scalar_physics.py (the reference that test holds the
new code to); the rows that are model methods (the lumped tire's step and outputs) are composed from them
exactly as the old methods were. Each row is the median over ``--repeat`` timeit runs of ``--number``
calls, old and new interleaved, in microseconds per call; the inputs are a braking wheel at 20 m/s.

Then, for every FMU in ``--dist`` (default dist/; several directories side by side, e.g. an old build's),
in a fresh interpreter as the FMU's shim runs it: the slave module imported from the FMU's resources, the
slave instantiated and stepped once; which of numpy and scipy were imported by then, and the time.

    python benchmarks/scalar_physics.py [--number 20000] [--repeat 7] [--dist DIR ...]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import timeit
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "fmu_src"), str(ROOT / "tests")]

import numpy as np  # noqa: E402  (the old versions use it)
import test_scalar_physics as old  # noqa: E402

from abs_physics import lugre_lumped, lugre_steady, magic_formula, pi_controller, quarter_car  # noqa: E402
from abs_physics import rule_based, slip_table, sliding_mode, tables  # noqa: E402
from abs_physics.presets import LUGRE_PRESETS, PI_PRESETS, SMC_PRESETS, WHEEL_RADIUS, lugre_params  # noqa: E402
from abs_physics.registry import MODELS  # noqa: E402

P = lugre_params(LUGRE_PRESETS["table-4.2"].values)
V, OMEGA, FZ, THETA, H = 20.0, 0.85 * 20.0 / WHEEL_RADIUS, 4000.0, 1.0, 1e-3
U_TIRE = {"v": V, "omega": OMEGA, "Fz": FZ, "theta": THETA}
V_R = WHEEL_RADIUS * OMEGA - V


def lumped_tire():
    return MODELS["LuGreLumpedTire"].from_values(MODELS["LuGreLumpedTire"].default_values())


def old_lumped_step(tire, x, u, h):
    """LuGreLumpedTire.step before issue 12: Tire.v_r through numpy, then z_step through numpy."""
    v_r = float(old.old_relative_velocity(u["v"], u["omega"], tire.R))
    return [float(old.old_z_step(x[0], v_r, h, u["theta"], tire.lugre))]


def old_lumped_outputs(tire, x, u):
    """Tire.outputs of the lumped tire before issue 12."""
    v_r = float(old.old_relative_velocity(u["v"], u["omega"], tire.R))
    mu = float(old.old_lumped_mu(x[0], v_r, u["theta"], tire.lugre))
    kappa = float(old.old_iso_slip(u["v"], u["omega"], tire.R, tire.v_eps))
    return {"Fx": mu * u["Fz"], "mu": mu, "kappa": kappa, "z": float(x[0])}


def rows():
    """(name, old callable, new callable) of every measured call."""
    tire = lumped_tire()
    x = [float(lugre_lumped.steady_z(V_R, THETA, P))]
    car = quarter_car.QuarterCarParams.from_values(quarter_car.QUARTER_CAR_PRESETS["consistent"].values)
    car_state = quarter_car.CarState(V, OMEGA, 3.0)

    pi_values = {**PI_PRESETS["consistent"].values, "Tb_max": 3000.0, "modulating": False, "R": WHEEL_RADIUS}
    pi_p = pi_controller.PIParams.from_values(pi_values)
    pi_table = lugre_steady.believed_peak_table(lugre_params(pi_values), pi_values)
    pi_speeds, pi_slips = np.array(pi_table.speeds), np.array(pi_table.slips)
    pi_state = pi_controller.PIState(400.0, 900.0, 0.1, True)

    smc_values = {**SMC_PRESETS["thesis-as-coded"].values, "modulating": False}
    smc_p = sliding_mode.SMCParams.from_values(smc_values)
    smc_table = lugre_steady.believed_peak_table(smc_p.lugre, smc_values)
    smc_speeds, smc_slips = np.array(smc_table.speeds), np.array(smc_table.slips)
    smc_state = sliding_mode.SMCState(lam_prev=0.12)

    rule_p = rule_based.RuleParams(0.005, 15.0, 8.0, 40.0, 0.12, 9.0, 0.01, 1.0, WHEEL_RADIUS)
    rule_state = rule_based.initial(OMEGA * 1.01, rule_p)

    table = slip_table.slip_table(slip_table.SIMULINK_TABLE)
    mf = magic_formula.coefficients(magic_formula.MAGIC_FORMULA_PRESETS["table-b.5"].values)
    kappa = -0.15
    driver_t, driver_T = (0.0, 0.5, 0.6, 1.1, 1.2, 1.7, 1.8), (200.0, 200.0, 2000.0, 2000.0, 0.0, 0.0, 1000.0)
    driver_np = (np.array(driver_t), np.array(driver_T))

    return [
        ("lugre_lumped.z_step", lambda: old.old_z_step(x[0], V_R, H, THETA, P),
         lambda: lugre_lumped.z_step(x[0], V_R, H, THETA, P)),
        ("LuGreLumpedTire.step", lambda: old_lumped_step(tire, x, U_TIRE, H), lambda: tire.step(0.0, H, x, U_TIRE)),
        ("LuGreLumpedTire.outputs", lambda: old_lumped_outputs(tire, x, U_TIRE), lambda: tire.outputs(0.0, x, U_TIRE)),
        ("lugre_steady.steady_mu", lambda: old.old_steady_mu(V_R, WHEEL_RADIUS * OMEGA, THETA, P),
         lambda: lugre_steady.steady_mu(V_R, WHEEL_RADIUS * OMEGA, THETA, P)),
        ("magic_formula.mu", lambda: old.old_mf_mu(kappa, FZ, THETA, mf),
         lambda: magic_formula.mu(kappa, FZ, THETA, mf)),
        ("slip_table.mu (table lookup)", lambda: old.old_table_mu(kappa, THETA, table),
         lambda: slip_table.mu(kappa, THETA, table)),
        ("quarter_car.step, 1 ms (unchanged)", lambda: quarter_car.step(car_state, -3000.0, 800.0, FZ, H, car),
         lambda: quarter_car.step(car_state, -3000.0, 800.0, FZ, H, car)),
        ("PI sample + lambda* lookup",
         lambda: old.old_pi_sample(pi_state, V, OMEGA, 1500.0, float(np.interp(V, pi_speeds, pi_slips)), pi_p),
         lambda: pi_controller.sample(pi_state, V, OMEGA, 1500.0, pi_table.slip(V), pi_p)),
        ("SMC sample + lambda* lookup",
         lambda: old.old_smc_sample(smc_state, x[0], V, OMEGA, 1500.0, float(np.interp(V, smc_speeds, smc_slips)),
                                    smc_p),
         lambda: sliding_mode.sample(smc_state, x[0], V, OMEGA, 1500.0, smc_table.slip(V), smc_p)),
        ("rule-based sample", lambda: old.old_rule_sample(rule_state, OMEGA, 1500.0, rule_p),
         lambda: rule_based.sample(rule_state, OMEGA, 1500.0, rule_p)),
        ("driver table lookup", lambda: old.old_evaluate(0.65, *driver_np),
         lambda: tables.evaluate(0.65, driver_t, driver_T)),
    ]


def per_call(fn, number: int, repeat: int) -> list[float]:
    return [t / number * 1e6 for t in timeit.repeat(fn, number=number, repeat=repeat)]


#: run in a fresh interpreter per FMU: import the slave module from resources/, instantiate, step once
FMU_PROBE = r"""
import sys, time, importlib
res, name = sys.argv[1], sys.argv[2]
sys.path.insert(0, res)
t0 = time.perf_counter()
mod = importlib.import_module(name)
t1 = time.perf_counter()
at_import = [m for m in ("numpy", "scipy") if m in sys.modules]
slave = getattr(mod, name)(instance_name="probe", resources=res, visible=False)
slave.enter_initialization_mode(); slave.exit_initialization_mode(); slave.do_step(0.0, 0.001)
t2 = time.perf_counter()
at_step = [m for m in ("numpy", "scipy") if m in sys.modules]
print(",".join(at_import) or "-", ",".join(at_step) or "-", f"{(t1 - t0) * 1e3:.0f}", f"{(t2 - t1) * 1e3:.0f}")
"""


def probe_fmus(dist: Path) -> dict[str, str]:
    """FMU name -> 'numpy at import | by the first step | import ms | instantiate+step ms'."""
    found = {}
    for fmu in sorted(dist.glob("*.fmu")):
        with tempfile.TemporaryDirectory() as d:
            zipfile.ZipFile(fmu).extractall(d)
            res = Path(d) / "resources"
            name = (res / "slavemodule.txt").read_text().strip().removesuffix(".py")
            out = subprocess.run([sys.executable, "-c", FMU_PROBE, str(res), name], capture_output=True, text=True,
                                 cwd=d)
            found[fmu.stem] = " | ".join(out.stdout.split()) if out.returncode == 0 else \
                "failed: " + (out.stderr.strip().splitlines() or ["?"])[-1]
    return found


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--number", type=int, default=20000, help="calls per timeit run")
    ap.add_argument("--repeat", type=int, default=7, help="timeit runs per row (median)")
    ap.add_argument("--dist", type=Path, nargs="*", default=[ROOT / "dist"],
                    help="directories of built FMUs to probe (default dist/); none: skip the probe")
    args = ap.parse_args(argv)
    print(f"{'per call [us]':38s} {'numpy (old)':>12s} {'math (new)':>12s} {'old/new':>8s}")
    for name, old_fn, new_fn in rows():
        before, after = [], []
        for _ in range(args.repeat):  # interleaved, so that a noisy neighbour hits both alike
            before += per_call(old_fn, args.number, 1)
            after += per_call(new_fn, args.number, 1)
        b, a = statistics.median(before), statistics.median(after)
        print(f"{name:38s} {b:12.2f} {a:12.2f} {b / a:7.1f}x")
    if args.dist:
        probes = [probe_fmus(d) for d in args.dist]
        print("\nmodules imported | by the first step | import [ms] | instantiate + step [ms]")
        print(f"{'FMU':24s} " + "   ".join(f"{str(d):44s}" for d in args.dist))
        for name in sorted(set().union(*probes)):
            print(f"{name:24s} " + "   ".join(f"{p.get(name, '(none)'):44s}" for p in probes))


if __name__ == "__main__":
    main()
