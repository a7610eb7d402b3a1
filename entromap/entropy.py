"""Discrete entropy of coverage pdfs (paper §III-A)."""
from __future__ import annotations

import numpy as np


def voxel_entropy(histogram: np.ndarray) -> np.ndarray:
    """H(C_l) = −Σ_i p(c_l = i) log2 p(c_l = i), eq. (10), in bits.

    The printed eq. (10) lost its minus sign; entropy is non-negative.

    Parameters
    ----------
    histogram : (..., b) array
        Relative-frequency histograms over the b coverage bins (each sums to 1).
    """
    p = np.asarray(histogram, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(p > 0, p * np.log2(p), 0.0)
    return -terms.sum(axis=-1)


def map_entropy(voxel_entropies: np.ndarray, n_unobserved: int = 0, bins: int = 128) -> float:
    """H(C) = Σ_l H(C_l), eq. (11): voxels are independent, so entropies add.

    ``n_unobserved`` voxels still at the uniform prior contribute log2(b) bits each.
    """
    return float(np.sum(voxel_entropies)) + n_unobserved * float(np.log2(bins))
