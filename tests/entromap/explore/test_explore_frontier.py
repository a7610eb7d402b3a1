"""Views of the 3-D frontier anywhere in the map: the fallback of every strategy, and when a robot is done."""
import numpy as np
import pytest

from entromap.agent import FALLBACK_TRIES, SurveyController
from entromap.body import RobotBody
from entromap.explore import ExploreParams, Pose, SelectionContext, select_viewpoint
from entromap.explore.frontier import FACES, frontier_drops, frontier_voxels, sight_box, view_frontier
from entromap.explore.places import PlaceScorer
from entromap.explore.sight import blocking_distance
from entromap.geometry import pack_keys, unpack_keys

from explore_maps import corridor_map, walled_room

R, ALPHA = 2.0, 0.5
EPS = 0.1


def test_the_3d_frontier_is_the_unobserved_voxels_beside_known_free_ones():
    m = corridor_map()
    ctx = SelectionContext(m, Pose([0.55, 0.65, 0.35]), R, ALPHA, search_radius=7.0)
    found = frontier_voxels(ctx)
    x = ctx.grid.centre(found.local + ctx.lo)[:, 0]
    assert len(x) > 0 and np.allclose(x, 3.05)                 # the first unexplored column
    assert np.all(found.gradient > 0) and np.all(found.gradient <= 1)


@pytest.mark.parametrize("shape", [(1, 1, 1), (2, 1, 3), (9, 7, 5)])
def test_each_frontier_voxel_takes_the_largest_drop_to_a_free_face_neighbour(shape):
    rng = np.random.default_rng(len(shape) + shape[0])
    observed = rng.random(shape) < 0.5
    free = observed & (rng.random(shape) < 0.7)
    entropy = np.where(observed, rng.random(shape) * 7.0, 7.0)
    local, drop = frontier_drops(observed, free, entropy, FACES)
    expected = {}
    for l in np.argwhere(~observed):             # the definition, voxel by voxel
        near = [l + d for d in FACES if np.all(0 <= l + d) and np.all(l + d < shape) and free[tuple(l + d)]]
        if near:
            expected[tuple(l)] = max(entropy[tuple(l)] - entropy[tuple(n)] for n in near)
    assert [tuple(v) for v in local] == sorted(expected)           # in C order, as np.argwhere gives
    assert drop.tolist() == [expected[tuple(v)] for v in local]


def test_lines_of_sight_within_reach_need_only_the_blocking_distances_of_the_sight_box():
    m = walled_room()
    ctx = SelectionContext(m, Pose([0.55, 0.65, 0.35]), 1.0, ALPHA, search_radius=7.0)
    rng = np.random.default_rng(3)
    targets = np.argwhere(~ctx.covered)[rng.choice(int((~ctx.covered).sum()), 30, replace=False)]
    targets = targets[targets[:, 0] < 25]                # a part of the room: the box is smaller than it
    reach = 1.2
    lo, hi = sight_box(targets, reach / EPS, ctx.shape)
    assert np.all(hi - lo <= ctx.shape) and np.any(hi - lo < ctx.shape)
    args = (EPS, reach, RobotBody().elevation_range(), 1.0, ALPHA, 0.0)
    whole = PlaceScorer(ctx.grid.centre(targets + ctx.lo), np.ones(len(targets)), blocking_distance(ctx.covered),
                        ctx.lo * EPS, *args)
    boxed = PlaceScorer(ctx.grid.centre(targets + ctx.lo), np.ones(len(targets)),
                        blocking_distance(ctx.covered[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]), (ctx.lo + lo) * EPS, *args)
    spots = np.column_stack([rng.uniform(0, 4, 200), rng.uniform(0, 2.4, 200), np.full(200, 0.35)])
    seen = [whole.seen_from(s) for s in spots]
    unblocked = PlaceScorer(ctx.grid.centre(targets + ctx.lo), np.ones(len(targets)),
                            blocking_distance(np.zeros_like(ctx.covered)), ctx.lo * EPS, *args)
    assert any(v.any() for v in seen)
    assert any(unblocked.seen_from(s).sum() > v.sum() for v, s in zip(seen, spots))   # the wall blocks some lines
    assert all(np.array_equal(a, boxed.seen_from(s)) for a, s in zip(seen, spots))


