import numpy as np
import pytest

from entromap import VoxelMap
from entromap.entropy import voxel_entropy
from entromap.geometry import box_rows, pack_keys, unpack_keys
from entromap.sensor_model import FREE, HIT, SensorModel, bin_centres

ORIGIN = np.array([0.05, 0.05, 0.05])
END = np.array([[0.55, 0.05, 0.05]])


def bounded_map(**kw):
    return VoxelMap(0.1, 128, ((0, 0, 0), (1, 1, 1)), **kw)


def test_uniform_prior_is_seven_bits_per_voxel():
    m = bounded_map()
    assert m.entropy() == pytest.approx(1000 * 7.0)
    assert m.voxel_entropy(np.array([[0.5, 0.5, 0.5]]))[0] == pytest.approx(7.0)
    assert m.expected_coverage(np.array([[0.5, 0.5, 0.5]]))[0] == 0.5
    assert len(m) == 0


def test_single_ray_lowers_entropy_along_it_and_raises_coverage_at_end():
    m = bounded_map()
    m.integrate(END, ORIGIN)
    crossed = np.array([[x, 0.05, 0.05] for x in (0.05, 0.15, 0.25, 0.35, 0.45)])
    assert np.all(m.voxel_entropy(crossed) < 7.0)
    assert np.all(m.expected_coverage(crossed) < 0.5)
    assert m.expected_coverage(END)[0] > 0.5
    assert m.voxel_entropy(END)[0] < 7.0
    assert m.voxel_entropy(np.array([[0.95, 0.95, 0.95]]))[0] == pytest.approx(7.0)
    assert m.entropy() < 7000.0
    assert len(m) == 6


def test_repeated_hits_converge():
    m = bounded_map()
    cov, ent = [], []
    for _ in range(60):
        m.integrate(END, ORIGIN)
        cov.append(m.expected_coverage(END)[0])
        ent.append(m.voxel_entropy(END)[0])
    assert np.all(np.diff(ent) < 0) and ent[-1] < 3.0
    assert np.all(np.diff(cov) > 0) and cov[-1] > 0.95


def test_stored_entropy_equals_explicit_histogram():
    """Sequential Bayes on an explicit 128-bin float histogram gives the same H and E[C]."""
    model = SensorModel()
    m = VoxelMap(0.1, 128, ((0, 0, 0), (2, 1, 1)), model=model)
    rng = np.random.default_rng(3)
    target = np.array([[1.05, 0.55, 0.55]])
    hist = np.full(128, 1 / 128)
    for _ in range(40):
        # from the left the ray ends in the target (hit); from beyond, it passes it (free)
        if rng.random() < 0.4:
            m.integrate(target, np.array([0.05, 0.55, 0.55]))
            hist *= model.likelihood(HIT, 128)
        else:
            m.integrate(np.array([[1.95, 0.55, 0.55]]), np.array([0.05, 0.55, 0.55]))
            hist *= model.likelihood(FREE, 128)
        hist /= hist.sum()
        assert m.voxel_entropy(target)[0] == pytest.approx(voxel_entropy(hist), abs=1e-9)
        assert m.expected_coverage(target)[0] == pytest.approx(hist @ bin_centres(128), abs=1e-12)
        np.testing.assert_allclose(m.histogram(target)[0], hist, atol=1e-12)


def test_counts_clamp_keeps_coverage_estimate():
    m = VoxelMap(0.1, 128, None, model=SensorModel(count_cap=20))
    for _ in range(50):
        m.integrate(END, ORIGIN)
    assert m.expected_coverage(END)[0] > 0.9
    assert m.voxel_entropy(END)[0] > 0.0


def test_scans_integrated_together_leave_the_map_scan_by_scan_would_clamps_included():
    model = SensorModel(count_cap=20)
    rng = np.random.default_rng(3)
    one_by_one, together = (VoxelMap(0.1, 128, ((0, 0, 0), (1, 1, 1)), model=model) for _ in range(2))
    for _ in range(3):           # the counts of the voxels every scan crosses pass the cap, and are halved
        ends = rng.uniform(0.3, 0.95, (40, 3))
        scans = [together.scan(ends[k::4], ORIGIN, cut=rng.random(10) < 0.3) for k in range(4)]
        for scan in scans:
            one_by_one.integrate_scan(scan)
        together.integrate_scans(scans)
    assert one_by_one.observed_counts().max() >= 10
    np.testing.assert_array_equal(together.observed_keys(), one_by_one.observed_keys())
    np.testing.assert_array_equal(together.observed_counts(), one_by_one.observed_counts())
    assert together.entropy() == one_by_one.entropy()
    other = VoxelMap(0.2, 128, ((0, 0, 0), (1, 1, 1)), model=model)
    with pytest.raises(ValueError, match="another grid"):
        other.integrate_scans(scans)
    assert len(other) == 0


