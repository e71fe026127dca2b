"""Run our systems in other importers, and compare them with our master.

* ``libcosim``  - the Open Simulation Platform's co-simulation library (PyPI ``libcosimpy``),
  from our SSP or built through its API; in a child process, because libcosim aborts the
  whole process on an error during initialisation;
* ``fmpy_ssp``  - FMPy's SSP simulator ``fmpy.ssp.simulate_ssp``;
* ``container`` - one FMU of the whole system, built by FMU Manipulation Toolbox, run by FMPy.

Each returns a :class:`~abs_cosim.system.results.Result` with the system's signal names, so the same
metrics apply; ``compare`` puts them side by side.
"""
