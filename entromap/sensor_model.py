"""The range sensor's measurement model and the Bayesian update of coverage pdfs.

A measurement is a ray from the sensor origin to an end point. What a ray says
of a voxel falls in one of two classes:

* **hit** — the end voxel. A ray stops in a voxel with probability growing with
  the share of it that is covered; stereo mismatches also produce returns from
  empty space, so ``L_hit(c) = p_false_alarm + (1 − p_false_alarm)·c``.
* **free** — a voxel the ray crossed before the end. A ray crosses a voxel
  unblocked with probability ``1 − c``, except that the sensor occasionally
  looks through covered space (range noise placing the end point behind a
  surface): ``L_free(c) = 1 − (1 − p_pass_covered)·c``.

How many observations one scan makes of a voxel is the ``evidence`` mode:

* ``"per-ray"`` (the default) — every ray that crosses a voxel is one free
  observation and every ray that ends in it one hit (the counting, or
  reflection, model: the share of entering rays that stop estimates the
  covered share), at most ``max_rays_per_voxel`` of each class per scan;
* ``"per-scan"`` — one observation per voxel per scan, hit winning where both
  occur (OctoMap's rule for occupancy).

Range noise of standard deviation σ makes the voxels just in front of the end
point ambiguous, so free evidence is withheld within ``free_margin_sigmas·σ``
of it. Because the likelihood depends on a measurement only through its class,
the per-voxel counts ``(n_hit, n_free)`` are sufficient statistics in either
mode: with a uniform prior, ``p(c | M_k) ∝ L_hit(c)^n_hit · L_free(c)^n_free``,
evaluated at the centres of the b coverage bins. Entropy and E[C] of every
count pair below the clamp come from cached tables and equal those of the
explicit histogram. Counts are clamped like OctoMap's probabilities: when one
would exceed ``count_cap`` both are halved, keeping the ratio (the pdf's
location) and bounding the confidence.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np

from entromap.cache import cached_arrays
from entromap.determinism import numpy_kernels
from entromap.validate import integer, non_negative, number, one_of

FREE = 1     # measurement class codes of SensorModel.likelihood
HIT = 2
EVIDENCE_MODES = ("per-ray", "per-scan")
PRIOR_COVERAGE = 0.5
"""E[C] of the uniform prior: an unobserved voxel's expected coverage."""
PER_SCAN_COVERED_ABOVE = 0.5
"""Per-scan evidence: E[C] above which a voxel with a return is believed covered."""
PER_RAY_COVERED_ABOVE = 0.25
"""Per-ray evidence: E[C] above which a voxel with a return is believed covered."""
COUNT_DTYPE = np.uint16
"""Storage of a map's counts: :attr:`SensorModel.count_cap` may reach its largest value."""
TABLES_VERSION = 1
"""Of :func:`built_tables`' arithmetic: a change to it must bump this, or cached tables would be read."""
MAX_COUNT_CAP = 4095
"""Largest :attr:`SensorModel.count_cap`: its entropy tables hold (cap + 1)² entries each (134 MB at this cap)."""


