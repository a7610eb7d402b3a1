"""Eq. (33) end to end on real maps: frontiers, coordination, strategies and bad input."""
import numpy as np
import pytest

from entromap import VoxelMap
from entromap.explore import (STRATEGIES, ExploreParams, Pose, SelectionContext, Teammate, Viewpoint,
                              register_strategy, select_viewpoint)

from explore_maps import explore_columns

R, ALPHA = 2.0, 0.5
EQ33 = ExploreParams(frontier_views="fallback")   # eq. (33) alone: views of the frontier only when it is empty


def test_half_explored_map_leads_to_the_frontier_facing_the_unexplored_side(half_map):
    pose = Pose([1.05, 1.25, 0.35], yaw=np.pi, pitch=0.2)       # looking away from the frontier
    for strategy in ("coordinated", "uncoordinated"):
        vp = select_viewpoint(half_map, pose, R, ALPHA, strategy=strategy, params=EQ33)
        assert isinstance(vp, Viewpoint)
        assert vp.position[0] == pytest.approx(2.05)            # the first unexplored column
        assert vp.gaze @ [1.0, 0.0, 0.0] > 0.99 and vp.yaw == pytest.approx(0.0, abs=1e-9)
        assert vp.utility > 0 and set(vp.terms) >= {"gradient", "lambda", "rho", "eta", "cost"}
        assert vp.terms["lambda"] == vp.terms["eta"] == 1.0
        # a ground robot's sensor keeps its tilt; Γ stays level
        assert vp.pose.pitch == pytest.approx(0.2) and vp.position[2] == pytest.approx(0.35)


@pytest.fixture(scope="module")
def mirrored_half_map():
    m = VoxelMap(0.1, 128, ((0, 0, 0), (4.0, 2.4, 0.7)))
    return explore_columns(m, [(i, j) for i in range(20, 40) for j in range(24)])


def test_frontier_on_the_other_side_is_found_too(mirrored_half_map):
    vp = select_viewpoint(mirrored_half_map, Pose([2.95, 1.25, 0.35]), R, ALPHA, params=EQ33, strategy="coordinated")
    assert vp.position[0] == pytest.approx(2.05)                # the first explored column
    assert vp.gaze @ [-1.0, 0.0, 0.0] > 0.99


def test_coordinated_robot_takes_the_frontier_its_teammate_does_not_watch(quadrant_map):
    """The paper's terms on its straight paths (a planned path also avoids the teammate's body)."""
    pose = Pose([1.05, 1.05, 0.35], yaw=np.pi / 4)
    straight = ExploreParams(frontier_views="fallback", path="straight", kappa=0.0)         # no cost: the two frontiers tie
    alone = select_viewpoint(quadrant_map, pose, R, ALPHA, params=straight, strategy="coordinated")
    on_x = alone.gaze @ [1.0, 0, 0] > 0.99
    assert on_x or alone.gaze @ [0, 1.0, 0] > 0.99              # one of the two symmetric frontiers
    mate = Teammate(alone.pose, R, ALPHA, 0.205)                 # already looking there

    other = select_viewpoint(quadrant_map, pose, R, ALPHA, [mate], params=straight, strategy="coordinated")
    assert abs(other.gaze @ alone.gaze) < 0.01                   # the other frontier
    assert other.position[1 if on_x else 0] == pytest.approx(2.05)
    assert other.terms["mutual_information"] == 0.0 and other.terms["lambda"] == 1.0
    assert other.utility == pytest.approx(alone.utility)         # the mirror image of the first choice

    same = select_viewpoint(quadrant_map, pose, R, ALPHA, [mate], params=straight, strategy="uncoordinated")
    assert np.array_equal(same.position, alone.position) and np.allclose(same.gaze, alone.gaze)
    assert same.utility == pytest.approx(alone.utility)


def test_overlap_with_a_teammate_lowers_lambda_for_that_view(quadrant_map):
    pose = Pose([1.05, 1.05, 0.35], yaw=np.pi / 4)
    alone = select_viewpoint(quadrant_map, pose, R, ALPHA, params=EQ33, strategy="coordinated")
    mate = Teammate(alone.pose, R, ALPHA, 0.205)
    ctx = SelectionContext(quadrant_map, pose, R, ALPHA, [mate])
    i = int(np.flatnonzero(np.all(ctx.candidates.index == alone.index, axis=1))[0])
    sums, flags, _ = ctx.cone_sums(ctx.team_weights, [i])
    assert sums[0, 0] > 1000                                     # most of its view is the teammate's
    assert flags[0] == 1                                         # and the teammate stands in it
    assert ctx.interference(flags, [i])[0] < 0.05                # right on the line of sight


