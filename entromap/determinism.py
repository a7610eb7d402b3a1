"""Seeded missions give the same numbers on every x86-64 machine with the same package versions.

NumPy picks its kernels by the CPU: its AVX-512 ones (x86-64-v4 and later) round transcendental
functions differently from its AVX2 ones (x86-64-v3), which moves a seeded mission's map by a few
bits. entromap therefore keeps NumPy to the x86-64-v3 kernels, through NumPy's own switch
``NPY_DISABLE_CPU_FEATURES``, which NumPy reads once, when it is first imported. A value set by
the user is kept.
"""
import os
import sys

NUMPY_KERNELS_ABOVE_X86_64_V3 = "X86_V4 AVX512_ICL AVX512_SPR"


def cap_numpy_kernels() -> bool:
    """Keep NumPy to its x86-64-v3 kernels; False when NumPy was imported first (too late to choose)."""
    if "numpy" in sys.modules:
        return False
    os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", NUMPY_KERNELS_ABOVE_X86_64_V3)
    return True


def numpy_kernel_env() -> dict[str, str]:
    """The kernel switch as an environment, for worker processes that start without this one's (a Ray
    cluster's): each imports NumPy before entromap, so only the environment can choose for it."""
    value = os.environ.get("NPY_DISABLE_CPU_FEATURES")
    return {} if value is None else {"NPY_DISABLE_CPU_FEATURES": value}