def test_a_robot_far_from_the_frontier_drives_to_where_it_sees_it():
    m = corridor_map()
    pose = Pose([0.55, 0.65, 0.35])                             # 2.5 m away, beyond N_Γ(x, r = 1)
    vp = view_frontier(SelectionContext(m, pose, 1.0, ALPHA), coordinate=False)
    assert vp is not None and vp.terms["fallback"] == 1.0 and vp.path is not None
    assert 2.0 <= vp.position[0] < 3.05 and vp.gaze @ [1, 0, 0] > 0.9
    assert vp.path.waypoints[-1] == pytest.approx(vp.position[:2] - 0.1 * vp.gaze[:2])   # base behind the sensor
    seen = m.grid.centre(unpack_keys(vp.targets))
    assert len(seen) > 0 and np.allclose(seen[:, 0], 3.05)       # what it goes to see: the frontier
    t = vp.terms                                                 # its terms give its utility back
    assert 0 < t["share"] <= 1
    assert vp.utility == pytest.approx(t["gradient"] * t["share"] * t["rho"] - ExploreParams().kappa * t["cost"],
                                       rel=1e-12)


def test_the_paper_method_goes_there_when_its_neighbourhood_is_exhausted_or_worth_less():
    m = corridor_map()
    pose = Pose([0.55, 0.65, 0.35])
    for mode in ("fallback", "compete"):
        vp = select_viewpoint(m, pose, 1.0, ALPHA, params=ExploreParams(frontier_views=mode), strategy="coordinated")
        assert vp is not None and vp.position[0] > 1.5          # N_Γ(x, 1 m) is all explored: it goes on


def test_a_map_with_no_frontier_left_gives_no_viewpoint():
    m = corridor_map(explored_to=60)
    for strategy in ("coordinated", "uncoordinated", "nearest-frontier", "utility-reduction", "coverage"):
        assert select_viewpoint(m, Pose([0.55, 0.65, 0.35]), R, ALPHA, strategy=strategy,
                                params=ExploreParams(frontier_views="fallback")) is None


def test_frontier_voxels_given_up_on_are_left_out():
    m = corridor_map()
    ctx = SelectionContext(m, Pose([0.55, 0.65, 0.35]), 1.0, ALPHA)
    every = pack_keys(frontier_voxels(SelectionContext(m, ctx.pose, 1.0, ALPHA, search_radius=7.0)).local
                      + ctx.grid.lo_index)
    assert view_frontier(SelectionContext(m, ctx.pose, 1.0, ALPHA, ignore=set(every.tolist())),
                         coordinate=False) is None


def test_the_robot_gives_up_on_voxels_it_went_to_see_and_did_not_then_is_done():
    m = corridor_map()
    agent = SurveyController(0, m, RobotBody(), explore=ExploreParams(frontier_views="fallback"), strategy="coordinated")
    pose = Pose([0.55, 0.65, 0.35])
    for _ in range(FALLBACK_TRIES):                             # it goes, but nothing new is ever observed
        vp, announcement = agent.select_next(pose)
        assert vp is not None and vp.targets is not None and announcement.position == pytest.approx((0.45, 0.65))
    rounds = 0
    while vp is not None and rounds < 50:
        vp, announcement = agent.select_next(pose)
        rounds += 1
    assert vp is None and agent.done and agent.unseeable
    assert announcement is not None                             # where it stays, said once
    assert agent.select_next(pose) == (None, None)


def test_what_a_teammate_stands_on_is_no_frontier_to_its_teammates():
    # Every column observed but those under a teammate standing at (2.5, 0.6): points on its body are
    # dropped, so they stay unobserved while it stands there; going to look at them would deadlock two
    # robots waiting for each other's spots.
    from explore_maps import SENSOR_Z, explore_columns
    from entromap import VoxelMap
    from entromap.explore import Teammate
    m = VoxelMap(0.1, 128, ((0, 0, 0), (4.0, 1.2, 0.7)))
    under = {(i, j) for i in range(21, 30) for j in range(2, 11) if np.hypot(i + 0.5 - 25, j + 0.5 - 6) < 2.5}
    explore_columns(m, [(i, j) for i in range(40) for j in range(12) if (i, j) not in under])
    for j in {j for _, j in under}:                      # above its sensor, seen across it
        for z in (0.45, 0.55, 0.65):
            y = (j + 0.5) * 0.1
            m.integrate(np.repeat([[3.95, y, z]], m.model.rays_per_scan, axis=0), [1.05, y, z])
    pose = Pose([0.55, 0.65, SENSOR_Z])
    assert view_frontier(SelectionContext(m, pose, R, ALPHA), coordinate=False) is not None
    mate = Teammate(Pose([2.6, 0.6, SENSOR_Z]), R, ALPHA, position=(2.5, 0.6))
    assert view_frontier(SelectionContext(m, pose, R, ALPHA, [mate]), coordinate=False) is None