def test_coordinated_drop_charges_the_overlap_what_a_teammates_scan_takes_from_it(quadrant_map):
    """Beyond the paper: λ's overlap counted in expected entropy drop, not in whole entropy."""
    pose = Pose([1.05, 1.05, 0.35], yaw=np.pi / 4)
    alone = select_viewpoint(quadrant_map, pose, R, ALPHA, params=EQ33, strategy="coordinated")
    mate = Teammate(alone.pose, R, ALPHA)
    ctx = SelectionContext(quadrant_map, pose, R, ALPHA, [mate])
    i = int(np.flatnonzero(np.all(ctx.candidates.index == alone.index, axis=1))[0])
    whole = ctx.cone_sums(ctx.team_weights, [i])[0][0, 0]
    drop = ctx.cone_sums(ctx.team_drop_weights, [i])[0][0, 0]
    table = quadrant_map.model.scan_information(quadrant_map.bins)
    assert 0 < drop < whole * table[0, 0] / np.log2(quadrant_map.bins) * 1.001   # at most 1.09 of 7 bits a voxel
    paper = select_viewpoint(quadrant_map, pose, R, ALPHA, [mate], params=EQ33, strategy="coordinated")
    ours = select_viewpoint(quadrant_map, pose, R, ALPHA, [mate], params=EQ33, strategy="coordinated-drop")
    assert ours.terms["mutual_information"] == pytest.approx(
        ctx.cone_sums(ctx.team_drop_weights, [ctx.candidates.index.tolist().index(list(ours.index))])[0][0, 0])
    assert ours.terms["lambda"] >= paper.terms["lambda"] and ours.utility >= paper.utility


def test_one_more_scan_removes_less_from_a_voxel_the_more_it_was_observed():
    from entromap.sensor_model import SensorModel
    for model in (SensorModel(), SensorModel(evidence="per-scan")):
        drop = model.scan_information(128)
        entropy, _ = model.tables(128)
        assert drop[0, 0] == pytest.approx(entropy[0, 0] - entropy[0, model.rays_per_scan], rel=0.2)
        assert np.all(np.diff(drop[0, :40]) < 0) and np.all(drop >= 0) and drop[0, 200] < 0.01


def test_nothing_to_gain_gives_none():
    blank = VoxelMap(0.1, 128, ((0, 0, 0), (2.0, 2.0, 0.7)))     # a flat prior: no gradient anywhere
    assert select_viewpoint(blank, Pose([1.05, 1.05, 0.35]), R, ALPHA, strategy="coordinated") is None
    far = Pose([50.0, 50.0, 0.35])                               # nowhere near the mapped volume
    assert select_viewpoint(blank, far, R, ALPHA, strategy="coordinated") is None


def test_unbounded_map_searches_around_the_robot():
    m = VoxelMap(0.1, 128)
    explore_columns(m, [(i, j) for i in range(-10, 0) for j in range(-10, 10)])   # a 1 x 2 m patch
    vp = select_viewpoint(m, Pose([-0.55, 0.05, 0.35]), 1.5, ALPHA, params=EQ33, strategy="coordinated")
    ahead, behind = vp.position + 0.1 * vp.gaze, vp.position - 0.1 * vp.gaze
    # on the patch's edge (a corner, where eq. 25 is largest), facing out of it
    assert m.voxel_entropy([ahead])[0] == 7.0 and m.voxel_entropy([behind])[0] < 7.0


@pytest.fixture(scope="module")
def wall_map():
    """4 x 1 x 0.7 m: rows of rays along +x explore x < 2 evenly and end on a wall at x in [2, 2.1)."""
    m = VoxelMap(0.1, 128, ((0, 0, 0), (4.0, 1.0, 0.7)))
    for _ in range(5):
        for j in range(10):
            for k in range(7):
                y, z = (j + 0.5) * 0.1, (k + 0.5) * 0.1
                m.integrate(np.array([[2.05, y, z]]), [0.05, y, z])
    return m


def test_occlusion_aware_views_stop_at_covered_voxels(wall_map):
    m = wall_map
    pose = Pose([1.05, 0.55, 0.35])
    mate = Teammate(Pose([1.05, 0.45, 0.35]), R, ALPHA)
    behind = np.zeros(m.grid.shape)
    behind[21:] = 1.0                                            # the voxels past the wall
    got = {}
    for aware in (False, True):
        ctx = SelectionContext(m, pose, R, ALPHA, [mate], ExploreParams(frontier_views="fallback", occlusion_aware=aware))
        i = int(np.flatnonzero(np.all(np.isclose(ctx.candidates.centres, [1.55, 0.55, 0.35]), axis=1))[0])
        assert ctx.gaze_axis[i] == 0                             # facing the wall (+x): no gradient here
        sums, _, counts = ctx.cone_sums(behind[None], [i])
        got[aware] = (sums[0, 0], counts[0], ctx.team_visible[21:].sum())
    assert got[False][0] > 100 and got[False][2] > 100           # without occlusion: seen through the wall
    assert got[True][0] == 0 and got[True][2] == 0               # with it: nothing past the wall
    assert got[True][1] < got[False][1]


