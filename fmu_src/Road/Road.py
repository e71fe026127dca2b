"""Road: the road factor theta along the path (constant, named surfaces or a table) as an FMI 2.0 slave.

Thin adapter: ports and parameters here, the physics is ``abs_physics.road.Road``.
"""

from pythonfmu import DefaultExperiment

from abs_fmu.model_slave import ModelSlave
from abs_fmu.slave import Var
from abs_physics import road


class Road(ModelSlave):
    """Road factor theta(x): 1 nominal, larger is slipperier (steady friction ~ 1/theta)."""

    PHYSICS = road.Road
    description = "Road surface: road factor theta as a function of position (constant, preset or table)"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-2)
    EXAMPLE_INPUTS = {"x": 30.0}  # driving at 30 m/s
    # the page's plot: dry asphalt, then ice from 15 m on (the default road is one constant theta)
    EXAMPLE_PARAMETERS = {"table": "0 1; 15 8"}
    VARIABLES = (
        Var("x", "input", lo=-1e7, hi=1e7, start=0.0, unit="m", description="position along the road"),
        Var("theta", "output", unit="1", depends=("x",), description="road factor at x"),
        Var("preset", "parameter", type="String", start=road.Road.DEFAULT_PRESET,
            description="surface: " + ", ".join(f"{k} (theta {v[0]:g}, peak mu ~{v[1]:g})"
                                                 for k, v in road.SURFACES.items())),
        Var("theta_constant", "parameter", start=1.0, unit="1",
            description="theta everywhere, when no table is given"),
        Var("table", "parameter", type="String", start="",
            description="position -> theta table 'x0 theta0; x1 theta1; ...' [m, 1]; empty: constant"),
        Var("interpolation", "parameter", type="Integer", choices=(0, 1), start=0,
            description="between table rows: 0 hold the previous value (steps), 1 linear"),
    )
