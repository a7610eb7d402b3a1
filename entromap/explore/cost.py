"""The cost factor of a candidate viewpoint (paper §V-C.6, eq. 32)."""
from __future__ import annotations

import numpy as np


def cost_factor(distance, r: float) -> np.ndarray:
    """ϑ(x, l) = ‖u(x, l)‖ / r, eq. (32): travel to the candidate relative to the range (in [0, 1] on N_Γ)."""
    return np.asarray(distance, dtype=np.float64) / float(r)
