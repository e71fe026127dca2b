"""Pure physics of abs-cosim: plain functions, no FMI.

A law on one value (an FMU's step, a controller's sample) is plain ``math`` on Python floats; numpy
only where arrays are real: the distributed tire's bristle field, the steady curves on grids of slip
and speed (the ``*_array`` twins, ``braking_mu``, ``peak``), which import it when called. So every
FMU but the distributed tire imports no numpy.

Every equation of the models is written once here. Each model is one object (``model.Model``),
defined beside its equations and registered in ``registry.MODELS``: its FMU adapter in
``fmu_src/<Model>/`` and the master's monolithic reference engine use that same object.

- ``model``, ``registry``  the model object's interface; the one registration of every model
- ``driver``, ``road``      the brake demand T_driver(t); the road factor theta(x)
- ``actuator``              the brake actuator: lag, rate limits, valves (thesis section 2.3)
- ``quarter_car``           the quarter-car vehicle, wheel and body (eq. 4.1, 4.2, 4.8 / 5.1)
- ``tire``                  what every tire shares: F_x = mu F_z, slip, the geometry checks
- ``lugre``                 shared LuGre parameters and the Stribeck curve g(v_r)
- ``lugre_lumped``          lumped bristle model (eq. 3.2.1 / 5.1)
- ``lugre_distributed``     bristle field along the patch (eq. 3.2.2-3.2.4, 3.4.1-3.4.3)
- ``lugre_steady``          its steady state mu(slip) (eq. 3.4.11, Appendix C/D)
- ``magic_formula``         Appendix B brake force (Table B.2, B.5)
- ``slip_table``            mu(slip) from a measured table
- ``controller``            what every ABS controller shares, and how a comparison wires one in
- ``pi_controller``, ``sliding_mode``, ``rule_based``, ``bang_bang``, ``no_abs``  the controllers
- ``modulation``            "the ABS can only take torque away": the cap by the driver's demand
- ``peak``                  lambda*(v), mu_peak on [0, slip_max]
- ``slip``                  relative velocity and slip definitions
- ``tables``                breakpoint tables given as text, and their evaluation
- ``presets``               named parameter sets with their sources
- ``errors``                range checks raising ParameterError
"""

from .errors import ParameterError

__all__ = ["ParameterError"]
