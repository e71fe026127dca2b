"""Modulating use: an ABS between the driver's pedal and the brake can only take torque away.

A real ABS modulates the pressure the driver builds in the master cylinder: whatever it commands,
the wheel gets at most the driver's demand,

    T <= max(T_driver, 0)

The controllers (PI, sliding mode, bang-bang) cap their command with it and the actuator its
torque and pressure. The floor at 0 keeps a negative demand from becoming a negative torque where
no port check stands in between; the FMUs refuse T_driver < 0 anyway, so for them it is min(T, T_driver).
"""

from __future__ import annotations


def driver_limit(Tb_driver: float) -> float:
    """The largest torque a modulating ABS lets through: the driver's demand, never below 0 [N m]."""
    return max(Tb_driver, 0.0)


def cap_by_driver(torque: float, Tb_driver: float) -> float:
    """``torque`` capped by the driver's demand (the ABS can only reduce it)."""
    return min(torque, driver_limit(Tb_driver))
