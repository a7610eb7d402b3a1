"""The teammates over a selection's region: a teammate whose range cannot reach the region is left out."""
import numpy as np
import pytest

from entromap import VoxelMap
from entromap.explore import ExploreParams, Pose, Teammate
from entromap.explore.region import Region
from entromap.explore.team_region import MAX_TEAMMATES, TeamRegion, flag_dtype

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
    reach = [team.in_reach(t) for t in mates]
    assert 0 < sum(reach) < len(mates)
    for t, near in zip(mates, reach):
        if not near:
            assert not team.teammate_view(t).any()
    assert team.team_visible.any()


def test_the_body_flags_take_the_narrowest_integer_with_a_bit_a_teammate():
    assert [flag_dtype(n) for n in (0, 8, 9, 16, 17, 32, 33, MAX_TEAMMATES)] == \
        [np.uint8, np.uint8, np.uint16, np.uint16, np.uint32, np.uint32, np.int64, np.int64]
    m = VoxelMap(0.1, 128, ((0, 0, 0), (4.0, 4.0, 0.7)))
    region = Region(m, np.array([2.0, 2.0, 0.35]), 1.5, False, 0.5)
    mates = [Teammate(Pose([1.0 + 0.5 * (j % 4), 1.2 + 0.8 * (j // 4), 0.35]), R, ALPHA) for j in range(12)]
    bodies = TeamRegion(region, mates).team_bodies
    assert bodies.dtype == np.uint16
    for j, t in enumerate(mates):                 # each teammate's bit where its body stands, and only there
        at = tuple(m.grid.index(np.array([[t.pose.position[0], t.pose.position[1], 0.25]]))[0] - region.lo)
        assert bodies[at] & (1 << j)
    assert np.bitwise_or.reduce(bodies, axis=None) == (1 << 12) - 1



def test_a_body_drawn_in_its_own_box_is_the_body_drawn_over_the_whole_box():
    from entromap.explore.team import body_box, body_mask
    grid = VoxelMap(0.1, 128, ((0, 0, 0), (6.0, 5.0, 0.7))).grid
    rng = np.random.default_rng(1)
    for _ in range(300):
        lo = np.array([rng.integers(0, 30), rng.integers(0, 25), rng.integers(0, 3)])
        hi = lo + rng.integers(1, 40, 3) % [40, 40, 7] + 1
        x, radius = np.array([*rng.uniform(-1.0, 7.0, 2), rng.uniform(0.1, 0.6)]), rng.uniform(0.01, 0.5)
        whole = body_mask(grid, lo, hi, x, radius, 0.0)
        a, b = body_box(grid, x, radius, lo, hi)
        drawn = np.zeros_like(whole)
        if np.all(b > a):
            drawn[tuple(slice(p, q) for p, q in zip(a - lo, b - lo))] = body_mask(grid, a, b, x, radius, 0.0)
        assert np.array_equal(drawn, whole)
