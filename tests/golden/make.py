"""Today's numbers, to hold the issue-10 migration to them.

    python tests/golden/make.py [--force]      writes tests/golden/metrics.json

numpy runs as in the tests, without its AVX-512 paths (tests/numpy_cpu.py says why).

Records every shipped scenario co-simulated as shipped (metrics exactly, a SHA-256 of every recorded
signal's float64 bytes and of the time grid, and 65 evenly spaced values of every signal), the demo's two comparisons (every row's metrics) and the
reference engine's metrics on the scenarios where it is cheap. Regenerate only on purpose (``--force``)
and say why in the commit: a numpy/scipy upgrade that moves last digits, or a change meant to move them.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests/, for numpy_cpu
import numpy_cpu  # noqa: E402,F401  (first: numpy without its CPU-dependent AVX-512 paths)

import hashlib  # noqa: E402
import json  # noqa: E402
import os  # noqa: E402
import platform  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402

from abs_cosim.system import scenario  # noqa: E402
from abs_cosim.analysis.compare import compare  # noqa: E402
from abs_cosim.apps.demo import RUNS  # noqa: E402
from abs_cosim import simulate  # noqa: E402

OUT = Path(__file__).with_name("metrics.json")
# The reference engine (Radau on the stiff LuGre models) takes 10-50 s on the distributed tire, the panic
# stops and simulink-absbrake (48 s); these three take 2-8 s each, so the golden test stays ~1.5 min.
REFERENCE = ("thesis-open-loop", "thesis-pi", "thesis-smc")
DEMO = tuple((name, v0) for name, v0, _ in RUNS)


def digest(values) -> str:
    """SHA-256 of the float64 bytes: equal digests mean equal to the last bit."""
    return hashlib.sha256(np.ascontiguousarray(values, dtype=np.float64).tobytes()).hexdigest()


#: values kept of each recorded signal, evenly spaced over the run (first and last included)
SAMPLES = 65


def samples(values) -> list[float]:
    """SAMPLES values of a signal at evenly spaced indices: what the test compares to 1e-9 relative."""
    v = np.asarray(values, dtype=np.float64)
    return [float(x) for x in v[np.linspace(0, len(v) - 1, SAMPLES).round().astype(int)]]


def cosim(name: str) -> dict:
    r = simulate(name)
    return {"metrics": r.metrics, "time": digest(r.time),
            "signals": {k: digest(v) for k, v in r.signals.items()},
            "samples": {k: samples(v) for k, v in r.signals.items()}}


def demo_rows(name: str, v0) -> dict:
    return {e.name: e.result.metrics for e in compare(name, v0=v0).entries}


def golden() -> dict:
    from numpy._core._multiarray_umath import __cpu_features__

    return {"environment": {"python": platform.python_version(), "numpy": np.__version__,
                            "scipy": scipy.__version__, "cpu": platform.processor() or platform.machine(),
                            "numpy_disabled": os.environ["NPY_DISABLE_CPU_FEATURES"],
                            "numpy_features": sorted(k for k, on in __cpu_features__.items() if on)},
            "cosim": {name: cosim(name) for name in scenario.available()},
            "reference": {name: simulate(name, engine="reference").metrics for name in REFERENCE},
            "demo": {name: demo_rows(name, v0) for name, v0 in DEMO}}


if __name__ == "__main__":
    if "--out" in sys.argv:  # a copy elsewhere, to compare with the file before replacing it
        OUT = Path(sys.argv[sys.argv.index("--out") + 1])
    elif OUT.exists() and "--force" not in sys.argv:
        sys.exit(f"{OUT} exists: regenerate only on purpose (--force), and say why in the commit")
    # allow_nan=False: a NaN metric would make the test's == fail; refuse to write one
    OUT.write_text(json.dumps(golden(), indent=1, sort_keys=True, allow_nan=False) + "\n")
    print(f"wrote {OUT}")
