"""bench_tail: the shares a mission observer sees, against the summary's; its table on made-up rows."""
from __future__ import annotations

import pytest
from benchmark_modules import load_benchmark

from labsim.mission.config import MissionConfig
from labsim.mission.runner import MissionRunner

bt = load_benchmark("bench_tail")


def test_the_observer_sees_the_reachable_free_volume_the_summary_reports_a_share_of():
    observer = bt.ShareObserver()
    cfg = MissionConfig(world="box", robots=2, sensor="raycast", seed=0, max_time_s=8.0)
    summary = MissionRunner(cfg, observer=observer).run().summary
    assert observer.all[-1] == pytest.approx(summary["reachable_free_share"], abs=1e-12)
    assert 0 < observer.all[0] <= observer.all[-1] < 1
    assert 0 < observer.top.mean() < 1 and 0 <= observer.top_of_unobserved <= 1
    assert observer.first(observer.all, 0.0) == observer.times[0] and observer.first(observer.all, 1.01) is None


def test_the_table_pairs_each_strategy_with_its_twin_by_seed():
    def row(strategy, seed, t99):
        return {"world": "hall", "robots": "8", "strategy": strategy, "seed": str(seed), "t90_s": "100",
                "t97_s": "150", "t99_s": str(t99), "low_t99_s": "", "top_share": "0.29",
                "top_share_of_unobserved": "0.95"}
    rows = [row("information-rate", 0, 200), row("information-rate-uncoordinated", 0, 400),
            row("information-rate", 1, 300), row("information-rate-uncoordinated", 1, 300),
            row("information-rate", 2, 100)]          # no twin for seed 2: not paired
    line = bt.table(rows).splitlines()[-1]
    assert "| hall | 8 | information-rate / information-rate-uncoordinated | 2 |" in line
    assert f"250 / 350: {(0.5 * 1.0) ** 0.5:.3f}" in line                    # geometric mean of 0.5 and 1
    assert "| — |" in line and line.endswith("| 0.29 / 0.95 |")
    assert bt.pairs_of("information-rate,coordinated:uncoordinated") == [
        ("information-rate", "information-rate-uncoordinated"), ("coordinated", "uncoordinated")]
