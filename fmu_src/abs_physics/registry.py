"""THE one registration of a model: its physics class (``model.Model``) under its FMU model identifier.

Adding a model means: its physics module here in ``abs_physics`` (equations and the class),
its adapter folder ``fmu_src/<Model>/`` (``<Model>.py`` with the ports and ``PHYSICS``, and a
README.md with its equations), and one entry below. The reference engine, the presets a
scenario resolves, the mu-slip curves and the tests find the model here.
"""

from __future__ import annotations

from .actuator import BrakeActuator
from .bang_bang import BangBangABS
from .brake_coordinator import BrakeCoordinator
from .driver import Driver
from .lugre_2d import LuGre2DTire
from .lugre_distributed import LuGreDistributedTire
from .lugre_lumped import LuGreLumpedTire
from .lugre_observer import LuGreObserverEstimator
from .lugre_steady import LuGreSteadyTire
from .magic_formula import MagicFormulaTire
from .model import Model
from .no_abs import NoABS
from .pi_controller import PIController
from .quarter_car import QuarterCar
from .road import Road
from .rule_based import RuleBasedABS
from .sliding_mode import SlidingModeController
from .slip_rls import SlipRLSEstimator
from .steering_driver import SteeringDriver
from .slip_table import SlipTableTire
from .szostak import SzostakTire
from .two_axle_car import TwoAxleCar, TwoAxleCarLagged

MODELS: dict[str, type[Model]] = {m.MODEL: m for m in (
    Driver,
    SteeringDriver,
    Road,
    BrakeActuator,
    BrakeCoordinator,
    QuarterCar,
    TwoAxleCar,
    TwoAxleCarLagged,
    LuGreSteadyTire,
    LuGreDistributedTire,
    LuGreLumpedTire,
    LuGre2DTire,
    MagicFormulaTire,
    SlipTableTire,
    SzostakTire,
    PIController,
    SlidingModeController,
    RuleBasedABS,
    BangBangABS,
    NoABS,
    SlipRLSEstimator,
    LuGreObserverEstimator,
)}


def by_role(role: str) -> tuple[str, ...]:
    """The model identifiers of one role ("tire", "controller", ...), in registration order."""
    return tuple(name for name, m in MODELS.items() if m.ROLE == role)
