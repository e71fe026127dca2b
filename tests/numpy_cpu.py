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
import sys

DISABLED = "X86_V4 AVX512_ICL AVX512_SPR AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL"

if "numpy" in sys.modules and os.environ.get("NPY_DISABLE_CPU_FEATURES") != DISABLED:
    raise RuntimeError("numpy was imported before tests/numpy_cpu.py could pin its CPU paths")
os.environ["NPY_DISABLE_CPU_FEATURES"] = DISABLED
