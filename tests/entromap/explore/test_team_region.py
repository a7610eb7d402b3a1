"""The teammates over a selection's region: a teammate whose range cannot reach the region is left out."""
import numpy as np
import pytest

from entromap import VoxelMap
from entromap.explore import ExploreParams, Pose, Teammate
from entromap.explore.region import Region
from entromap.explore.team_region import TeamRegion

R, ALPHA = 1.5, 0.5


@pytest.mark.parametrize("occlusion_aware", [False, True])
def test_only_teammates_out_of_reach_are_left_out_and_their_views_are_empty(occlusion_aware):
    m = VoxelMap(0.1, 128, ((0, 0, 0), (12.0, 4.0, 0.7)))
    params = ExploreParams(occlusion_aware=occlusion_aware)
    region = Region(m, np.array([2.0, 2.0, 0.35]), 1.0, params.occlusion_aware, params.occlusion_threshold)
    rng = np.random.default_rng(0)
    mates = [Teammate(Pose([x, rng.uniform(0.5, 3.5), 0.35], float(rng.uniform(-np.pi, np.pi))), R, ALPHA)
             for x in np.linspace(0.5, 11.5, 40)]
    team = TeamRegion(region, mates)
    reach = [team._in_reach(t) for t in mates]
    assert 0 < sum(reach) < len(mates)
    for t, near in zip(mates, reach):
        if not near:
            assert not team._teammate_view(t).any()
    assert team.team_visible.any()

