"""Imported first by conftest.py and golden/make.py, before anything imports numpy.

numpy picks a transcendental function's implementation by CPU at run time: on an AVX-512 machine exp,
power, expm1, ... come from its AVX-512 (SVML) loops, elsewhere from libm, and the last bits differ. A
switching ABS controller turns one last bit into a 1e-9 difference of a stop, so golden numbers would be
those of one kind of CPU (commit 366afb9's golden file, recorded on one machine, fails on an AVX2-only
AMD EPYC with the same numpy 2.4.6). Without its AVX-512 paths numpy gives the same numbers on every
x86-64 machine CI may get; the children and FMUs a test starts inherit the setting. numpy ignores names
it does not know (older numpy spells the AVX-512 groups AVX512F ... AVX512_SKX).
"""

import os
import platform
import sys

DISABLED = "X86_V4 AVX512_ICL AVX512_SPR AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL"

if "numpy" in sys.modules and os.environ.get("NPY_DISABLE_CPU_FEATURES") != DISABLED:
    raise RuntimeError("numpy was imported before tests/numpy_cpu.py could pin its CPU paths")
os.environ["NPY_DISABLE_CPU_FEATURES"] = DISABLED
# The same for numpy's BLAS (OpenBLAS), which picks its kernels by CPU too (np.convolve runs on its dot): the
# Haswell (AVX2) kernels on an x86-64 machine that has AVX2, in this process and every child and FMU host it
# starts (abs_cosim.conformance.c_host passes it on)


def _has_avx2() -> bool:
    try:
        with open("/proc/cpuinfo") as info:
            return any(line.startswith("flags") and " avx2" in line for line in info)
    except OSError:
        return False


if platform.machine() in ("x86_64", "AMD64") and _has_avx2():
    os.environ.setdefault("OPENBLAS_CORETYPE", "Haswell")
