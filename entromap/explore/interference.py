"""Non-interference: occlusion of a candidate's view by teammates (paper §V-C.5, eq. 31)."""
from __future__ import annotations

import numpy as np


def non_interference(gaze, centres, teammate_centres, in_view, r: float) -> np.ndarray:
    """η(l), eq. (31): min over teammates j in view of ‖p̂(l) × u(Y_l, Y_s_j)‖ / r, else 1.

    Teammate j is in view when Z_i(Y_l) ∩ O_j(Y_s_j) ≠ ∅. The ratio is the
    distance of j's centre of mass from the line of sight, relative to the
    range; it is clipped to [0, 1] (a body can reach into the view from
    farther than r).

    Parameters
    ----------
    gaze : (N, 3) array
        Gaze p̂(l) of each candidate (eq. 28).
    centres : (N, 3) array
        Centre of mass of the robot at each candidate Y_l, m.
    teammate_centres : (J, 3) array
        Centres of mass of the teammates at their selected poses, m.
    in_view : (N,) int64 array
        Bit j set when teammate j's body meets the candidate's visible voxels.
    r : float
        The robot's range, m.

    Returns
    -------
    (N,) float64 in [0, 1]
    """
    gaze = np.asarray(gaze, dtype=np.float64).reshape(-1, 3)
    centres = np.asarray(centres, dtype=np.float64).reshape(-1, 3)
    mates = np.asarray(teammate_centres, dtype=np.float64).reshape(-1, 3)
    in_view = np.asarray(in_view, dtype=np.int64).reshape(-1)
    eta = np.ones(len(gaze))
    if len(mates) == 0:
        return eta
    u = mates[None, :, :] - centres[:, None, :]                           # (N, J, 3)
    dist = np.linalg.norm(np.cross(gaze[:, None, :], u), axis=2) / r
    seen = (in_view[:, None] >> np.arange(len(mates))[None, :]) & 1 == 1
    eta = np.where(seen, dist, np.inf).min(axis=1, initial=np.inf)
    return np.clip(np.where(np.isinf(eta), 1.0, eta), 0.0, 1.0)
