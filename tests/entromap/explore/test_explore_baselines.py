"""The baseline strategies (nearest-frontier, utility-reduction, coverage with and without coordination,
information gain, information rate) on small real maps."""
import numpy as np
import pytest

from entromap import VoxelMap
from entromap.explore import STRATEGIES, ExploreParams, Pose, SelectionContext, Teammate, select_viewpoint
from entromap.explore.baselines import coverage_reduction, frontiers, reachable, rebuilt, scan_gain, score_views
from entromap.explore.frontier import frontier_targets

from entromap.body import RobotBody
from entromap.geometry import pack_keys, unpack_keys
from explore_maps import EPS, SENSOR_Z, context_through_teammates, corridor_map, explore_columns

R, ALPHA = 1.5, 0.5
BASELINES = ("nearest-frontier", "utility-reduction", "coverage", "coverage-uncoordinated", "information-gain",
             "information-rate", "information-rate-uncoordinated")


@pytest.fixture(scope="module")
def band_map():
    """4 x 2.4 x 0.7 m, explored where 1 < x < 3: frontiers at x = 1 (unobserved at -x) and x = 3 (at +x)."""
    m = VoxelMap(EPS, 128, ((0, 0, 0), (4.0, 2.4, 0.7)))
    return explore_columns(m, [(i, j) for i in range(10, 30) for j in range(24)])


@pytest.fixture(scope="module")
def known_band_map():
    """The band map's band known ten times over, nothing else observed."""
    m = VoxelMap(EPS, 128, ((0, 0, 0), (4.0, 2.4, 0.7)))
    return explore_columns(m, [(i, j) for i in range(10, 30) for j in range(24)], times=10)


@pytest.fixture(scope="module")
def explored_map():
    m = VoxelMap(EPS, 128, ((0, 0, 0), (2.0, 2.0, 0.7)))
    return explore_columns(m, [(i, j) for i in range(20) for j in range(20)])


@pytest.fixture(scope="module")
def well_explored_map():
    """Every voxel observed by ten scans: one more would take little of what is left (under 5 % of
    what it takes from an unobserved voxel)."""
    m = VoxelMap(EPS, 128, ((0, 0, 0), (2.0, 2.0, 0.7)))
    return explore_columns(m, [(i, j) for i in range(20) for j in range(20)], times=10)


def test_baselines_are_registered_on_import():
    assert set(BASELINES) <= set(STRATEGIES)


def test_frontier_voxels_are_known_free_next_to_unobserved_space(band_map):
    ctx = SelectionContext(band_map, Pose([2.05, 1.25, 0.35]), R, ALPHA)
    found = frontiers(ctx)
    x = ctx.candidates.centres[found.which, 0]
    assert len(found.which) > 0 and set(np.round(x, 2)) <= {1.05, 2.95}
    assert np.allclose(found.gaze[x < 2], [-1, 0, 0]) and np.allclose(found.gaze[x > 2], [1, 0, 0])


@pytest.mark.parametrize("path", ["planned", "straight"])
@pytest.mark.parametrize("start, side", [(1.55, -1.0), (2.45, 1.0)])
def test_nearest_frontier_goes_to_the_nearest_frontier_and_looks_across_it(band_map, start, side, path):
    pose = Pose([start, 1.25, 0.35], yaw=-np.pi / 2)           # looking along the band, at neither
    vp = select_viewpoint(band_map, pose, R, ALPHA, params=ExploreParams(path=path), strategy="nearest-frontier")
    assert vp.position[0] == pytest.approx(1.05 if side < 0 else 2.95)
    # straight across, the shortest way: for the sensor, or (planned) for the base 0.1 m behind it
    assert vp.position[1] == pytest.approx(1.25 if path == "straight" else 1.35)
    assert vp.gaze @ [side, 0, 0] > 0.99 and vp.position[2] == pytest.approx(0.35)
    assert 0 < vp.utility <= 1 and vp.terms["rho"] >= 0.5


def test_nearest_frontier_searches_beyond_the_range(band_map):
    vp = select_viewpoint(band_map, Pose([2.05, 1.25, 0.35]), 0.5, ALPHA, strategy="nearest-frontier")
    assert vp is not None and vp.terms["distance_m"] > 0.5       # 0.9 m away, past r = 0.5 m


