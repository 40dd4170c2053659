"""fdd: fault detection and diagnosis for mobile robots, on a simulated Stretch base."""

import os
import sys
import warnings
from importlib.metadata import version

# numpy picks its SIMD loops for the CPU when it is imported, and its AVX-512 loops (SVML's
# float64 exp, log, sin, cos, ...) need not round as its AVX2 ones do; a closed loop turns a
# last bit into another trajectory. Capped at AVX2 before numpy loads (unless the variable is
# set), so a seed gives the same run on any x86-64 machine with AVX2; fdd.portable keeps BLAS,
# whose kernel also follows the CPU, out of the simulation. numpy 2.4 names the groups X86_V4,
# AVX512_ICL, AVX512_SPR; older numpy the features; names a numpy does not know it ignores.
AVX512 = ("X86_V4 AVX512_ICL AVX512_SPR AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX "
          "AVX512_CLX AVX512_CNL")  # fmt: skip
if "numpy" in sys.modules:
    _core = getattr(sys.modules["numpy"], "_core", None)
    _on = getattr(getattr(_core, "_multiarray_umath", None), "__cpu_features__", {})
    if _on.get("X86_V4") or _on.get("AVX512F"):
        warnings.warn(
            "numpy was imported before fdd and runs its AVX-512 loops: runs simulated in this "
            "process may differ in the last bits from other machines'; import fdd first",
            stacklevel=2,
        )
os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", AVX512)

__version__ = version("fdd")