def test_occlusion_aware_selection_does_not_count_a_teammates_view_through_a_wall(wall_map):
    pose = Pose([1.05, 0.55, 0.35])
    mate = Teammate(Pose([0.45, 0.55, 0.35]), R, ALPHA, 0.205, np.array([0.35, 0.55]))   # behind, facing the wall
    got = {}
    for aware in (False, True):
        params = ExploreParams(frontier_views="fallback", occlusion_aware=aware, path="straight")
        got[aware] = select_viewpoint(wall_map, pose, R, ALPHA, [mate], params=params, strategy="coordinated")
    blind, aware = got[False], got[True]
    # the same view past the wall, gazing into the unexplored side
    assert np.allclose(blind.position, aware.position) and aware.position[0] > 2.1 and aware.gaze[0] > 0.99
    # its cone reaches 2.45 m, so without occlusion part of what the robot would see is the teammate's ...
    assert blind.terms["mutual_information"] > 10 and blind.terms["lambda"] < 1.0
    # ... but the wall hides all of it from the teammate
    assert aware.terms["mutual_information"] == 0.0 and aware.terms["lambda"] == 1.0
    assert aware.utility > blind.utility


def test_strategies_plug_in_by_name(half_map):
    name = "test-nearest-candidate"

    @register_strategy(name)
    def nearest(ctx):
        i = int(np.argmin(ctx.candidates.distance))
        return ctx.viewpoint(i, 0.0, {"cost": float(ctx.cost[i])})
    try:
        pose = Pose([1.05, 1.25, 0.35])
        vp = select_viewpoint(half_map, pose, R, ALPHA, strategy=name, params=EQ33)
        assert np.allclose(vp.position, [1.05, 1.25, 0.35]) and vp.terms["cost"] == pytest.approx(0.0, abs=1e-12)
        with pytest.raises(ValueError, match="already registered"):
            register_strategy(name)(nearest)
    finally:
        STRATEGIES.pop(name)
    with pytest.raises(ValueError, match="unknown strategy 'greedy'.*coordinated.*uncoordinated"):
        select_viewpoint(half_map, pose, R, ALPHA, strategy="greedy", params=EQ33)


@pytest.mark.parametrize("kwargs, error, match", [
    ({"r": 0.0}, ValueError, "r must"), ({"r": -2.0}, ValueError, "r must"), ({"alpha": 0.0}, ValueError, "alpha"),
    ({"alpha": 3.5}, ValueError, "alpha"), ({"pose": (1.0, 1.0, 0.35)}, TypeError, "pose must be an instance of Pose"),
    ({"params": {"kappa": 1}}, TypeError, "params must be an instance of ExploreParams"),
    ({"teammates": [Pose([0, 0, 0])]}, TypeError, r"teammates\[0\] must be an instance of Teammate"),
    ({"m": np.zeros((3, 3, 3))}, TypeError, "m must"),
])
def test_bad_input_is_a_value_error_naming_the_argument_and_a_wrong_type_a_type_error(half_map, kwargs, error,
                                                                                       match):
    args = {"m": half_map, "pose": Pose([1.05, 1.25, 0.35]), "r": R, "alpha": ALPHA, "teammates": (),
            "params": ExploreParams(frontier_views="fallback")}
    args.update(kwargs)
    with pytest.raises(error, match=match):
        select_viewpoint(**args)


