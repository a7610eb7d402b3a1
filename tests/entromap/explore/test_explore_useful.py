"""Useful-measurement selection U_k ⊆ V_k and the shared batch S_k = (x_k, U_k)."""
import numpy as np
import pytest

from entromap import VoxelMap
from entromap.explore import MeasurementBatch, select_useful

ORIGIN = np.array([0.55, 1.05, 0.35])


@pytest.fixture()
def known_left_map():
    """Rays towards -y from ORIGIN have been integrated 30 times; +y is unexplored."""
    m = VoxelMap(0.1, 128, ((0, 0, 0), (4.0, 2.0, 0.7)))
    known = np.array([[x, 0.05, 0.35] for x in np.arange(0.05, 2.0, 0.1)])
    for _ in range(30):
        m.integrate(known, ORIGIN)
    return m, known


def test_rays_into_unexplored_space_are_kept_and_rays_through_known_space_dropped(known_left_map):
    m, known = known_left_map
    fresh = np.array([[x, 1.95, 0.35] for x in np.arange(0.05, 2.0, 0.1)])
    batch = np.concatenate([known, fresh])
    before = m.copy()
    idx = select_useful(m, batch, ORIGIN)
    assert set(idx) == set(range(len(known), len(batch)))        # exactly the fresh rays
    gain = m.ray_information(batch, ORIGIN)
    assert np.all(np.diff(gain[idx]) <= 0)                        # best first
    assert m.entropy() == before.entropy() and len(m) == len(before)   # judging does not integrate


def test_cap_keeps_the_most_informative_rays(known_left_map):
    m, _ = known_left_map
    # Longer rays into the unexplored side cross more unknown voxels.
    fresh = np.array([[0.55, y, 0.35] for y in (1.25, 1.45, 1.65, 1.95)])
    idx = select_useful(m, fresh, ORIGIN, threshold_bits=0.0, max_points=2)
    assert idx.tolist() == [3, 2]
    assert select_useful(m, fresh, ORIGIN, max_points=0).size == 0
    assert select_useful(m, np.empty((0, 3)), ORIGIN).size == 0
    assert select_useful(m, fresh, ORIGIN, threshold_bits=1e6).size == 0


@pytest.mark.parametrize("kwargs, match", [
    ({"threshold_bits": -1.0}, "threshold_bits"), ({"threshold_bits": float("nan")}, "threshold_bits"),
    ({"max_points": -1}, "max_points"), ({"max_points": 2.5}, "max_points"),
    ({"points": np.zeros((3, 2))}, "points"), ({"origin": [0.0, np.inf, 0.0]}, "origin"),
])
def test_bad_input(known_left_map, kwargs, match):
    m, known = known_left_map
    args = {"points": known, "origin": ORIGIN}
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        select_useful(m, **args)


def test_batch_round_trips_through_bytes_at_float32_precision():
    rng = np.random.default_rng(0)
    pts = rng.uniform(-5, 5, size=(100, 3))
    batch = MeasurementBatch([1.0, 2.0, 0.35], pts)
    data = batch.to_bytes()
    assert len(data) == 33 + 12 * 100
    back = MeasurementBatch.from_bytes(data)
    assert np.array_equal(back.origin, batch.origin)
    assert np.allclose(back.points, pts, atol=5 * 2.0 ** -21) and len(back) == 100
    empty = MeasurementBatch.from_bytes(MeasurementBatch([0, 0, 0], np.empty((0, 3))).to_bytes())
    assert len(empty) == 0


@pytest.mark.parametrize("data, match", [
    (b"EMSK", "shorter"), (b"XXXX" + bytes(29), "magic"), (b"EMSK\x02" + bytes(28), "version"),
    (MeasurementBatch([0, 0, 0], np.zeros((2, 3))).to_bytes()[:-1], "expected"),
])
def test_foreign_or_truncated_bytes_are_rejected(data, match):
    with pytest.raises(ValueError, match=match):
        MeasurementBatch.from_bytes(data)


def test_batch_validates_its_fields():
    with pytest.raises(ValueError, match="MeasurementBatch.origin"):
        MeasurementBatch([0, 0], np.zeros((1, 3)))
    with pytest.raises(ValueError, match="MeasurementBatch.points"):
        MeasurementBatch([0, 0, 0], [[np.nan, 0, 0]])
