"""Sweep grids: which cases a sweep runs, written as TOML.

    name = "theta-controllers"
    description = "..."
    scenario = "panic-dry"              # a shipped scenario, or a .toml / .ssp path (relative to this file)

    [simulation]                        # optional: the scenario's run settings for every case
    step = 1e-3
    stop_time = 12.0

    [grid]                              # full factorial: every combination of these values
    controller = ["none", "pi", "smc"]  # the ABS controller swapped in (see abs_cosim.analysis.controllers)
    scenario = ["car-split-mu", "car-straight-ice"]   # the scenario itself (the top-level one is the default)
    strategy = ["individual", "select-low"]           # a car's BrakeCoordinator strategy (with a controller)
    "road.theta_constant" = [1.0, 1.33, 2.0, 4.0, 8.0]     # any component parameter, "component.name"
    "car.v0, abs.theta_hat" = [[20.0, 1.0], [30.0, 1.33]]  # zipped: values that go together

    [random]                            # seeded Monte Carlo: `samples` draws, each crossed with the grid
    samples = 50
    seed = 1
    "car.v0" = { uniform = [20.0, 35.0] }
    "actuator.tau" = { normal = [0.01, 0.002] }
    "abs.preset" = { choice = ["consistent", "thesis-as-coded"] }

Sample i is drawn from its own generator, seeded with (seed, i): adding samples keeps the earlier
ones, so a sweep can be extended and resumed. A case's id is a digest of the scenario, the settings
and its values: the same case has the same id in every run of the grid.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..system.loading import shipped_or_file
from ..system.scenario import ScenarioError

SHIPPED_GRIDS = Path(__file__).resolve().parents[1] / "sweeps"
DISTRIBUTIONS = ("uniform", "normal", "choice")
CONTROLLER_KEY = "controller"
#: a four-wheel car's grid may sweep the scenario itself and the brake coordinator's strategy
#: (``analysis.car_controllers.with_strategy``; it needs a controller other than none)
SCENARIO_KEY, STRATEGY_KEY = "scenario", "strategy"
#: the keys that are not "component.parameter": they choose the system variant a case runs on
VARIANT_KEYS = (CONTROLLER_KEY, SCENARIO_KEY, STRATEGY_KEY)


@dataclass
class Case:
    index: int
    id: str
    values: dict          # key ("controller" or "component.parameter") -> value


@dataclass
class Grid:
    name: str
    scenario: str
    description: str = ""
    settings: dict = field(default_factory=dict)       # step, stop_time, algorithm
    axes: list = field(default_factory=list)           # [(keys tuple, [value tuples])]
    random: dict = field(default_factory=dict)         # key -> (distribution, args)
    samples: int = 0
    seed: int = 0
    source: str = ""

    @property
    def keys(self) -> list[str]:
        """Every swept key, grid axes first, in the file's order."""
        keys = [k for ks, _ in self.axes for k in ks] + list(self.random)
        return list(dict.fromkeys(keys))

    def size(self) -> int:
        n = int(np.prod([len(values) for _, values in self.axes])) if self.axes else 1
        return n * (self.samples if self.random else 1)

    def cases(self) -> list[Case]:
        """Every case, in a stable order: the grid's product, for each random sample."""
        product = list(itertools.product(*[values for _, values in self.axes])) if self.axes else [()]
        draws = [self._draw(i) for i in range(self.samples)] if self.random else [{}]
        cases = []
        for draw in draws:
            for combo in product:
                values = {}
                for (keys, _), picked in zip(self.axes, combo):
                    values.update(zip(keys, picked))
                values.update(draw)
                cases.append(Case(len(cases), self.case_id(values), values))
        return cases

    def _draw(self, i: int) -> dict:
        rng = np.random.default_rng([self.seed, i])
        out = {}
        for key, (kind, args) in self.random.items():
            if kind == "uniform":
                out[key] = float(rng.uniform(args[0], args[1]))
            elif kind == "normal":
                out[key] = float(rng.normal(args[0], args[1]))
            else:
                out[key] = args[int(rng.integers(len(args)))]
        return out

    def case_id(self, values: dict) -> str:
        text = json.dumps({"scenario": self.scenario, "settings": self.settings,
                           "values": {k: values[k] for k in sorted(values)}}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def available() -> dict[str, Path]:
    """Shipped grids: name -> file."""
    return {p.stem: p for p in sorted(SHIPPED_GRIDS.glob("*.toml"))}


def load(name_or_path: str) -> Grid:
    """A shipped grid by name, or a grid TOML file by path (the rule of ``loading.shipped_or_file``)."""
    path = shipped_or_file(name_or_path, available(), "sweep grid", "a .toml file")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{path.name}: not valid TOML: {err}") from None
    return from_dict(data, path)


def _value(key: str, v):
    if isinstance(v, (bool, int, float, str)):
        return float(v) if isinstance(v, int) and not isinstance(v, bool) else v
    raise ScenarioError(f"grid value {v!r} of {key}: allowed numbers, true/false or text")


def from_dict(data: dict, path: Path | None = None) -> Grid:
    where = path.name if path else "grid"
    known = {"name", "description", "scenario", "simulation", "grid", "random"}
    unknown = set(data) - known
    if unknown:
        raise ScenarioError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}; allowed: {', '.join(sorted(known))}")
    if "scenario" not in data:
        raise ScenarioError(f"{where}: 'scenario' is required (a shipped scenario or a scenario file)")
    scenario = str(data["scenario"])
    if path is not None and Path(scenario).suffix in (".toml", ".ssp") and not Path(scenario).is_absolute():
        scenario = str((path.parent / scenario).resolve())
    settings = dict(data.get("simulation", {}))
    extra = set(settings) - {"step", "stop_time", "algorithm"}
    if extra:
        raise ScenarioError(f"{where} [simulation]: unknown key(s) {', '.join(sorted(extra))}; "
                            "allowed: step, stop_time, algorithm")
    grid = Grid(name=str(data.get("name", path.stem if path else "sweep")), scenario=scenario,
                description=" ".join(str(data.get("description", "")).split()), settings=settings,
                source=str(path or ""))
    for raw_key, values in (data.get("grid") or {}).items():
        keys = tuple(k.strip() for k in raw_key.split(","))
        if not isinstance(values, list) or not values:
            raise ScenarioError(f"{where} [grid] {raw_key}: give a non-empty list of values")
        rows = []
        for v in values:
            if len(keys) > 1:
                if not isinstance(v, list) or len(v) != len(keys):
                    raise ScenarioError(f"{where} [grid] {raw_key}: each value must be a list of {len(keys)}")
                rows.append(tuple(_value(k, x) for k, x in zip(keys, v)))
            else:
                rows.append((_value(keys[0], v),))
        grid.axes.append((keys, rows))
    random = dict(data.get("random") or {})
    if random:
        grid.samples = int(random.pop("samples", 0))
        grid.seed = int(random.pop("seed", 0))
        if grid.samples < 1:
            raise ScenarioError(f"{where} [random]: samples = {grid.samples}: allowed 1 or more")
        for key, dist in random.items():
            if not isinstance(dist, dict) or len(dist) != 1 or next(iter(dist)) not in DISTRIBUTIONS:
                raise ScenarioError(f"{where} [random] {key}: give one of " + ", ".join(
                    f"{{ {d} = [...] }}" for d in DISTRIBUTIONS))
            kind, args = next(iter(dist.items()))
            if kind in ("uniform", "normal") and (len(args) != 2 or not all(isinstance(a, (int, float)) for a in args)):
                raise ScenarioError(f"{where} [random] {key}: {kind} takes two numbers")
            if kind == "uniform" and args[1] <= args[0]:
                raise ScenarioError(f"{where} [random] {key}: uniform = {args}: the upper bound must be larger")
            if kind == "normal" and args[1] < 0:
                raise ScenarioError(f"{where} [random] {key}: normal = {args}: the deviation must be >= 0")
            if kind == "choice" and not args:
                raise ScenarioError(f"{where} [random] {key}: choice needs at least one value")
            grid.random[key] = (kind, [_value(key, a) for a in args])
    seen = [k for ks, _ in grid.axes for k in ks] + list(grid.random)
    repeated = {k for k in seen if seen.count(k) > 1}
    if repeated:
        raise ScenarioError(f"{where}: swept twice: {', '.join(sorted(repeated))}")
    for key in seen:
        if key not in VARIANT_KEYS and "." not in key:
            raise ScenarioError(f"{where}: {key!r} is neither one of {', '.join(VARIANT_KEYS)} nor "
                                "'component.parameter'")
    return grid