def test_nearest_frontier_ignores_teammates_views_but_not_their_bodies(band_map):
    pose = Pose([1.55, 1.25, 0.35])
    alone = select_viewpoint(band_map, pose, R, ALPHA, strategy="nearest-frontier")
    watcher = Teammate(Pose([2.05, 0.45, 0.35], yaw=2.6), R, ALPHA)        # watching that frontier
    same = select_viewpoint(band_map, pose, R, ALPHA, [watcher], strategy="nearest-frontier")
    assert np.allclose(same.position, alone.position) and np.allclose(same.gaze, alone.gaze)
    blocker = Teammate(Pose(alone.position, yaw=np.pi), R, ALPHA)          # standing on it
    other = select_viewpoint(band_map, pose, R, ALPHA, [blocker], strategy="nearest-frontier")
    # the base (0.1 m behind the sensor) comes no nearer the teammate than where it stands
    base, start = other.position[:2] - 0.1 * other.gaze[:2], pose.position[:2] - [0.1, 0.0]
    assert np.linalg.norm(base - alone.position[:2]) >= np.linalg.norm(start - alone.position[:2]) - 1e-9
    assert not np.allclose(other.position, alone.position)


def test_a_frontier_without_room_is_looked_at_from_behind(band_map):
    m = band_map.copy()
    # a box just across the frontier at x = 3: no room for the robot next to it
    box = [(x, y, z) for x in (3.05, 3.15) for y in (1.15, 1.25, 1.35) for z in (0.15, 0.25, 0.35)]
    for _ in range(3):
        m.integrate(np.array(box), [3.05, 1.25, 0.65])
    pose = Pose([2.35, 1.25, 0.35])
    ctx = rebuilt(SelectionContext(m, pose, R, ALPHA), whole_map=True)
    clearance = ctx.body.radius_m                            # the body and the standoff

    def number(position):
        return int(np.flatnonzero(np.all(np.isclose(ctx.candidates.centres, position), axis=1))[0])
    assert not reachable(ctx, [number([2.95, 1.05, 0.35])])[0][0]
    vp = select_viewpoint(m, pose, R, ALPHA, strategy="nearest-frontier")
    assert vp.gaze @ [1, 0, 0] > 0.99                             # across the frontier at x = 3
    assert vp.position[0] < 2.95                                  # from behind it
    assert np.linalg.norm(np.array(box)[:, :2] - vp.position[:2], axis=1).min() > clearance
    assert reachable(ctx, [number(vp.position)])[0][0]
    assert vp.terms["distance_m"] == pytest.approx(frontier_targets(ctx).distance.min())   # the nearest target


def test_coverage_reduction_falls_linearly_within_the_teammates_range():
    mates = [Teammate(Pose([0.0, 0.0, 0.35]), 2.0, ALPHA), Teammate(Pose([4.0, 0.0, 0.35]), 1.0, ALPHA)]
    t = np.array([[0.0, 0.0, 0.35], [1.0, 0.0, 0.35], [2.0, 0.0, 0.35], [3.5, 0.0, 0.35]])
    assert np.allclose(coverage_reduction(t, mates), [1.0, 0.5, 0.0, 0.5])
    assert np.allclose(coverage_reduction(t, []), 0.0)


def test_utility_reduction_avoids_targets_near_a_teammates_target(quadrant_map):
    pose = Pose([1.05, 1.05, 0.35], yaw=np.pi / 4)
    alone = select_viewpoint(quadrant_map, pose, R, ALPHA, strategy="utility-reduction")
    on_x = alone.gaze @ [1.0, 0, 0] > 0.99
    assert on_x or alone.gaze @ [0, 1.0, 0] > 0.99               # one of the two symmetric frontiers
    assert alone.terms["reduction"] == 0.0 and alone.terms["information"] > 0
    mate = Teammate(alone.pose, R, ALPHA)                         # has announced that target
    other = select_viewpoint(quadrant_map, pose, R, ALPHA, [mate], strategy="utility-reduction")
    assert abs(other.gaze @ alone.gaze) < 0.01                    # the other frontier
    assert np.linalg.norm(other.position - alone.position) > 0.5 * R
    assert other.terms["reduction"] < 0.5                         # far less covered by the teammate
    assert other.utility < alone.utility                          # a little farther: it pays for the detour


