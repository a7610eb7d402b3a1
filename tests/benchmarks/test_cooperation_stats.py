"""The paired statistics of bench_cooperation on numbers whose answer is known."""
from __future__ import annotations

import math

import numpy as np
import pytest
from benchmark_modules import load_benchmark

cs = load_benchmark("cooperation_stats")


def test_paired_ratio_is_the_geometric_mean_of_per_seed_ratios_with_wins_and_losses():
    r = cs.paired_ratio([80.0, 90.0, 100.0, None], [100.0, 90.0, 80.0, 70.0])
    assert r.n == 3 and (r.wins, r.losses, r.ties) == (1, 1, 1)
    assert r.ratio == pytest.approx(1.0)                  # 0.8 * 1 * 1.25 = 1
    assert r.lo < 1 < r.hi and r.sooner_percent == pytest.approx(0.0, abs=1e-12)


def test_interval_matches_the_t_interval_of_the_log_ratios():
    a, b = np.array([70.0, 75.0, 80.0, 72.0]), np.full(4, 100.0)
    logs = np.log(a / b)
    half = 3.182446305284263 * logs.std(ddof=1) / 2          # t(0.975, 3)
    r = cs.paired_ratio(a, b)
    assert r.lo == pytest.approx(math.exp(logs.mean() - half)) and r.hi == pytest.approx(math.exp(logs.mean() + half))
    assert r.sooner_percent == pytest.approx(100 * (1 - math.exp(logs.mean())))


def test_tost_calls_tight_small_differences_equivalent():
    rng = np.random.default_rng(0)
    logs = rng.normal(0.0, 0.01, 20)
    p, verdict = cs.tost(logs)
    assert p < 0.05 and verdict == "equivalent within ±5 %"


def test_tost_calls_a_large_consistent_gain_different():
    logs = np.log(np.random.default_rng(1).normal(0.75, 0.03, 10))
    p, verdict = cs.tost(logs)
    assert p > 0.5 and verdict == "different"


def test_tost_with_few_noisy_seeds_shows_nothing():
    p, verdict = cs.tost(np.log([0.9, 1.1, 0.95, 1.08]))
    assert 0.05 < p and verdict == "not shown equivalent"


def test_tost_margin_is_checked_and_one_seed_shows_nothing():
    with pytest.raises(ValueError, match="margin"):
        cs.tost([0.0, 0.1], margin=1.5)
    assert cs.tost([0.01]) == (None, "not shown equivalent")


def test_identical_ratios_are_equivalent_inside_the_margin_and_different_outside():
    assert cs.tost(np.log([1.02] * 5))[1] == "equivalent within ±5 %"
    assert cs.tost(np.log([0.8] * 5))[1] == "different"


def test_share_of_single_pairs_by_seed_and_skips_missing():
    mean, half, n = cs.share_of_single([50.0, 60.0, None], [100.0, 100.0, 100.0])
    assert (mean, n) == (pytest.approx(55.0), 2) and half > 0
    assert cs.share_of_single([None], [1.0]) == (None, None, 0)


def test_non_positive_times_are_refused():
    with pytest.raises(ValueError, match="positive"):
        cs.paired_ratio([0.0, 1.0], [1.0, 1.0])
