"""The map scorer: boundary layer, coverage error and calibration, occupancy within one voxel and strict."""
import numpy as np
import pytest

from entromap import VoxelMap
from entromap.sensor_model import SensorModel
from labsim.mission.metrics import FreeVolumeTracker, MapScorer, team_metrics
from labsim.world import load_world

ORIGIN = np.array([0.45, 2.55, 0.25])
INTO_CRATE = np.array([[0.45, 3.85, 0.25]])     # crate_large spans y 3.75-4.15: ends one voxel deep


@pytest.fixture(scope="module")
def lab():
    spec = load_world("lab")
    return spec, MapScorer(spec, 0.1)


def lab_map(spec, evidence="per-ray"):
    return VoxelMap(0.1, 128, spec.bounds, SensorModel(evidence=evidence))


def test_boundary_layer_is_the_floor_and_wall_faces(lab):
    _, scorer = lab
    b, free = scorer.boundary, scorer.truth.free
    faces = np.zeros_like(b)
    faces[:, :, 0] = faces[0] = faces[-1] = faces[:, 0] = faces[:, -1] = True
    np.testing.assert_array_equal(b, faces & free)     # the floor and wall faces, where nothing stands
    assert b.sum() > 0.9 * faces.sum()


def test_coverage_error_and_calibration_match_per_voxel_lookups(lab):
    spec, scorer = lab
    m = lab_map(spec)
    for _ in range(3):
        m.integrate(INTO_CRATE, ORIGIN)
    m.integrate(np.array([[2.05, 2.05, 0.02]]), np.array([2.05, 1.05, 0.35]))   # a floor hit
    idx = m.observed_indices()
    centres = m.grid.centre(idx)
    expected, true = m.expected_coverage(centres), scorer.truth.coverage_at(centres)
    keep = idx[:, 2] > 0                         # the ray to the floor ends in the bottom layer
    assert 1 <= (~keep).sum() <= 3
    err, surface = np.abs(expected - true)[keep], true[keep] > 0
    assert surface.sum() >= 2 and true[keep].max() == 1.0          # the crate's face voxel and the one behind
    mae = scorer.coverage_mae(m)
    assert mae["surface_voxels"] == surface.sum() and mae["free_voxels"] == int((~surface).sum())
    assert mae["all"] == pytest.approx(err.mean())
    assert mae["surface"] == pytest.approx(err[surface].mean())
    assert mae["free"] == pytest.approx(err[~surface].mean())
    table = scorer.calibration(m)
    assert sum(b["voxels"] for b in table) == keep.sum()
    for b in table:
        if b["voxels"]:
            assert b["lo"] <= b["mean_expected"] < b["hi"]
    top = [b for b in table if b["voxels"] and b["mean_expected"] > 0.5]
    assert len(top) == 1 and top[0]["mean_true"] == 1.0        # three hits in the crate, fully covered


def test_score_excludes_the_boundary_layer_from_occupancy(lab):
    spec, scorer = lab
    m = lab_map(spec)
    for _ in range(3):                           # a voxel of the bottom layer, floor hits only
        m.integrate(np.array([[2.05, 2.05, 0.02]]), np.array([2.05, 1.05, 0.35]))
    assert len(m.occupied_centres()) == 1
    s = scorer.score(m)
    assert s["occupied_precision"] is None and s["occupied_precision_strict"] is None
    assert s["boundary_voxels"] == scorer.boundary.sum()
    m.integrate(INTO_CRATE, ORIGIN)
    m.integrate(INTO_CRATE, ORIGIN)
    s = scorer.score(m)
    assert s["occupied_precision"] == 1.0 and s["occupied_precision_strict"] == 1.0
    assert 0 < s["occupied_recall_strict"] < s["occupied_recall"] < 1
    assert s["calibration_error"] == pytest.approx(
        sum(b["voxels"] * abs(b["mean_expected"] - b["mean_true"]) for b in s["calibration"] if b["voxels"])
        / sum(b["voxels"] for b in s["calibration"]))


