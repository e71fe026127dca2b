"""Start-up (issue 12, item 5): ``import abs_cosim`` and ``abs-cosim run --no-plots`` import no heavy package
they do not use; every public name of the package still resolves. (The times are benchmarks/startup.py's.)

Each import check runs in a new interpreter: this test process has imported everything already.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

import abs_cosim

#: the names ``from abs_cosim import ...`` gave before they were imported lazily, and where each lives
PUBLIC = {
    "CoSimulation": "abs_cosim.engines.master",
    "ENGINES": "abs_cosim.engines.simulation",
    "Reference": "abs_cosim.engines.reference",
    "Result": "abs_cosim.system.results",
    "SimulationError": "abs_cosim.engines.master",
    "System": "abs_cosim.system.assembly",
    "simulate": "abs_cosim.engines.simulation",
    "__version__": "abs_cosim._version",
}
#: never needed by a run without figures: plotting (matplotlib and what it pulls in), the reference solver
#: and the fits (scipy.integrate, scipy.optimize), sweeps (dask, distributed, pandas, pyarrow), the FMUs'
#: documentation (markdown) and templates (jinja2)
NOT_FOR_A_RUN = ("matplotlib", "PIL", "scipy.integrate", "scipy.optimize", "pandas", "pyarrow", "dask",
                 "distributed", "jinja2", "markdown")
#: the package alone needs none of these, nor numpy, FMPy or any of scipy
NOT_FOR_IMPORT = NOT_FOR_A_RUN + ("scipy", "numpy", "fmpy", "pythonfmu", "lxml")


def modules_after(code: str) -> set[str]:
    """The names in sys.modules after ``code`` ran in a new interpreter (this one's environment)."""
    script = textwrap.dedent(code) + "\nimport json, sys\nprint('\\nMODULES ' + json.dumps(sorted(sys.modules)))\n"
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return set(json.loads(proc.stdout.rpartition("\nMODULES ")[2]))


def loaded(modules: set[str], names) -> list[str]:
    return [n for n in names if n in modules]


def test_import_abs_cosim_imports_nothing_heavy():
    modules = modules_after("import abs_cosim")
    assert loaded(modules, NOT_FOR_IMPORT) == []
    assert "abs_physics" in modules  # pinned at import, from the installed copy (abs_cosim.__init__)


@pytest.mark.parametrize("scenario", ["thesis-open-loop", "panic-dry"])
def test_run_without_plots_imports_no_plotting_and_no_reference_solver(built_fmus, tmp_path, scenario):
    out = tmp_path / scenario
    modules = modules_after(f"""
        from abs_cosim.apps.cli import main
        assert main(["run", {scenario!r}, "--stop-time", "0.05", "--no-plots", "--out", {str(out)!r}]) == 0
    """)
    assert (out / "results.csv").is_file() and not list(out.glob("*.png"))
    assert "abs_cosim.engines.master" in modules  # it did run our master
    assert loaded(modules, NOT_FOR_A_RUN) == []


def test_run_with_plots_still_draws(built_fmus, tmp_path):
    """The lazy import of the plots is taken when there are figures to draw."""
    out = tmp_path / "plots"
    modules = modules_after(f"""
        from abs_cosim.apps.cli import main
        assert main(["run", "thesis-open-loop", "--stop-time", "0.05", "--out", {str(out)!r}]) == 0
    """)
    assert "matplotlib" in modules and list(out.glob("*.png"))


@pytest.mark.parametrize("name", sorted(PUBLIC))
def test_every_public_name_resolves_to_its_object(name):
    namespace = {}
    exec(f"from abs_cosim import {name}", namespace)
    assert namespace[name] is getattr(sys.modules[PUBLIC[name]], name) is getattr(abs_cosim, name)


def test_public_names_are_all_of_them_and_listed():
    assert set(abs_cosim.__all__) == set(PUBLIC)
    assert set(PUBLIC) <= set(dir(abs_cosim))
    namespace = {}
    exec("from abs_cosim import *", namespace)
    assert set(PUBLIC) <= set(namespace)


def test_every_public_name_resolves_in_a_new_process():
    """Each name on its own, first thing in a fresh interpreter (no other import has loaded its module)."""
    for name in PUBLIC:
        modules_after(f"from abs_cosim import {name}; assert {name} is not None")


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="module 'abs_cosim' has no attribute 'Simulate'"):
        abs_cosim.Simulate  # noqa: B018
    assert not hasattr(abs_cosim, "no_such_name")
    with pytest.raises(ImportError):
        exec("from abs_cosim import no_such_name", {})
