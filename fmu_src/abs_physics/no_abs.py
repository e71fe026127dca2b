"""No ABS: the brake command is the driver's demand -- the baseline every ABS is judged against."""

from __future__ import annotations

from .controller import Controller


class NoABS(Controller):
    """Tb_cmd = Tb_driver, no slip target, never active."""

    MODEL = "NoABS"
    TAKES_RADIUS = False

    @classmethod
    def from_values(cls, values):
        return cls()

    def outputs(self, t, x, u, d=None):
        return {"Tb_cmd": u["Tb_driver"], "slip_ref": 0.0, "active": False}