def test_more_evidence_lowers_the_free_space_error(lab):
    spec, scorer = lab
    rng = np.random.default_rng(2)
    origin = np.array([0.4, 2.8, 0.25])
    ends = np.column_stack([rng.uniform(0.15, 0.65, 300), np.full(300, 3.8), rng.uniform(0.15, 0.4, 300)])
    errors = {}
    for evidence in ("per-ray", "per-scan"):
        m = lab_map(spec, evidence)
        errors[evidence] = []
        for _ in range(5):                       # rays cross free space and end in the crate's face
            m.integrate(ends + rng.normal(scale=0.005, size=ends.shape), origin)
            errors[evidence].append(scorer.coverage_mae(m)["free"])
        assert np.all(np.diff(errors[evidence]) < 0)
    assert errors["per-ray"][-1] < errors["per-scan"][-1]


# -- known answers on a world small enough to count by hand ---------------------------------------------------
TINY = """
name = "tiny"
bounds = [[0.0, 0.0, 0.0], [1.0, 1.0, 0.5]]
[room]
wall_height = 1.2
wall_thickness = 0.1
[[objects]]
type = "box"
name = "block"                 # x 0.4-0.625, y 0.4-0.6, z 0-0.2
size = [0.225, 0.2, 0.2]
position = [0.5125, 0.5, 0.1]
[[starts]]
x = 0.25
y = 0.75
yaw = 0.0
"""
HITS = 3


def tiny_coverage(idx) -> np.ndarray:
    """The block's share of each voxel (i, j, k), by hand: 1 in x 4-5, a quarter in x 6 (0.6-0.625 m)."""
    i, j, k = np.asarray(idx).T
    inside = (j >= 4) & (j <= 5) & (k <= 1)
    return np.where(inside & (i >= 4) & (i <= 5), 1.0, np.where(inside & (i == 6), 0.25, 0.0))


def in_boundary(idx) -> np.ndarray:
    """The outer layer facing the walls and the floor (the top faces nothing), where the block is not."""
    i, j, k = np.asarray(idx).T
    return ((i == 0) | (i == 9) | (j == 0) | (j == 9) | (k == 0)) & (tiny_coverage(idx) == 0)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    path = tmp_path_factory.mktemp("world") / "tiny.toml"
    path.write_text(TINY)
    spec = load_world(path)
    return spec, MapScorer(spec, 0.1)


def rays(m, origin, end, n=HITS):
    m.integrate(np.repeat(np.array([end], dtype=float), n, axis=0), np.array(origin, dtype=float))


@pytest.fixture(scope="module")
def tiny_map(tiny):
    spec, _ = tiny
    m = VoxelMap(0.1, 128, spec.bounds)
    rays(m, (0.15, 0.45, 0.15), (0.45, 0.45, 0.15))      # into the block: voxel (4, 4, 1)
    rays(m, (0.15, 0.55, 0.15), (0.35, 0.55, 0.15))      # short of it by one voxel: (3, 5, 1)
    rays(m, (0.15, 0.85, 0.35), (0.85, 0.85, 0.35))      # into free space, far from anything: (8, 8, 3)
    rays(m, (0.85, 0.45, 0.15), (0.62, 0.45, 0.15))      # into the block's thin end, a quarter covered: (6, 4, 1)
    rays(m, (0.15, 0.25, 0.05), (0.85, 0.25, 0.05))      # along the floor layer, which is not scored: (8, 2, 0)
    occupied = {tuple(int(v) for v in i) for i in m.grid.index(m.occupied_centres())}
    assert occupied == {(4, 4, 1), (3, 5, 1), (8, 8, 3), (6, 4, 1), (8, 2, 0)}   # the premise: every end voxel
    return m


def test_tiny_world_scores_what_was_counted_by_hand(tiny):
    _, scorer = tiny
    assert scorer.boundary.sum() == 10 * 10 * 5 - 8 * 8 * 4 - 6      # the outer layer less the block's six
    assert scorer.truth.free.sum() == 500 - 12 and scorer.surface.sum() == 8
    np.testing.assert_array_equal(scorer.truth.coverage, tiny_coverage(np.argwhere(np.ones((10, 10, 5)))).reshape(10, 10, 5))