@dataclass(frozen=True)
class SensorModel:
    """Named parameters of the measurement model (probabilities are unitless)."""

    p_false_alarm: float = 0.05
    """Probability that a ray returns from a voxel with no coverage (mismatch)."""
    p_pass_covered: float = 0.05
    """Probability that a ray crosses a fully covered voxel unblocked."""
    range_sigma_m: float = 0.0
    """Standard deviation of the range noise at the end point, in metres."""
    free_margin_sigmas: float = 2.0
    """Free evidence is withheld within this many σ in front of the end point."""
    count_cap: int = 1023
    """Largest stored count per class; beyond it both counts halve.

    The paper's pdfs sharpen without bound. The cap bounds them, as OctoMap's clamping does, so that
    a map's beliefs stay revisable and its tables small (1 024² entries, built in about a second the first
    time a machine needs them, then read back: :mod:`entromap.cache`).
    At 255 (one byte) the lab's surfaces kept a third of the start entropy however long the robots
    looked: a voxel of the default mission's walls is observed about 4 times a scan, so it met the cap
    after some 60 scans and halved (``benchmarks/bench_evidence.py``)."""
    evidence: str = "per-ray"
    """``"per-ray"``: each ray is an observation of every voxel it meets; ``"per-scan"``: each
    voxel is observed once per scan, hit winning (see the module docstring).

    Per-ray is the default because its maps are the more accurate in coverage, the map's own
    quantity (``benchmarks/bench_evidence.py``): per-scan's hit-wins rule rates every voxel a ray
    ends in as if each scan found it covered."""
    max_rays_per_voxel: int = 4
    """Per-ray mode: most observations of each class one scan adds to one voxel.

    Rays of one scan through one voxel share the pose, the surface patch and (for
    stereo) the matching window, so they are independent only as far as they sample
    distinct parts of the voxel. The Scout's camera has 160 px over a 60° field,
    0.375° a pixel; rays are cast every 4th pixel (``raycast_stride``), and SGBM's
    5-px block correlates stereo depths over about as much, so independent rays are
    δ ≈ 1.5° = 0.026 rad apart. A voxel of ε = 0.1 m at distance d is crossed by about
    (ε / (d·δ))² of them: 15 at 1 m, 3.6 at the 2 m range r of a view (eq. 12). The
    default, 4, is the number at r: every voxel a view counts on gets the same weight
    from one scan, and closer voxels, crossed by more and more correlated rays, no more.
    At ε = 0.05 m the same rule gives 1."""

    def __post_init__(self):
        for name in ("p_false_alarm", "p_pass_covered"):
            number(f"SensorModel.{name}", getattr(self, name), 0.0, 1.0, lo_open=True, hi_open=True)
        for name in ("range_sigma_m", "free_margin_sigmas"):
            non_negative(f"SensorModel.{name}", getattr(self, name))
        integer("SensorModel.count_cap", self.count_cap, 1, MAX_COUNT_CAP)
        one_of("SensorModel.evidence", self.evidence, EVIDENCE_MODES)
        integer("SensorModel.max_rays_per_voxel", self.max_rays_per_voxel, 1, 255)

    @property
    def rays_per_scan(self) -> int:
        """Most observations of one class a scan adds to a voxel: 1 per scan, or the per-ray cap."""
        return self.max_rays_per_voxel if self.evidence == "per-ray" else 1

    @property
    def obstacle_coverage(self) -> float:
        """E[C] above which an observed voxel with a return is believed covered (:meth:`covered`).

        Per-scan evidence reads surfaces high (hit wins), so the pdf's own midpoint separates them
        (:data:`PER_SCAN_COVERED_ABOVE`). Per-ray evidence estimates the covered *share*, and a
        surface crosses a voxel at any offset, so a voxel holding one is often less than half
        covered (:data:`PER_RAY_COVERED_ABOVE`). Measured on the band voxels of 600–900 s ray-cast
        missions of two robots (lab and storeroom): 0.4 % and 1.1 % of free voxels lie above 1/4,
        and 94 % and 96 % of the voxels more than half covered do.
        """
        return PER_SCAN_COVERED_ABOVE if self.evidence == "per-scan" else PER_RAY_COVERED_ABOVE

    def covered(self, n_hit, expected_coverage):
        """Whether voxels are believed covered: THE rule of what counts as covered, one query for the
        planner's obstacles, the occlusion of views, the scorer's occupied voxels, the exports and
        the report (as OctoMap's ``isNodeOccupied``). See :func:`believed_covered`."""
        # the kernel's own Python on the arrays: the same rule, without a kernel load whose first
        # call from Python costs numba's typing (half a second of `entromap export`)
        return believed_covered.py_func(np.asarray(n_hit), np.asarray(expected_coverage), self.obstacle_coverage)

    @property
    def covered_rule(self) -> str:
        """:meth:`covered` in words, for help texts and captions."""
        return f"a return and E[C] > {self.obstacle_coverage:g}"

    @property
    def free_margin_m(self) -> float:
        """Length in front of the end point that gets no free evidence, in metres."""
        return self.free_margin_sigmas * self.range_sigma_m

    def likelihood(self, cls: int, bins: int) -> np.ndarray:
        """L(c_i) of a class (``HIT`` or ``FREE``) at the centres of ``bins`` coverage bins."""
        c = bin_centres(bins)
        if cls == HIT:
            return self.p_false_alarm + (1.0 - self.p_false_alarm) * c
        if cls == FREE:
            return 1.0 - (1.0 - self.p_pass_covered) * c
        raise ValueError(f"unknown measurement class {cls}")

    def histogram(self, n_hit, n_free, bins: int) -> np.ndarray:
        """The posterior coverage pdf p(c_l | M_k) as a (..., bins) histogram from counts."""
        p = np.exp(self.log_posterior(n_hit, n_free, bins))
        return p / p.sum(axis=-1, keepdims=True)

    def log_posterior(self, n_hit, n_free, bins: int) -> np.ndarray:
        """log p(c_l | M_k) at the bins' centres (..., bins), up to its normaliser, the largest entry 0:
        n_hit · log L_hit(c) + n_free · log L_free(c) (the module docstring's product)."""
        n_hit = np.asarray(n_hit, dtype=np.float64)[..., None]
        n_free = np.asarray(n_free, dtype=np.float64)[..., None]
        logp = n_hit * np.log(self.likelihood(HIT, bins)) + n_free * np.log(self.likelihood(FREE, bins))
        return logp - logp.max(axis=-1, keepdims=True)

    def tables(self, bins: int) -> tuple[np.ndarray, np.ndarray]:
        """(entropy bits, E[C]) for every count pair, arrays of shape (cap+1, cap+1)."""
        return _tables(self, bins)

    def scan_information(self, bins: int) -> np.ndarray:
        """Expected entropy drop (bits) one more scan makes in a voxel, for every count pair (cap+1, cap+1).

        A scan that meets the voxel observes it :attr:`rays_per_scan` times, all hits with the
        predictive probability P(hit) = p_false_alarm + (1 − p_false_alarm)·E[C], else all free:
        ΔH(n_hit, n_free) = H(n_hit, n_free) − P(hit)·H(n_hit + k, n_free) − P(free)·H(n_hit, n_free + k),
        counts beyond the cap held at it, and none below 0 (all-or-none outcomes overrate the
        surprise of k hits in a voxel observed free many times). Unexplored voxels lose the
        most; a voxel observed many times, little: the information a teammate's scan of it takes away.
        """
        return _scan_information(self, bins)

    def covered_table(self, bins: int) -> np.ndarray:
        """:meth:`covered` for every count pair, (cap+1, cap+1) bool: a look-up for dense queries."""
        return _covered_table(self, bins)


