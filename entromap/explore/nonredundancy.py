"""The non-redundancy coefficient of a candidate viewpoint (paper §V-C.3, eq. 29)."""
from __future__ import annotations

import numpy as np


def non_redundancy(mutual_information, xi_bits: float) -> np.ndarray:
    """λ(l) = exp(−I(C_i(Y_l); T_i) / ξ), eq. (29), in ]0, 1].

    Parameters
    ----------
    mutual_information : array
        I(C_i(Y_l); T_i) of each candidate, bits (eq. 9).
    xi_bits : float
        Scale factor ξ, bits.
    """
    return np.exp(-np.asarray(mutual_information, dtype=np.float64) / float(xi_bits))
