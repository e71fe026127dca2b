"""FaultyDriver: a test FMU on abs_fmu's base class whose demand fails at a set time.

It stands for any FMU that meets an error mid-run (a sensor fault, a value out of its range):
from t >= fail_at its doStep reports fmi2Error with a message, which the master must pass on,
keeping what it computed before.
"""

from types import SimpleNamespace

from abs_fmu.slave import AbsSlave, Var
from abs_physics.errors import ParameterError, require_range


class FaultyDriver(AbsSlave):
    description = "Test FMU: a constant brake demand that fails at fail_at"
    VARIABLES = (
        Var("Tb_driver", "output", unit="N.m", depends=(), description="brake torque demand"),
        Var("level", "parameter", start=1000.0, unit="N.m", description="constant demand"),
        Var("fail_at", "parameter", start=0.5, unit="s", lo=0.0, hi=1e4,
            description="doStep fails from this time on"),
    )

    def build_model(self, values):
        return SimpleNamespace(level=require_range("level", values["level"], 0.0, None),
                               fail_at=float(values["fail_at"]))

    def output_value(self, model, name):
        return model.level

    def advance(self, model, t, h):
        if t + h > model.fail_at + 1e-12:
            raise ParameterError("time", t + h, f"[0, {model.fail_at:g}] s", "simulated sensor fault")
