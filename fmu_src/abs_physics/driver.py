"""Driver: the brake torque demand T_driver(t), as a piecewise-linear table.

Every profile is turned into breakpoints (time, torque), evaluated by
``tables.evaluate`` (linear, right-continuous at jumps). The breakpoints are
also the instants where the demand is not smooth, which the reference solver
uses to restart its integration.

* step  : ``initial`` until ``t_start``, then a linear rise over ``rise_time`` to ``level``
* ramp  : ``initial`` until ``t_start``, then ``rate`` N m/s up to ``level``
* fig4.2: the sequence of Fig. 4.2 / 5.1 (section 4.3): 200 N m, a 0.1 s ramp to 2000 N m held
  0.5 s, released to 0 in 0.1 s for 0.5 s, then 1000 N m. The text gives two timings
  (erratum 15): ramps starting at 0.5/1.1/1.7 s (``fig42_timing = 1``, its first paragraph)
  or at 0.6/1.2/1.8 s (``fig42_timing = 2``, the next one).
* table : a table "t0 T0; t1 T1; ..." of the user's.
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import ParameterError, require_choice, require_range
from .model import Model
from .tables import evaluate, parse_table

PROFILES = ("step", "ramp", "fig4.2", "table")


Breakpoints = tuple[tuple[float, ...], tuple[float, ...]]


def fig42_breakpoints(timing: int = 1) -> Breakpoints:
    """Fig. 4.2's sequence; ``timing`` 1 or 2 picks the ramp start times 0.5/1.1/1.7 or 0.6/1.2/1.8 s."""
    require_choice("fig42_timing", timing, (1, 2))
    a, b, c = (0.5, 1.1, 1.7) if timing == 1 else (0.6, 1.2, 1.8)
    times = [0.0, a, a + 0.1, b, b + 0.1, c, c + 0.1]
    values = [200.0, 200.0, 2000.0, 2000.0, 0.0, 0.0, 1000.0]
    return tuple(times), tuple(values)


def breakpoints(profile: str, *, t_start=0.0, level=0.0, rise_time=0.0, rate=0.0, initial=0.0,
                fig42_timing=1, table="") -> Breakpoints:
    """The demand profile as breakpoints (times [s], torques [N m]); ParameterError if ill-defined."""
    require_choice("profile", profile, PROFILES)
    if profile == "fig4.2":
        return fig42_breakpoints(fig42_timing)
    if profile == "table":
        times, values = parse_table("table", table)
        for value in values:
            require_range("table torque", value, 0.0, None)
        return times, values
    require_range("t_start", t_start, 0.0, None)
    require_range("level", level, 0.0, None)
    require_range("initial", initial, 0.0, None)
    if profile == "step":
        require_range("rise_time", rise_time, 0.0, None)
        return _floats(0.0, t_start, t_start + rise_time), _floats(initial, initial, level)
    require_range("rate", rate, 0.0, None, lo_open=True)
    if level < initial:
        raise ParameterError("level", level, f"[initial, inf) = [{initial:g}, inf)", "a ramp rises")
    return _floats(0.0, t_start, t_start + (level - initial) / rate), _floats(initial, initial, level)


def _floats(*values) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


#: the parameters a profile reads besides ``profile`` (the FMU's, in ``breakpoints``' keywords)
PROFILE_PARAMETERS = ("t_start", "level", "rise_time", "rate", "initial", "fig42_timing", "table")


@dataclass(frozen=True)
class Driver(Model):
    """The demand T_driver(t): no state, one output, breakpoints where it is not smooth."""

    MODEL = "Driver"
    ROLE = "driver"
    times: tuple[float, ...]
    torques: tuple[float, ...]

    @classmethod
    def from_values(cls, values):
        return cls(*breakpoints(values["profile"], **{k: values[k] for k in PROFILE_PARAMETERS}))

    def outputs(self, t, x, u, d=None):
        return {"Tb_driver": evaluate(t, self.times, self.torques)}

    def breakpoints(self):
        return list(self.times)