def test_unbounded_entropy_counts_observed_voxels():
    m = VoxelMap(0.1)
    assert m.entropy() == 0.0
    m.integrate(END, ORIGIN)
    assert len(m) == 6
    assert m.entropy() == pytest.approx(np.sum(m.voxel_entropy(np.array([[x, 0.05, 0.05] for x in np.arange(6) / 10 + 0.05]))))


def test_occupied_centres_and_dense_views():
    m = bounded_map()
    for _ in range(3):
        m.integrate(END, ORIGIN)
    np.testing.assert_allclose(m.occupied_centres(), END)
    h = m.dense_entropy(m.grid.lo_index, m.grid.hi_index)
    c = m.dense_expected_coverage(m.grid.lo_index, m.grid.hi_index)
    obs = m.dense_observed(m.grid.lo_index, m.grid.hi_index)
    assert h.shape == (10, 10, 10) and obs.sum() == 6
    assert h.sum() == pytest.approx(m.entropy())
    assert c[5, 0, 0] > 0.5 and c[2, 0, 0] < 0.5 and c[9, 9, 9] == 0.5


def test_dense_boxes_and_counts_within_a_mask_read_the_stored_voxels_by_key():
    m = bounded_map()
    rng = np.random.default_rng(1)
    for _ in range(5):
        m.integrate(rng.uniform(0.01, 0.99, (200, 3)), rng.uniform(0.2, 0.8, 3))
    idx = m.observed_indices()
    lo, hi = np.array([3, 1, 2]), np.array([8, 9, 7])
    inside = np.all((idx >= lo) & (idx < hi), axis=1)
    information = m.model.scan_information(m.bins)[m.observed_counts()[:, 0], m.observed_counts()[:, 1]]
    for dense, stored, fill in ((m.dense_entropy, m.observed_entropies(), np.log2(m.bins)),
                                (m.dense_expected_coverage, m.observed_coverage(), 0.5),
                                (m.dense_scan_information, information, m.model.scan_information(m.bins)[0, 0]),
                                (m.dense_covered, m.observed_covered(), False),
                                (m.dense_observed, np.ones(len(m), dtype=bool), False)):
        want = np.full(tuple(hi - lo), fill, dtype=stored.dtype)
        want[tuple((idx[inside] - lo).T)] = stored[inside]
        assert np.array_equal(dense(lo, hi), want), dense.__name__
    assert 0 < inside.sum() < len(m) and 0 < m.observed_covered()[inside].sum() < inside.sum()
    mask = rng.random(tuple(hi - lo)) < 0.5
    assert m.count_within(mask, lo) == int(mask[tuple((idx[inside] - lo).T)].sum())


@pytest.mark.parametrize("lo, hi", [([-3, -2, 0], [4, 5, 2]), ([-9, -9, -9], [9, 9, 9]), ([5, 5, 0], [7, 6, 1]),
                                     ([20, 0, 0], [22, 3, 3])])
def test_box_rows_hold_exactly_the_stored_voxels_of_the_box_columns(lo, hi):
    rng = np.random.default_rng(2)
    idx = np.unique(rng.integers(-8, 8, (400, 3)), axis=0)
    keys = np.sort(pack_keys(idx))
    starts, stops = box_rows(keys, np.array(lo), np.array(hi))
    picked = np.concatenate([np.arange(a, b) for a, b in zip(starts, stops)] + [np.zeros(0, dtype=np.int64)])
    xy = unpack_keys(keys)[:, :2]
    want = np.flatnonzero(np.all((xy >= lo[:2]) & (xy < hi[:2]), axis=1))
    assert len(starts) == hi[0] - lo[0] and np.array_equal(np.sort(picked), want)


