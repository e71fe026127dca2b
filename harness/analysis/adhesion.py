"""k_M of R13-H Annex 6 for a four-wheel car scenario: the highest braking rate reachable without ABS and
without a wheel lock, found by a search over constant brake demands on the same car and road (issue 14
item 3; ``measure.approval`` has the criteria).

Each trial runs the scenario without ABS from ``V0`` (50 km/h, above the 40 -> 20 km/h window the braking
rate is measured in) with the driver's demand a step to a constant level at t = 0 (the car's brake-force
distribution, its actuators' ``demand_share``, held: one pressure for the car); a trial locks if any wheel's
braking slip exceeds 0.95 above 15 km/h. The braking rate grows with the level until the first wheel
locks, so the search bisects on the level between one that does not lock and one that does, and k_M is the
braking rate of the highest level that did not. R13-H itself measures k per axle (one axle braked at a
time) and combines them with the axle loads; this search brakes both axles at the car's own distribution,
which is what the car can do without ABS, and is the issue's reading.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..engines.simulation import prepare, simulate
from ..measure.car_metrics import driver_of
from ..system.assembly import build_system
from ..system.roles import find
from ..system.scenario import Scenario, ScenarioError

#: the trials' initial speed [m/s]: 50 km/h
V0 = 50.0 / 3.6
#: the trials' demand rises to its level in this time [s] (a step a driver can make)
RISE = 0.05


@dataclass
class Search:
    k_m: float | None                 # the highest braking rate without a lock [1], None if none was found
    level: float                      # the demand [N m] that gave it
    trials: list = field(default_factory=list)  # (level, braking rate or None, locked)


def _trial(base: Scenario, driver: str, level: float, v0: float) -> tuple[float | None, bool]:
    sc = base.copy()
    spec = sc.components[driver]
    params = {**spec.parameters, "profile": "step", "t_start": 0.0, "rise_time": RISE, "level": level}
    if "brake_trigger" in params or spec.fmu == "SteeringDriver":
        params["brake_trigger"] = "time"
    spec.parameters = params
    sc.stop_when = None
    with build_system(sc) as system:
        m = simulate(system, v0=v0).metrics  # the car's metrics carry R13-H's numbers (car_metrics)
    return m["braking_rate_z"], bool(m["lock_above_15kmh_s"] > 0.0)


def max_braking_rate(scenario, *, v0: float = V0, level_max: float = 4000.0, iterations: int = 10,
                     progress=None) -> Search:
    """k_M of a car scenario (a name, a .toml or a Scenario; run as shipped, without ABS)."""
    base = prepare(scenario)
    with build_system(base) as system:
        if find(system, "car") is None:
            raise ScenarioError(f"scenario {base.name}: k_M is a four-wheel car's (no car here)")
        driver = driver_of(system)
        if driver is None:
            raise ScenarioError(f"scenario {base.name} has no driver whose demand to hold constant")
        driver = driver.name
    # long enough to slow from v0 through 20 km/h at the weakest braking tried
    base.stop_time = max(base.stop_time, 10.0)
    search = Search(None, 0.0)
    z, locked = _trial(base, driver, level_max, v0)
    search.trials.append((level_max, z, locked))
    if not locked:  # the brakes cannot lock a wheel: their strongest demand is the car's best
        search.k_m, search.level = z, level_max
        return search
    lo, hi = 0.0, level_max
    for i in range(iterations):
        mid = 0.5 * (lo + hi)
        z, locked = _trial(base, driver, mid, v0)
        search.trials.append((mid, z, locked))
        if locked:
            hi = mid
        else:
            lo = mid
            if z is not None and (search.k_m is None or z > search.k_m):
                search.k_m, search.level = z, mid
        if progress:
            progress(i + 1, iterations)
    return search
