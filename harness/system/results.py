"""The result of a run: signals sampled at the communication points, and how it ended."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class Result:
    """Signals ``"component.variable" -> array`` on the time grid ``time``.

    stopped : the stop condition was met (else the run reached stop_time or failed)
    error   : None, or {"component", "function", "status", "time", "message"} of a failed run
    """

    scenario: str
    engine: str
    time: np.ndarray
    signals: dict
    step: float
    stop_condition: str | None = None
    stopped: bool = False
    error: dict | None = None
    metrics: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)
    files: dict = field(default_factory=dict)  # what `abs-cosim run` wrote: {"results", "metrics", "figures"}

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(f"no signal {name!r}; recorded: {', '.join(self.signals)}") from None

    def __contains__(self, name: str) -> bool:
        return name in self.signals

    def at(self, name: str, t: float) -> float:
        """A signal linearly interpolated at time t."""
        return float(np.interp(t, self.time, self[name]))

    def write_csv(self, path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        names = list(self.signals)
        with path.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["time"] + names)
            columns = [self.time] + [self.signals[n] for n in names]
            for row in zip(*columns):
                w.writerow([f"{x:.10g}" if isinstance(x, (float, np.floating)) else x for x in row])
        return path

    def summary(self) -> dict:
        """What metrics.json holds: the metrics, how the run ended, and what it was."""
        out = dict(self.metrics)
        out["scenario"] = self.scenario
        out["engine"] = self.engine
        out["step_s"] = self.step
        out["stopped_by_condition"] = self.stopped
        if self.stop_condition:
            out["stop_condition"] = self.stop_condition
        if self.error:
            out["error"] = self.error
        out.update({k: v for k, v in self.info.items() if k not in out})
        return out

    def write_metrics(self, path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(plain(self.summary()), indent=2) + "\n")
        return path

    def write(self, directory) -> dict:
        """results.csv and metrics.json into ``directory``; returns their paths."""
        directory = Path(directory)
        return {"results": self.write_csv(directory / "results.csv"),
                "metrics": self.write_metrics(directory / "metrics.json")}


def read_csv(path) -> tuple[np.ndarray, dict]:
    """(time, signals) from a results.csv."""
    with Path(path).open() as f:
        rows = list(csv.reader(f))
    names = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]]) if len(rows) > 1 else np.zeros((0, len(names)))
    return data[:, 0], {n: data[:, i] for i, n in enumerate(names) if i}


def plain(value):
    """A value as JSON can hold it: numpy scalars as Python numbers, inf and nan as None."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value