def test_utility_reduction_trades_information_against_travel(band_map):
    pose = Pose([1.75, 1.25, 0.35])
    near = select_viewpoint(band_map, pose, R, ALPHA, strategy="utility-reduction")
    assert near.position[0] == pytest.approx(1.05)               # 0.7 m away, not 1.2 m
    free = select_viewpoint(band_map, pose, R, ALPHA, params=ExploreParams(utility_cost_beta=0.0),
                            strategy="utility-reduction")
    assert free.terms["information"] >= near.terms["information"]


def test_coverage_looks_into_unobserved_space(half_map):
    vp = select_viewpoint(half_map, Pose([1.05, 1.25, 0.35], yaw=np.pi), R, ALPHA, strategy="coverage")
    assert vp.gaze @ [1.0, 0, 0] > 0.8                            # towards the unexplored half
    assert vp.terms["unobserved_voxels"] > 100 and vp.terms["lambda"] == 1.0
    assert 0 < vp.terms["coverage"] <= 1 and vp.utility > 0


def test_coverage_aims_at_its_views_unobserved_voxels_and_not_at_those_given_up_on(half_map):
    pose = Pose([1.05, 1.25, 0.35], yaw=np.pi)
    first = select_viewpoint(half_map, pose, R, ALPHA, strategy="coverage")
    assert len(first.targets) == first.terms["unobserved_voxels"] > 100   # what it counted, it aims at
    again = select_viewpoint(half_map, pose, R, ALPHA, strategy="coverage", ignore=set(first.targets.tolist()))
    assert again is None or not np.isin(again.targets, first.targets).any()
    assert again is None or not (np.allclose(again.position, first.position) and np.allclose(again.gaze, first.gaze))


def test_coverage_avoids_a_teammates_view(half_map):
    pose = Pose([1.05, 1.25, 0.35])
    alone = select_viewpoint(half_map, pose, R, ALPHA, strategy="coverage")
    mate = Teammate(alone.pose, R, ALPHA)                         # already looking there
    other = select_viewpoint(half_map, pose, R, ALPHA, [mate], strategy="coverage")
    assert other.terms["shared_unobserved_voxels"] < 0.5 * alone.terms["unobserved_voxels"]
    assert other.terms["lambda"] > 0.5
    assert not (np.allclose(other.position, alone.position) and np.allclose(other.gaze, alone.gaze))
    # the uncoordinated reading of the same view: nearly all of it is the teammate's
    ctx = SelectionContext(half_map, pose, R, ALPHA, [mate], search_radius=4.0)
    i = int(np.flatnonzero(np.all(ctx.candidates.index == alone.index, axis=1))[0])
    sums, _, counts = ctx.cone_sums(ctx.team_visible[None].astype(float), [i], gaze=alone.gaze[None])
    assert counts[0] > 100 and sums[0, 0] > 0.95 * counts[0]


@pytest.mark.parametrize("strategy", ["coverage", "information-rate"])
def test_the_uncoordinated_views_ignore_what_a_teammate_is_looking_at(half_map, strategy):
    pose = Pose([1.05, 1.25, 0.35])
    alone = select_viewpoint(half_map, pose, R, ALPHA, strategy=strategy)
    # the same body where it stands, looking at the view the strategy would take, or at nothing
    looking, blind = Teammate(alone.pose, R, ALPHA), Teammate(alone.pose, 0.05, ALPHA)
    picks = {mate.r: [select_viewpoint(half_map, pose, R, ALPHA, [mate], strategy=s)
                      for s in (strategy, f"{strategy}-uncoordinated")] for mate in (looking, blind)}
    (coordinated, uncoordinated), (coordinated_blind, uncoordinated_blind) = picks[R], picks[0.05]
    assert np.allclose(uncoordinated.position, uncoordinated_blind.position)
    assert np.allclose(uncoordinated.gaze, uncoordinated_blind.gaze)
    assert uncoordinated.terms["lambda"] == uncoordinated.terms["eta"] == 1.0
    assert coordinated.terms["lambda"] < coordinated_blind.terms["lambda"] or not (
        np.allclose(coordinated.position, coordinated_blind.position)
        and np.allclose(coordinated.gaze, coordinated_blind.gaze))