def test_bad_teammates_and_poses():
    with pytest.raises(ValueError, match="finite"):
        Pose([np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="Teammate.r"):
        Teammate(Pose([0, 0, 0]), 0.0, 0.5)
    with pytest.raises(ValueError, match="Teammate.alpha"):
        Teammate(Pose([0, 0, 0]), 1.0, -0.5)
    with pytest.raises(ValueError, match="body_radius"):
        Teammate(Pose([0, 0, 0]), 1.0, 0.5, 0.0)
    with pytest.raises(TypeError, match="Teammate.pose"):
        Teammate([0, 0, 0], 1.0, 0.5)


def test_sensor_plane_equals_the_level_one_for_a_level_sensor(half_map):
    pose = Pose([1.05, 1.25, 0.35], yaw=0.3)
    level = select_viewpoint(half_map, pose, R, ALPHA, None, params=EQ33, strategy="coordinated")
    sensor = select_viewpoint(half_map, pose, R, ALPHA, None, ExploreParams(frontier_views="fallback", plane="sensor"), strategy="coordinated")
    assert np.array_equal(level.index, sensor.index) and np.allclose(level.gaze, sensor.gaze)
    assert level.utility == pytest.approx(sensor.utility)


def test_pruned_search_finds_the_exhaustive_argmax_of_eq_33(quadrant_map):
    pose = Pose([1.05, 1.05, 0.35], yaw=np.pi / 4)
    mates = [Teammate(Pose([2.05, 1.05, 0.35], yaw=0.0), R, ALPHA),
             Teammate(Pose([1.05, 2.05, 0.35], yaw=np.pi / 2), R, 0.4),
             Teammate(Pose([0.55, 1.55, 0.35], yaw=2.0), 1.5, ALPHA)]
    params = ExploreParams(frontier_views="fallback", kappa=0.001)
    vp = select_viewpoint(quadrant_map, pose, R, ALPHA, mates, params, strategy="coordinated")
    ctx = SelectionContext(quadrant_map, pose, R, ALPHA, mates, params)
    sums, flags, _ = ctx.cone_sums(ctx.team_weights)
    u = (ctx.gradient.magnitude * np.exp(-sums[:, 0] / params.xi_bits) * ctx.reachability()
         * ctx.interference(flags) - params.kappa * ctx.cost)
    best = int(np.argmax(u))
    assert vp.utility == pytest.approx(u[best])
    assert np.array_equal(vp.index, ctx.candidates.index[best])
    assert vp.terms["lambda"] < 1.0 and vp.terms["mutual_information"] > 0    # the best view is shared


def test_interference_switch_keeps_eta_at_one(half_map):
    pose = Pose([1.05, 1.25, 0.35], yaw=np.pi, pitch=0.2)
    big_xi = ExploreParams(frontier_views="fallback", xi_bits=1e9, kappa=0.0)                # λ ≈ 1: only η and ρ see the teammate
    alone = select_viewpoint(half_map, pose, R, ALPHA, params=big_xi, strategy="coordinated")
    mate = Teammate(Pose(alone.position + 1.0 * alone.gaze), R, ALPHA, 0.205)   # in that view, off the path
    with_eta = select_viewpoint(half_map, pose, R, ALPHA, [mate], params=big_xi, strategy="coordinated")
    without = select_viewpoint(half_map, pose, R, ALPHA, [mate],
                               params=ExploreParams(frontier_views="fallback", xi_bits=1e9, kappa=0.0, non_interference=False), strategy="coordinated")
    assert without.terms["eta"] == 1.0
    assert without.utility == pytest.approx(alone.utility, rel=1e-4)   # λ is 1 to within MI / ξ
    # with η the view holding the teammate loses: another is taken, or it is taken at a lower utility
    assert with_eta.utility < alone.utility or not np.allclose(with_eta.position, alone.position)
    assert with_eta.utility <= alone.utility
    with pytest.raises(ValueError, match="non_interference"):
        ExploreParams(frontier_views="fallback", non_interference="no")


def test_coordinated_occlusion_aware_leaves_out_what_a_teammate_cannot_see_through_a_wall():
    """Beyond the paper: W_i (eq. 18) ends at the first voxel believed covered."""
    from explore_maps import SENSOR_Z, walled_room
    m = walled_room()                                    # a wall at x = 2 m, from y = 0 to 1.8 m
    mate = Teammate(Pose([2.6, 0.6, SENSOR_Z], yaw=0.75 * np.pi), R, ALPHA)   # facing the wall, north-west
    pose = Pose([0.6, 0.6, SENSOR_Z])
    for aware, behind in ((False, True), (True, False)):
        ctx = SelectionContext(m, pose, R, ALPHA, [mate], ExploreParams(occlusion_aware=aware))
        x = (np.arange(ctx.shape[0]) + ctx.lo[0] + 0.5) * ctx.voxel_size
        assert (ctx.team_visible[x < 1.9].sum() > 100) == behind
    paper = select_viewpoint(m, pose, R, ALPHA, [mate], params=EQ33, strategy="coordinated")
    aware = select_viewpoint(m, pose, R, ALPHA, [mate], params=EQ33, strategy="coordinated-occlusion-aware")
    assert tuple(paper.index) == tuple(aware.index)      # the same view, on the robot's side of the wall
    assert paper.terms["lambda"] < 0.95 and aware.terms["lambda"] == 1.0
