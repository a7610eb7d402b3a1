"""Every coordinated strategy S has its uncoordinated twin S-uncoordinated: the same view scoring
without teammates, so a gain can be credited to coordination."""
import numpy as np
import pytest

from entromap.explore import ExploreParams, Pose, Teammate, select_viewpoint
from entromap.explore.selection import STRATEGIES, TEAM_AWARE

R, ALPHA = 2.0, 0.5
POSE = Pose([1.05, 1.05, 0.35], yaw=np.pi / 4)
COORDINATED = sorted(TEAM_AWARE)


def twin(name: str) -> str:
    return "uncoordinated" if name == "coordinated" else f"{name}-uncoordinated"   # the paper's pair


@pytest.mark.parametrize("name", COORDINATED)
def test_each_coordinated_strategy_has_a_twin_blind_to_teammates(name):
    assert twin(name) in STRATEGIES and twin(name) not in TEAM_AWARE


@pytest.mark.parametrize("name", COORDINATED)
def test_alone_a_strategy_and_its_twin_choose_the_same_view(quadrant_map, name):
    params = ExploreParams(frontier_views="fallback")
    own = select_viewpoint(quadrant_map, POSE, R, ALPHA, params=params, strategy=name)
    blind = select_viewpoint(quadrant_map, POSE, R, ALPHA, params=params, strategy=twin(name))
    assert own is not None and blind is not None
    np.testing.assert_allclose(blind.position, own.position)
    assert blind.yaw == pytest.approx(own.yaw)
    # ... and the twin ignores a teammate announced where it looks
    mate = Teammate(own.pose, R, ALPHA, 0.205)
    with_mate = select_viewpoint(quadrant_map, POSE, R, ALPHA, [mate], params=params, strategy=twin(name),
                                 avoid_teammates=False)
    np.testing.assert_allclose(with_mate.position, blind.position)