def test_information_gain_looks_into_unobserved_space_first(half_map):
    pose = Pose([1.05, 1.25, 0.35], yaw=np.pi)
    vp = select_viewpoint(half_map, pose, R, ALPHA, strategy="information-gain")
    assert vp.gaze @ [1.0, 0, 0] > 0.8                            # towards the unexplored half
    assert 0 < vp.terms["information"] <= 1 and vp.terms["lambda"] == 1.0 and vp.utility > 0
    cov = select_viewpoint(half_map, pose, R, ALPHA, strategy="coverage")
    assert vp.terms["information"] > cov.terms["coverage"]       # the observed voxels of the view count too


def test_information_gain_refines_where_coverage_has_nothing_left(explored_map, well_explored_map):
    pose = Pose([1.05, 1.05, 0.35])
    assert select_viewpoint(explored_map, pose, R, ALPHA, strategy="coverage") is None
    vp = select_viewpoint(explored_map, pose, R, ALPHA, strategy="information-gain")
    drop = explored_map.model.scan_information(128)
    once = drop[0, explored_map.model.rays_per_scan] / drop[0, 0]     # a voxel seen free by one scan
    assert vp is not None and 0.05 <= vp.terms["information"] <= once + 1e-9
    assert select_viewpoint(well_explored_map, pose, R, ALPHA, strategy="information-gain") is None
    refine = ExploreParams(information_min_share=0.0)             # while a view lowers the entropy at all
    vp = select_viewpoint(well_explored_map, pose, R, ALPHA, params=refine, strategy="information-gain")
    assert vp is not None and 0 < vp.terms["information"] < 0.05
    assert select_viewpoint(well_explored_map, pose, R, ALPHA, params=refine, strategy="coverage") is None


def test_information_rate_weighs_a_views_gain_against_the_time_to_get_there(band_map):
    pose = Pose([1.75, 1.25, 0.35])
    gain = select_viewpoint(band_map, pose, R, ALPHA, strategy="information-gain")
    rate = select_viewpoint(band_map, pose, R, ALPHA, strategy="information-rate")
    t = rate.terms
    drive = 1.0 + t["cost"] * R / ExploreParams().rate_distance_m        # a cycle's time, in acquisitions
    assert rate.utility == pytest.approx(t["information"] * t["lambda"] * t["rho"] * t["eta"] / drive)
    patient = select_viewpoint(band_map, pose, R, ALPHA, params=ExploreParams(rate_distance_m=1e6),
                               strategy="information-rate")
    assert np.allclose(patient.position, gain.position) and np.allclose(patient.gaze, gain.gaze)
    hasty = select_viewpoint(band_map, pose, R, ALPHA, params=ExploreParams(rate_distance_m=0.05),
                             strategy="information-rate")
    assert hasty.terms["cost"] < gain.terms["cost"] and hasty.terms["information"] < gain.terms["information"]


@pytest.mark.parametrize("strategy", ["coverage", "information-rate"])
def test_the_whole_map_search_skips_the_views_already_found_wanting_near_by(strategy, known_band_map, monkeypatch):
    from entromap.explore import baselines
    ctx = SelectionContext(known_band_map, Pose([2.05, 1.25, 0.35]), 0.5, ALPHA)   # N_Γ sees only the band
    gain, rate = (baselines.unobserved_gain, False) if strategy == "coverage" else (baselines.scan_gain, True)
    weighed = []           # the candidates (packed global indices) whose views each search weighs
    real = SelectionContext.cone_sums
    monkeypatch.setattr(SelectionContext, "cone_sums", lambda c, w, which=None, gaze=None, blocked=None:
                        weighed.append((id(c), set(pack_keys(c.candidates.index[which]).tolist())))
                        or real(c, w, which, gaze, blocked))
    near = rebuilt(ctx)
    assert baselines.best_view(near, gain, rate=rate) is None
    everywhere = baselines.best_view(rebuilt(ctx, whole_map=True), gain, rate=rate)
    del weighed[:]
    chosen = baselines.near_then_anywhere(ctx, gain, rate=rate)
    assert np.array_equal(chosen.position, everywhere.position) and np.array_equal(chosen.gaze, everywhere.gaze)
    assert chosen.utility == everywhere.utility and np.hypot(*(chosen.position[:2] - [2.05, 1.25])) > 0.5
    searches = {}          # each search's context, and what it weighed (best bound first: in parts)
    for c, keys in weighed:
        searches[c] = searches.get(c, set()) | keys
    near_keys, far_keys = searches.values()
    assert near_keys and not near_keys & far_keys                                # none weighed twice


