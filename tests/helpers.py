"""Helpers several test modules share (a plain module, not collected: no test module imports another)."""

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np

from abs_cosim import simulate


def run(scenario, v0=None, engine="cosim"):
    """One run of a scenario (name or Scenario) with the given engine and initial speed."""
    return simulate(scenario, engine=engine, v0=v0)


def with_ssd(archive: Path, out: Path, change) -> Path:
    """A copy of an SSP archive at ``out`` whose SystemStructure.ssd text is ``change(text)``."""
    with zipfile.ZipFile(archive) as src, zipfile.ZipFile(out, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            dst.writestr(item, change(data.decode()) if item.filename == "SystemStructure.ssd" else data)
    return out


def simulink_example_in_its_own_units(ctrl=1):
    """sldemo_absbrake's equations, in ft, lbf, slug, s, written out independently of abs-cosim:
    the sign of the slip error held for 1 ms, RK4 at 0.1 ms inside, the wheel kept at omega >= 0.
    ctrl = 0 is the example's run without ABS (the slip feedback cut: u = +1, maximum braking)."""
    g, v0, Rr, Kf, m, PBmax, TB, I = 32.18, 88.0, 15 / 12, 1.0, 50.0, 1500.0, 0.01, 5.0
    slips = np.arange(0, 1.0001, 0.05)
    mus = [0, .4, .8, .97, 1.0, .98, .96, .94, .92, .9, .88, .855, .83, .81, .79, .77, .75, .73, .72, .71, .7]
    W = m * g / 4
    stop = 0.5 / 0.3048  # v <= 0.5 m/s

    def f(s, u):
        v, w, y, P, _ = s
        mu = float(np.interp(1 - w * Rr / v, slips, mus))
        dP = 0.0 if (P <= 0 and y < 0) or (P >= PBmax and y > 0) else y
        return np.array([-mu * W / m, (mu * W * Rr - Kf * P) / I, (100 * u - y) / TB, dP, v])

    x = np.array([v0, v0 / Rr, 0.0, 0.0, 0.0])  # v, omega, lag y, pressure P, distance
    t, dt, n = 0.0, 1e-3, 10
    while x[0] > stop:
        u = 1.0 if 0.2 - ctrl * (1 - x[1] * Rr / x[0]) >= 0 else -1.0
        previous, h = x.copy(), dt / n
        for _ in range(n):
            k1 = f(x, u)
            k2 = f(x + 0.5 * h * k1, u)
            k3 = f(x + 0.5 * h * k2, u)
            k4 = f(x + h * k3, u)
            x = x + h * (k1 + 2 * k2 + 2 * k3 + k4) / 6
            x[1], x[3] = max(x[1], 0.0), min(max(x[3], 0.0), PBmax)
        t += dt
    frac = (previous[0] - stop) / (previous[0] - x[0])
    distance = previous[4] + frac * (x[4] - previous[4])
    return distance * 0.3048, t - dt + frac * dt


SHIM_CASES = Path(__file__).with_name("shim_cases.py")


def shim_case(case: str, *args) -> dict:
    """A case of shim_cases.py in its own process (a call that used to crash takes only it down): its RESULT."""
    run = subprocess.run([sys.executable, str(SHIM_CASES), case, *map(str, args)], capture_output=True,
                         text=True, timeout=240)
    assert run.returncode == 0, f"{case} {args}: exit {run.returncode}\n{run.stdout[-3000:]}\n{run.stderr[-3000:]}"
    line = next(line for line in run.stdout.splitlines() if line.startswith("RESULT "))
    return json.loads(line[len("RESULT "):])


def said(messages, *parts) -> bool:
    """One message holds every part."""
    return any(all(p in m for p in parts) for m in messages)