def test_ray_information_matches_actual_entropy_drop():
    m = bounded_map()
    for _ in range(40):
        m.integrate(END, ORIGIN)
    rays = np.array([[0.55, 0.05, 0.05], [0.55, 0.55, 0.55], [0.05, 0.95, 0.05]])
    info = m.ray_information(rays, ORIGIN)
    for ray, bits in zip(rays, info):
        trial = m.copy()
        before = trial.entropy()
        trial.integrate(ray[None], ORIGIN)
        assert bits == pytest.approx(before - trial.entropy(), abs=1e-9)
    assert info[1] > 2 * info[0]       # a ray into unknown space carries more than one through known space


@pytest.mark.parametrize("points, origin, message", [
    (np.array([[np.nan, 0, 0]]), ORIGIN, "NaN"),
    (np.array([[np.inf, 0, 0]]), ORIGIN, "NaN or inf"),
    (np.zeros((4, 2)), ORIGIN, "shape"),
    (np.array([["a", "b", "c"]]), ORIGIN, "dtype"),
    (END, np.array([0, np.nan, 0]), "origin"),
    (END, np.zeros(2), "origin"),
])
def test_bad_input_raises_and_leaves_map_unchanged(points, origin, message):
    m = bounded_map()
    m.integrate(END, ORIGIN)
    before = (m.arrays()["keys"].copy(), m.arrays()["counts"].copy())
    with pytest.raises(ValueError, match=message):
        m.integrate(points, origin)
    np.testing.assert_array_equal(m.arrays()["keys"], before[0])
    np.testing.assert_array_equal(m.arrays()["counts"], before[1])


@pytest.mark.parametrize("cut", [np.array([True, False]), np.array([1]), np.array([[True]])])
def test_a_cut_flag_per_ray_is_required_and_a_wrong_one_leaves_the_map_unchanged(cut):
    m = bounded_map()
    m.integrate(END, ORIGIN)
    before = m.arrays()["counts"].copy()
    with pytest.raises(ValueError, match="cut must be 1 bools"):
        m.integrate(END, ORIGIN, cut=cut)
    np.testing.assert_array_equal(m.arrays()["counts"], before)


@pytest.mark.parametrize("kwargs", [dict(voxel_size=0), dict(voxel_size=-0.1), dict(voxel_size=float("nan")),
                                    dict(bins=1), dict(bounds=((0, 0, 0), (1, 0, 1))), dict(bounds=((0, 0), (1, 1)))])
def test_bad_construction_raises(kwargs):
    with pytest.raises(ValueError):
        VoxelMap(**{"voxel_size": 0.1, **kwargs})


def test_bad_max_range_raises():
    m = bounded_map()
    with pytest.raises(ValueError, match="max_range"):
        m.integrate(END, ORIGIN, max_range=0)
    assert len(m) == 0


# -- voxel indices beyond the 21-bit keys are refused, the map untouched ----------

REACH = 2 ** 20 * 0.1      # metres per axis an index reaches at 0.1 m voxels


@pytest.mark.parametrize("bounds, points, origin", [
    (None, [[0.0, 0.0, 209_715.3]], [0.0, 0.0, 0.0]),             # wrapped onto voxel (0, 1, 0) as landed
    (None, [[0.5, 0.5, 0.5], [-REACH - 0.05, 0.0, 0.0]], [0.0, 0.0, 0.0]),
    (None, [[REACH, 0.0, 0.0]], [0.0, 0.0, 0.0]),                 # index 2**20 is one past the last
    (None, [[0.5, 0.5, 0.5]], [0.0, 3 * REACH, 0.0]),             # the origin too
    (((0, 0, 0), (2, 2, 1)), [[1.0, 1.0, 0.5], [1e300, 0.0, 0.0]], [0.1, 0.1, 0.1]),   # dropped with a warning
], ids=["z 209715 m", "-x beyond", "x at 2**20", "origin", "bounded 1e300"])
def test_points_beyond_the_keys_reach_are_rejected_and_the_map_is_unchanged(bounds, points, origin):
    m = VoxelMap(0.1, 32, bounds)
    m.integrate([[0.55, 0.45, 0.35], [1.2, 0.3, 0.4]], [0.05, 0.05, 0.05])
    before = (m.arrays()["keys"].tobytes(), m.arrays()["counts"].tobytes())
    for call in (m.integrate, m.scan, m.ray_information):
        with pytest.raises(ValueError, match="beyond the map's reach"):
            call(points, origin)
    assert (m.arrays()["keys"].tobytes(), m.arrays()["counts"].tobytes()) == before
    if np.abs(points).max() >= REACH:      # queries of the voxel under a point are refused alike
        with pytest.raises(ValueError, match="beyond the map's reach"):
            m.expected_coverage(points)


