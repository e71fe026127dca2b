"""Many instances of one FMU in one process: the host must survive them (pythonfmu runs the model file
again at every instantiation; see abs_fmu.slave.AbsSlave.__init_subclass__ for why that once crashed
adapters with no methods of their own)."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from conftest import ALL_MODELS

INSTANCES = 40

SCRIPT = textwrap.dedent("""
    import gc, sys
    from abs_cosim.fmi.fmu import Fmu
    with Fmu(sys.argv[1]) as fmu:
        first = None
        for i in range(int(sys.argv[2])):
            inst = fmu.instantiate(f"i{i}")
            inst.setup(0.0)
            inst.enter_initialization()
            inst.exit_initialization()
            inst.step(0.0, 1e-3)
            values = inst.get(*[v for v, var in fmu.variables.items() if var.causality == "output"])
            first = values if first is None else first
            assert values == first, (i, values, first)  # a fresh instance: the same outputs every time
            inst.terminate()
            inst.free()
            gc.collect()
    print("survived", sys.argv[2])
""")


@pytest.mark.parametrize("model", ALL_MODELS)
def test_forty_instances_one_after_another(model, built_fmus):
    run = subprocess.run([sys.executable, "-c", SCRIPT, str(built_fmus[model]), str(INSTANCES)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.strip() == f"survived {INSTANCES}"