def test_occupancy_scores_count_near_misses_within_one_voxel_only(tiny, tiny_map):
    _, scorer = tiny
    s = scorer.score(tiny_map)
    # four scored: in the block, beside it, in its quarter-covered end; not the far one (the floor's is not scored)
    assert s["occupied_precision"] == pytest.approx(3 / 4)
    assert s["occupied_precision_strict"] == pytest.approx(1 / 4)    # in the block's fully covered part only
    assert s["occupied_recall"] == 1.0                              # every block voxel within one of (4, 4, 1)
    assert s["occupied_recall_strict"] == pytest.approx(1 / 8)
    assert s["boundary_voxels"] == 238


def test_coverage_error_and_shares_against_the_hand_counted_truth(tiny, tiny_map):
    _, scorer = tiny
    m = tiny_map
    idx = m.observed_indices()
    true = tiny_coverage(idx)
    scored = ~in_boundary(idx)
    assert 0 < (~scored).sum() and scored.sum() < len(idx)           # the floor ray lies in the boundary layer
    err = np.abs(m.expected_coverage(m.grid.centre(idx)) - true)[scored]
    surface = true[scored] > 0
    mae = scorer.coverage_mae(m)
    assert mae["surface_voxels"] == 2 and mae["free_voxels"] == scored.sum() - 2     # (4, 4, 1) and (6, 4, 1)
    assert mae["all"] == pytest.approx(err.mean(), rel=1e-12)
    assert mae["surface"] == pytest.approx(err[surface].mean(), rel=1e-12)
    assert mae["free"] == pytest.approx(err[~surface].mean(), rel=1e-12)
    s = scorer.score(m)
    assert s["observed_share"] == pytest.approx(len(idx) / 500)
    assert s["observed_free_share"] == pytest.approx((true == 0).sum() / 488)
    top = [b for b in s["calibration"] if b["voxels"] and b["lo"] >= 0.5]
    assert sum(b["voxels"] for b in top) == 4                        # the four scored occupied voxels
    assert sum(b["voxels"] * b["mean_true"] for b in top) == pytest.approx(1.0 + 0.25)


def test_free_volume_tracker_records_the_first_time_a_share_is_reached(tiny):
    spec, scorer = tiny
    m = VoxelMap(0.1, 128, spec.bounds)
    tracker = FreeVolumeTracker(scorer.truth.grid, scorer.truth.free, 0.06)
    tracker.update(m, 1.0)
    assert tracker.share(m) == 0.0 and tracker.reached_at is None
    for y in (0.15, 0.25, 0.35):                                 # three rows of 9 free voxels: 27 of 488
        rays(m, (0.15, y, 0.35), (0.95, y, 0.35), 1)
    tracker.update(m, 2.0)
    assert tracker.share(m) == pytest.approx(27 / 488) and tracker.reached_at is None
    rays(m, (0.15, 0.75, 0.35), (0.95, 0.75, 0.35), 1)           # 36 of 488 >= 6 %
    tracker.update(m, 3.0)
    rays(m, (0.15, 0.85, 0.35), (0.95, 0.85, 0.35), 1)
    tracker.update(m, 4.0)
    assert tracker.reached_at == 3.0                             # the first time, not the last


def test_team_metrics_overlap_and_workload_balance():
    # two robots that saw 100 and 50 voxels, 120 of them distinct: 30 seen twice
    out = team_metrics([100, 50], 120)
    assert out["observed_voxels"] == {"0": 100, "1": 50}
    assert out["overlap_rate"] == pytest.approx(150 / 120 - 1)
    assert out["workload_cv"] == pytest.approx(25 / 75)           # population std over the mean
    even = team_metrics([60, 60], 120)
    assert even["overlap_rate"] == 0.0 and even["workload_cv"] == 0.0
    assert team_metrics([0, 0], 0) == {"observed_voxels": {"0": 0, "1": 0}, "overlap_rate": 0.0, "workload_cv": 0.0}