def test_a_fan_leaves_out_only_the_candidates_no_way_reaches(monkeypatch):
    from entromap.explore import baselines
    from explore_maps import walled_room
    ctx = rebuilt(SelectionContext(walled_room(closed=True), Pose([0.55, 1.25, SENSOR_Z]), R, ALPHA), whole_map=True)
    near = ctx.may_reach()
    fan = baselines.view_fan(ctx)
    monkeypatch.setattr(SelectionContext, "may_reach", lambda c, which=None: np.ones(len(c._which(which)), bool))
    every = baselines.view_fan(ctx)
    beyond = ctx.candidates.centres[:, 0] > 2.6                    # past the wall, farther than any base goes
    assert beyond.any() and not near[beyond].any() and near[~beyond].any()
    assert all(np.array_equal(a, b) for a, b in zip(fan, every)) and np.all(ctx.candidates.centres[fan.which, 0] < 2.0)


def test_a_whole_map_search_reads_the_observed_box_grown_by_the_range_and_chooses_as_over_the_floor():
    from entromap.explore.baselines import best_view, unobserved_gain
    m = VoxelMap(EPS, 128, ((0, 0, 0), (12.0, 2.4, 0.7)))    # a long floor, explored where 1 < x < 3
    explore_columns(m, [(i, j) for i in range(10, 30) for j in range(24)])
    ctx = SelectionContext(m, Pose([2.05, 1.25, 0.35]), R, ALPHA)
    whole = rebuilt(ctx, whole_map=True)
    lo, hi = m.observed_box()
    reach = R / EPS + 2
    x = whole.candidates.index[:, 0]
    assert lo[0] - reach <= x.min() and x.max() < hi[0] + reach
    assert whole.shape[0] <= hi[0] - lo[0] + 4 * reach < m.grid.hi_index[0]     # not the floor's 120 columns
    floor = ctx.widened(whole.search_radius, whole.params)                    # candidates in all of Γ
    assert floor.shape[0] == 120 and len(floor.candidates.index) > 2 * len(whole.candidates.index)
    for gain, rate in ((unobserved_gain, False), (scan_gain, True)):
        a, b = best_view(whole, gain, rate=rate), best_view(floor, gain, rate=rate)
        assert np.array_equal(a.position, b.position) and np.array_equal(a.gaze, b.gaze) and a.utility == b.utility


def test_information_rate_refines_by_the_entropy_gradient_once_no_view_is_worth_it():
    m = VoxelMap(EPS, 128, ((0, 0, 0), (2.0, 2.0, 0.7)))
    explore_columns(m, [(i, j) for i in range(20) for j in range(20)], times=10)
    explore_columns(m, [(i, j) for i in range(10) for j in range(20)], times=10)   # one half twice as known
    pose = Pose([1.05, 1.05, 0.35])
    assert select_viewpoint(m, pose, R, ALPHA, strategy="information-gain") is None
    paper = select_viewpoint(m, pose, R, ALPHA, strategy="coordinated")
    at_once = ExploreParams(refine_near=False)
    rate = select_viewpoint(m, pose, R, ALPHA, params=at_once, strategy="information-rate")
    assert paper is not None and np.allclose(rate.position, paper.position) and np.allclose(rate.gaze, paper.gaze)
    assert rate.terms["gradient"] > 0 and rate.utility == pytest.approx(paper.utility)
    near = select_viewpoint(m, pose, R, ALPHA, strategy="information-rate")      # first, a near view's refinement
    assert "gradient" not in near.terms and 0 < near.terms["information"] < 0.05
    assert np.hypot(*(near.position[:2] - pose.position[:2])) <= R


