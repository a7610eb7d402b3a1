"""Seeded missions give the same numbers on every x86-64 machine with the same package versions.

NumPy picks its kernels by the CPU: its AVX-512 ones (x86-64-v4 and later) round transcendental
functions differently from its AVX2 ones (x86-64-v3), which moves a seeded mission's map by a few
bits. entromap therefore keeps NumPy to the x86-64-v3 kernels, through NumPy's own switch
``NPY_DISABLE_CPU_FEATURES``, which NumPy reads once, when it is first imported. A value set by
the user is kept. A program that imports NumPy before entromap is too late to choose: it is warned,
and its missions record the kernels they ran on (:func:`numpy_kernels`).
"""
import os
import sys
import warnings

NUMPY_KERNELS_ABOVE_X86_64_V3 = "X86_V4 AVX512_ICL AVX512_SPR"


def cap_numpy_kernels() -> bool:
    """Keep NumPy to its x86-64-v3 kernels; False when NumPy was imported first (too late to choose)."""
    if "numpy" in sys.modules:
        return False
    os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", NUMPY_KERNELS_ABOVE_X86_64_V3)
    return True


def numpy_kernels() -> str:
    """The NumPy kernels above x86-64-v3 this process runs, space-separated ("" when none: the kernels
    every x86-64-v3 machine runs, or not an x86-64 machine)."""
    from numpy._core import _multiarray_umath as umath
    features = umath.__cpu_features__
    return " ".join(k for k in NUMPY_KERNELS_ABOVE_X86_64_V3.split() if features.get(k))


def warn_if_numpy_came_first() -> None:
    """Warn when NumPy, imported before entromap, runs kernels above x86-64-v3: this process's seeded
    missions then differ from the command line's and from those of other machines."""
    if cap_numpy_kernels():
        return
    above = numpy_kernels()
    if above:
        warnings.warn(f"NumPy was imported before entromap and runs its {above} kernels, so seeded missions "
                      "in this process will not match the command line's or other machines'. Import entromap "
                      f"(or labsim) before NumPy, or set NPY_DISABLE_CPU_FEATURES=\"{NUMPY_KERNELS_ABOVE_X86_64_V3}\".",
                      RuntimeWarning, stacklevel=3)


def numpy_kernel_env() -> dict[str, str]:
    """The kernel switch as an environment, for worker processes that start without this one's (a Ray
    cluster's): each imports NumPy before entromap, so only the environment can choose for it."""
    value = os.environ.get("NPY_DISABLE_CPU_FEATURES")
    return {} if value is None else {"NPY_DISABLE_CPU_FEATURES": value}