def test_the_observed_box_bounds_the_stored_voxels_tightly():
    m = VoxelMap(0.1, 32)
    assert m.observed_box() is None
    m.integrate([[1.05, -0.35, 0.25], [-0.45, 0.85, -0.15]], [0.35, 0.25, 0.05])
    lo, hi = m.observed_box()
    idx = m.observed_indices()
    assert np.array_equal(lo, idx.min(axis=0)) and np.array_equal(hi, idx.max(axis=0) + 1)
    assert np.array_equal(lo, [-5, -4, -2]) and np.array_equal(hi, [11, 9, 3])


def test_points_just_inside_the_reach_are_mapped_where_they_are():
    m = VoxelMap(0.1, 32)
    far = REACH - 0.05
    m.integrate([[far, 0.0, 0.0]], [far - 0.3, 0.0, 0.0])
    assert m.observed_indices()[:, 0].max() == 2 ** 20 - 1
    assert m.expected_coverage([[far, 0.0, 0.0]])[0] > 0.5


@pytest.mark.parametrize("bins", [0, 1, 1025, 100_000, 2.5, True])
def test_bins_outside_2_to_1024_are_refused(bins):
    with pytest.raises(ValueError, match=r"bins must be an integer in \[2, 1024\]"):
        VoxelMap(0.1, bins)


def test_arrays_round_trip_through_from_arrays_and_are_read_only():
    m = bounded_map()
    m.integrate(np.array([[0.55, 0.05, 0.05], [0.55, 0.55, 0.35]]), ORIGIN)
    store = m.arrays()
    assert store["keys"].dtype == np.int64 and store["counts"].dtype == np.uint16
    assert store["counts"].shape == (len(m), 2) and np.all(np.diff(store["keys"]) > 0)
    with pytest.raises(ValueError):
        store["counts"][0, 0] = 9
    # any integer dtype is taken, and the store is copied
    back = VoxelMap.from_arrays(store["keys"].astype(np.uint64), store["counts"].astype(np.int32),
                                0.1, 128, ((0, 0, 0), (1, 1, 1)), m.model)
    np.testing.assert_array_equal(back.observed_indices(), m.observed_indices())
    np.testing.assert_array_equal(back.observed_coverage(), m.observed_coverage())
    assert back.entropy() == m.entropy()
    assert not np.shares_memory(back.arrays()["counts"], store["counts"])


@pytest.mark.parametrize("change, message", [
    (lambda k, c: (k[::-1], c), "not unique, sorted"),
    (lambda k, c: (np.concatenate([k, [k[-1] + 10 ** 9]]), np.vstack([c, [[1, 0]]])), "outside the map's bounds"),
    (lambda k, c: (k, c[:-1]), "expected"),
    (lambda k, c: (k.astype(float), c), "integer"),
    (lambda k, c: (k, c.astype(np.int64) - 1), "negative or exceed"),
    (lambda k, c: (k, np.full_like(c, 4)), "count_cap 3"),
])
def test_from_arrays_refuses_what_is_not_a_voxel_store(change, message):
    m = bounded_map()
    m.integrate(np.array([[0.55, 0.05, 0.05], [0.55, 0.55, 0.35]]), ORIGIN)
    keys, counts = change(m.arrays()["keys"], m.arrays()["counts"])
    with pytest.raises(ValueError, match=message):
        VoxelMap.from_arrays(keys, counts, 0.1, 128, ((0, 0, 0), (1, 1, 1)), SensorModel(count_cap=3))


def test_holds_tells_the_stored_keys():
    from entromap.geometry import pack_keys
    m = bounded_map()
    keys = pack_keys([[0, 0, 0], [5, 0, 0], [9, 9, 9]])
    assert not m.holds(keys).any()
    m.integrate(END, ORIGIN)
    assert m.holds(keys).tolist() == [True, True, False]