def test_the_near_refinement_scores_none_of_the_views_the_near_search_scored(known_band_map, monkeypatch):
    from entromap.explore import baselines
    near = rebuilt(SelectionContext(known_band_map, Pose([2.05, 1.25, 0.35]), 0.5, ALPHA))   # sees only the band
    scored = []            # the views (candidate, gaze) each cone walk scores
    real = SelectionContext.cone_sums
    monkeypatch.setattr(SelectionContext, "cone_sums", lambda c, w, which=None, gaze=None, blocked=None:
                        scored.extend(zip(which.tolist(), map(tuple, gaze.tolist())))
                        or real(c, w, which, gaze, blocked))
    searched = []
    assert baselines.best_view(near, scan_gain, rate=True, keep=searched) is None and len(searched) == 1
    by_search, scored[:] = set(scored), []
    reused = baselines.near_refinement(near, searched, True)
    by_reuse, scored[:] = set(scored), []
    afresh = baselines.best_view(near, lambda c: scan_gain(c)._replace(least_share=0.0), rate=True)   # from scratch
    assert by_search and by_search & set(scored) and not by_search & by_reuse          # none scored twice
    assert reused.position.tobytes() == afresh.position.tobytes() and reused.gaze.tobytes() == afresh.gaze.tobytes()
    timeless = [{k: v for k, v in vp.terms.items() if k != "planning_ms"} for vp in (reused, afresh)]
    assert reused.utility == afresh.utility and timeless[0] == timeless[1] and 0 < reused.terms["information"] < 0.05
    assert baselines.near_refinement(near, [], True) is None       # the near search reached no view


@pytest.mark.parametrize("strategy", BASELINES)
def test_nothing_left_to_see_gives_none(well_explored_map, strategy):
    at_once = ExploreParams(refine_near=False)          # information-rate would still refine near views
    assert select_viewpoint(well_explored_map, Pose([1.05, 1.05, 0.35]), R, ALPHA, params=at_once,
                            strategy=strategy) is None
    blank = VoxelMap(EPS, 128, ((0, 0, 0), (2.0, 2.0, 0.7)))      # nothing known free: no frontier
    if not strategy.startswith(("coverage", "information")):
        assert select_viewpoint(blank, Pose([1.05, 1.05, 0.35]), R, ALPHA, strategy=strategy) is None


def test_unknown_strategy_error_lists_the_baselines(half_map):
    with pytest.raises(ValueError, match="unknown strategy 'frontier'") as err:
        select_viewpoint(half_map, Pose([1.05, 1.25, 0.35]), R, ALPHA, strategy="frontier")
    for name in BASELINES + ("coordinated", "uncoordinated"):
        assert repr(name) in str(err.value)
    from labsim.mission.config import MissionConfig
    with pytest.raises(ValueError, match=r"did you mean 'nearest-frontier'\?\) \(known: coordinated, coordinated-drop, "):
        MissionConfig(strategy="frontier")


def test_explicit_gazes_match_the_candidates_own(half_map):
    ctx = SelectionContext(half_map, Pose([1.05, 1.25, 0.35]), R, ALPHA)
    which = np.arange(0, len(ctx.candidates.index), 7)
    weights = ctx.entropy[None]
    a = ctx.cone_sums(weights, which)
    b = ctx.cone_sums(weights, which, gaze=3.0 * ctx.gaze[which])    # any length: directions only
    assert all(np.array_equal(u, v) for u, v in zip(a, b))
    with pytest.raises(ValueError, match="gaze must be a finite"):
        ctx.cone_sums(weights, which, gaze=ctx.gaze[which][:-1])
    with pytest.raises(ValueError, match="non-zero"):
        ctx.interference(a[1], which, gaze=np.zeros((len(which), 3)))


def test_search_radius_widens_the_candidates_not_the_views(half_map):
    pose = Pose([1.05, 1.25, 0.35])
    near, wide = SelectionContext(half_map, pose, 1.0, ALPHA), SelectionContext(half_map, pose, 1.0, ALPHA,
                                                                                search_radius=3.0)
    assert near.candidates.distance.max() <= 1.0 + 1e-9 < wide.candidates.distance.max() <= 3.0 + 1e-9
    assert wide.cone_table().max_length == near.cone_table().max_length
    with pytest.raises(ValueError, match="search_radius"):
        SelectionContext(half_map, pose, 1.0, ALPHA, search_radius=0.0)


