"""The map scorer: boundary layer, coverage error and calibration, occupancy within one voxel and strict."""
import numpy as np
import pytest

from entromap import VoxelMap
from entromap.sensor_model import SensorModel
from labsim.mission.metrics import MapScorer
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
    centres = m.grid.center(idx)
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
    assert len(m.occupied_centers()) == 1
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