@lru_cache(maxsize=8)
def _scan_information(model: SensorModel, bins: int) -> np.ndarray:
    entropy, coverage = model.tables(bins)
    n, k = model.count_cap + 1, model.rays_per_scan
    more = np.minimum(np.arange(n) + k, n - 1)
    p_hit = model.p_false_alarm + (1.0 - model.p_false_alarm) * coverage
    drop = np.maximum(entropy - p_hit * entropy[more, :] - (1.0 - p_hit) * entropy[:, more], 0.0)
    drop.setflags(write=False)
    return drop


@lru_cache(maxsize=8)
def _covered_table(model: SensorModel, bins: int) -> np.ndarray:
    n_hit = np.arange(model.count_cap + 1)[:, None]
    table = np.ascontiguousarray(model.covered(n_hit, model.tables(bins)[1]))
    table.setflags(write=False)
    return table


@numba.njit(cache=True)
def believed_covered(n_hit, expected_coverage, obstacle_coverage):
    """Whether a voxel (or each of arrays of them) is believed covered: a ray returned from it and its
    E[C] is above ``obstacle_coverage`` (:attr:`SensorModel.obstacle_coverage`). Without a return, a
    high E[C] is only the prior's spread over a few free observations. Compiled, so that kernels
    walking the stored voxels apply the same rule."""
    return (n_hit > 0) & (expected_coverage > obstacle_coverage)


def bin_centres(bins: int) -> np.ndarray:
    """Coverage value at the centre of each of the b bins of [0, 1]."""
    return (np.arange(bins) + 0.5) / bins


@lru_cache(maxsize=8)
def _tables(model: SensorModel, bins: int) -> tuple[np.ndarray, np.ndarray]:
    n = model.count_cap + 1
    # what the tables depend on: the likelihoods, the cap, the bins, and NumPy's exp and log (its version
    # and the CPU kernels it runs, which a program importing NumPy before entromap leaves unpinned)
    key = {"tables": TABLES_VERSION, "p_false_alarm": model.p_false_alarm, "p_pass_covered": model.p_pass_covered,
           "count_cap": model.count_cap, "bins": bins, "numpy": np.__version__, "kernels": numpy_kernels()}
    entropy, coverage = cached_arrays("tables", key, lambda: built_tables(model, bins), ((n, n), (n, n)))
    entropy.setflags(write=False)
    coverage.setflags(write=False)
    return entropy, coverage


def built_tables(model: SensorModel, bins: int) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`SensorModel.tables`, computed (about a second at the default cap; :func:`_tables` caches them)."""
    n = model.count_cap + 1
    entropy = np.empty((n, n))
    coverage = np.empty((n, n))
    c = bin_centres(bins)
    free = np.arange(n)
    for h in range(n):   # one row at a time keeps the temporary at n x bins
        logp = model.log_posterior(np.full(n, h), free, bins)
        p = np.exp(logp)
        z = p.sum(axis=1)
        # eq. (10) of the normalised pdf p / Z: H = log Z − Σ p·log p / Z, in bits, from the log-terms at hand
        entropy[h] = (np.log(z) - np.einsum("ij,ij->i", p, logp) / z) / np.log(2.0)
        coverage[h] = p @ c / z
    return entropy, coverage
