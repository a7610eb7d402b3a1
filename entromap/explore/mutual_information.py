"""The team's visible map and the mutual information between visible maps (eqs. 9, 18-20).

Voxel coverages are independent random variables (§III), so joint entropies are
sums of voxel entropies (eq. 7) and the mutual information of two visible maps
is the entropy of their overlap (eq. 9). Functions take dense arrays over one
index box: voxel entropies in bits and boolean membership masks.

Selection uses :func:`team_visible_voxels` (W_i). It evaluates eq. (9) for many
candidates at once as cone sums of :attr:`SelectionContext.team_weights`, and
never needs H(T_i) or H(T); :func:`team_entropy`, :func:`mutual_information`
and :func:`team_joint_entropy` are the equations written out directly, the
reference implementations the tests hold the compiled sums to.
"""
from __future__ import annotations

import numpy as np


def team_visible_voxels(masks, shape=None) -> np.ndarray:
    """W_i = ∪_{j ∈ F\\i} Z_j, eq. (18): the voxels the other robots can see.

    Parameters
    ----------
    masks : iterable of bool arrays
        Each teammate's Z_j over the same box, taken one at a time (a whole map's are large).
    shape : tuple, optional
        Shape of the box, needed when there are no teammates (W_i is then empty).
    """
    union = None
    for m in masks:
        m = np.asarray(m, dtype=bool)
        if union is None:
            union = m.copy()
        elif m.shape != union.shape:
            raise ValueError(f"masks must share one shape, got {union.shape} and {m.shape}")
        else:
            union |= m
    if union is None:
        if shape is None:
            raise ValueError("shape is needed to build W_i without teammates")
        return np.zeros(shape, dtype=bool)
    return union


def team_entropy(entropy, team_visible) -> float:
    """H(T_i) = Σ_{l ∈ W_i} H(C_l), eq. (19), in bits (reference implementation: selection never needs it)."""
    entropy, team_visible = _same_shape(entropy, team_visible)
    return float(entropy[team_visible].sum())


def mutual_information(entropy, visible, team_visible) -> float:
    """I(C_i; T_i), eq. (9): Σ_{l ∈ Z_i ∩ W_i} H(C_l) if the maps overlap, else 0 (bits).

    The reference implementation for one view; selection gets the same sums for every candidate
    from :meth:`entromap.explore.SelectionContext.cone_sums` over ``team_weights``.

    Parameters
    ----------
    entropy : array
        Voxel entropies, bits.
    visible : bool array
        The robot's visible voxels Z_i.
    team_visible : bool array
        The teammates' visible voxels W_i.
    """
    entropy, visible = _same_shape(entropy, visible)
    _, team_visible = _same_shape(entropy, team_visible)
    overlap = visible & team_visible
    return float(entropy[overlap].sum()) if overlap.any() else 0.0


def team_joint_entropy(visible_entropy: float, team_entropy: float, mutual_information: float) -> float:
    """H(T) = H(C_i) + H(T_i) − I(C_i; T_i), eq. (20): the uncertainty the team's views cover, bits.

    A reference implementation: eq. (33) weighs I(C_i; T_i) through λ (eq. 29) and never needs H(T).
    """
    return float(visible_entropy) + float(team_entropy) - float(mutual_information)


def _same_shape(entropy, mask):
    entropy = np.asarray(entropy, dtype=np.float64)
    mask = np.asarray(mask, dtype=bool)
    if entropy.shape != mask.shape:
        raise ValueError(f"entropy {entropy.shape} and mask {mask.shape} must have the same shape")
    return entropy, mask