@pytest.mark.parametrize("field, value", [
    ("utility_cost_beta", -1.0), ("coverage_gazes", 0), ("coverage_gazes", 2.5), ("standoff_m", -0.1),
    ("coverage_min_share", 1.0), ("coverage_min_share", float("nan")), ("information_min_share", -0.1),
    ("rate_distance_m", 0.0), ("refine_near", 1),
])
def test_baseline_parameters_are_checked(field, value):
    with pytest.raises(ValueError, match=field):
        ExploreParams(**{field: value})


def test_the_interference_ablation_reaches_the_view_scores():
    """``non_interference = False`` sets η to 1 for the view-scoring strategies (as for eq. 33), λ kept."""
    m, me = corridor_map(30), Pose([1.5, 0.6, SENSOR_Z])
    mate = Teammate(Pose([2.2, 0.6, SENSOR_Z], yaw=np.pi / 2), 0.05, 0.5)     # in the way of the frontier's views
    views = [score_views(rebuilt(context_through_teammates(m, me, 1.5, 0.5, [mate], ExploreParams(non_interference=on))), scan_gain)
             for on in (True, False)]
    assert views[0].eta.min() < 0.5 and np.all(views[1].eta == 1.0)
    np.testing.assert_array_equal(views[0].lam, views[1].lam)


def test_a_teammate_in_view_hides_what_lies_behind_it_instead_of_eta():
    from entromap.explore import baselines
    m = corridor_map(explored_to=20)                       # unobserved beyond x = 2 m
    mate = Teammate(Pose([2.4, 0.6, SENSOR_Z], 0.0), R, ALPHA)
    ctx = rebuilt(context_through_teammates(m, Pose([1.0, 0.6, SENSOR_Z], 0.0), R, ALPHA, [mate]))
    fan = baselines.view_fan(ctx)
    plain = baselines.score_fan(ctx, fan, scan_gain(ctx))
    hidden = baselines.score_fan(ctx, fan, baselines.occluded_scan_gain(ctx))
    alone = baselines.score_fan(ctx, fan, baselines.occluded_scan_gain(ctx), coordinate=False)
    _, flags, _ = ctx.cone_sums(np.stack([scan_gain(ctx).voxels]), fan.which, gaze=fan.gaze)
    seen = flags != 0
    assert seen.any() and (~seen).any() and np.all(hidden.eta == 1.0)
    far = np.linalg.norm(ctx.candidates.centres[fan.which] - mate.pose.position, axis=1) > R + 0.5
    assert far.any() and np.array_equal(hidden.share[far], plain.share[far])   # out of its reach: no change
    assert np.all(hidden.share <= plain.share) and np.any(hidden.share[seen] < plain.share[seen])
    assert np.any((plain.eta < 0.2) & (hidden.share > 0.5 * plain.share))      # η took far more than it hid
    assert np.array_equal(alone.share, baselines.score_fan(ctx, fan, scan_gain(ctx), coordinate=False).share)


@pytest.mark.parametrize("strategy", ["information-rate", "coverage"])
def test_a_baselines_view_aims_only_at_voxels_inside_the_cameras_fields(half_map, strategy):
    """The view-scoring baselines see the camera's frustum (ExploreParams.visible_region), not the
    wider cone of eq. (12): every voxel a view counts lies within the camera's horizontal and
    vertical half fields of its gaze (the gaze ring's step, 2.5°, aside)."""
    pose = Pose([1.05, 1.25, SENSOR_Z], yaw=np.pi)
    vp = select_viewpoint(half_map, pose, R, 0.8, strategy=strategy)
    body = RobotBody()
    apex = half_map.grid.centre(half_map.grid.index(vp.position[None]))[0]
    d = half_map.grid.centre(unpack_keys(vp.targets)) - apex
    ahead = d @ vp.gaze
    side = np.cross(vp.gaze, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    up = np.cross(side, vp.gaze)
    assert len(d) > 50 and np.all(ahead > 0)
    assert np.all(np.abs(d @ side) <= np.tan(body.horizontal_half_fov_rad + np.radians(2.5)) * ahead + 1e-9)
    assert np.all(np.abs(d @ up) <= np.tan(body.vertical_half_fov_rad + np.radians(2.5)) * ahead + 1e-9)
    assert np.abs(d @ up).max() > np.tan(np.radians(15)) * ahead[np.argmax(np.abs(d @ up))]    # the field's edge
