"""Where coordination must change the mission: two robots side by side facing the same unseen wall
(tests/data/sidebyside.toml). The default strategy against its uncoordinated twin, same seed."""
from pathlib import Path

import numpy as np
import pytest

from labsim.mission.config import DEFAULT_STRATEGY, MissionConfig
from labsim.mission.runner import MissionRunner

WORLD = Path(__file__).resolve().parents[1] / "data" / "sidebyside.toml"


def mission(strategy):
    cfg = MissionConfig(world=str(WORLD), sensor="raycast", robots=2, seed=0, strategy=strategy,
                        max_time_s=150.0, start_jitter_m=0.0)
    return MissionRunner(cfg).run()


@pytest.fixture(scope="module")
def pair():
    return mission(DEFAULT_STRATEGY), mission(f"{DEFAULT_STRATEGY}-uncoordinated")


@pytest.mark.slow
def test_coordination_changes_the_choices_and_lowers_the_duplicated_work(pair):
    coordinated, twin = pair
    views = [[np.round(p, 3).tolist() for _, p, _ in log.viewpoints] for log in coordinated.logs]
    twins = [[np.round(p, 3).tolist() for _, p, _ in log.viewpoints] for log in twin.logs]
    # each robot heard where the other was deployed before its first choice: the teammate's announced
    # view moves even the first views, and the later ones
    assert any(a[0] != b[0] for a, b in zip(views, twins))
    assert any(a[1:4] != b[1:4] for a, b in zip(views, twins))
    assert coordinated.summary["coordination_changed_share"] > 0.3
    assert twin.summary["coordination_changed_share"] < coordinated.summary["coordination_changed_share"]
    # and the team duplicates less work; here it pays for that in travel (its entropy at 150 s is 0.995-1.049
    # times the twin's on seeds 0-5, 1.049 on this one): where coordination is also sooner is the cooperation
    # sweep's question
    assert coordinated.summary["redundant_entropy_bits"] < twin.summary["redundant_entropy_bits"]
    assert coordinated.summary["final_entropy_fraction"] < 1.06 * twin.summary["final_entropy_fraction"]
