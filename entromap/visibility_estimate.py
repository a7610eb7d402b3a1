"""The visibility parameters (r̂, α̂) measured from a batch, eq. (14) (paper §V-A).

Sensor-independent: any range sensor's batch of end points gives them, so the
survey controller needs neither the stereo pipeline nor its libraries. The
region they parameterise is :func:`entromap.explore.visibility.in_visibility_region`.
"""
from __future__ import annotations

import numpy as np

from entromap.geometry import as_point, as_points


def measured_visibility(points, origin, heading) -> tuple[float, float]:
    """Visibility parameters (r̂, α̂) estimated from the latest batch, eq. (14).

    r̂ is the mean length of the measurement vectors v_k,i = y_i − x and α̂ the
    largest angle between any of them and the heading p̂.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        End points of the batch's measurements (world frame), N >= 1.
    origin : array_like, shape (3,)
        Sensor position x from which the batch was taken.
    heading : array_like, shape (3,)
        Sensor heading p̂ (normalised here).

    Returns
    -------
    r_hat : float
        Mean range, in metres.
    alpha_hat : float
        Largest angle to the heading, in radians, in [0, π].
    """
    pts = as_points(points, "points")
    x = as_point(origin, "origin")
    p = as_point(heading, "heading")
    if len(pts) == 0:
        raise ValueError("points must hold at least one measurement")
    norm_p = np.linalg.norm(p)
    if norm_p == 0:
        raise ValueError("heading must be a non-zero vector")
    v = pts - x
    r = np.linalg.norm(v, axis=1)
    if np.any(r == 0):
        raise ValueError(f"points has {int((r == 0).sum())} point(s) at the origin, whose direction is undefined")
    cos = np.clip(v @ (p / norm_p) / r, -1.0, 1.0)
    return float(r.mean()), float(np.arccos(cos.min()))
