"""fdd: fault detection and diagnosis for mobile robots, on a simulated Stretch base."""

import os
from importlib.metadata import version

# numpy picks its SIMD loops for the CPU when it is imported, and its AVX-512 loops (SVML's
# float64 exp, log, sin, cos, ...) need not round as its AVX2 ones do; a closed loop turns a
# last bit into another trajectory. Capped at AVX2 before numpy loads (unless the variable is
# set), so a seed gives the same run on any x86-64 machine with AVX2; fdd.portable keeps BLAS,
# whose kernel also follows the CPU, out of the simulation.
os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", "X86_V4 AVX512_ICL AVX512_SPR")

__version__ = version("fdd")
