"""Property tests (hypothesis) of VoxelMap.integrate and of the map loader.

integrate: random clouds, origins and bounds give the counts of an explicit reference
traversal written here independently of the compiled DDA (a voxel is crossed when the
segment spends positive length in its half-open box), and rejected input leaves the map
byte-identical. The loader: arbitrary bytes and mutated valid files give a ValueError with
a message and nothing else, within a stated memory.
"""
import io
import itertools
import tracemalloc
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from entromap import VoxelMap
from entromap.geometry import pack_keys
from entromap.sensor_model import SensorModel

EPS = 0.125                        # binary-exact voxels and coordinates: ties are exact, never near misses
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

coord = st.integers(-48, 48).map(lambda k: k / 64)           # [-0.75, 0.75] m on a 1/64 m lattice
point = st.tuples(coord, coord, coord)
bounds = st.one_of(st.none(), st.tuples(st.tuples(*[st.integers(-6, 0).map(lambda k: k * EPS)] * 3),
                                        st.tuples(*[st.integers(1, 6).map(lambda k: k * EPS)] * 3)))


def reference_scan(origin, ends, lo_idx=None, hi_idx=None) -> dict:
    """Voxel index -> class (1 free, 2 hit) of one scan, by testing every voxel of each ray's box."""
    o = np.asarray(origin, dtype=np.float64)
    out = {}
    for e in np.asarray(ends, dtype=np.float64):
        d = e - o
        if not d.any():
            continue                                  # a ray of no length measures nothing
        end_idx = tuple(np.floor(e / EPS).astype(int))
        ranges = [range(int(np.floor(min(o[a], e[a]) / EPS)) - 1, int(np.floor(max(o[a], e[a]) / EPS)) + 2)
                  for a in range(3)]
        for idx in itertools.product(*ranges):
            t0, t1 = 0.0, 1.0
            for a in range(3):
                if d[a] == 0.0:
                    if np.floor(o[a] / EPS) != idx[a]:
                        t0, t1 = 1.0, 0.0
                else:
                    ta, tb = sorted(((idx[a] * EPS - o[a]) / d[a], ((idx[a] + 1) * EPS - o[a]) / d[a]))
                    t0, t1 = max(t0, ta), min(t1, tb)
            if t1 - t0 > 1e-9 and idx != end_idx:
                out.setdefault(idx, 1)
        out[end_idx] = 2
    if lo_idx is not None:
        out = {k: c for k, c in out.items() if all(lo_idx[a] <= k[a] < hi_idx[a] for a in range(3))}
    return out


@pytest.mark.slow   # several seconds: the full suite runs it, the fast loop does not
@SETTINGS
@given(b=bounds, origin=point, scans=st.lists(st.lists(point, min_size=1, max_size=12), min_size=1, max_size=3))
def test_integrate_counts_equal_the_reference_traversal(b, origin, scans):
    m = VoxelMap(EPS, 16, b, SensorModel(evidence="per-scan"))      # the reference's one class per voxel and scan
    expected = {}
    lo, hi = (None, None) if b is None else (m.grid.lo_index, m.grid.hi_index)
    for ends in scans:
        m.integrate(np.array(ends, dtype=np.float64), origin)
        for idx, cls in reference_scan(origin, ends, lo, hi).items():
            h, f = expected.get(idx, (0, 0))
            expected[idx] = (h + (cls == 2), f + (cls == 1))
    got = {tuple(int(v) for v in idx): (int(h), int(f)) for idx, (h, f) in zip(m.observed_indices(), m.observed_counts())}
    assert got == expected


bad_points = st.one_of(
    st.lists(point, min_size=1, max_size=5).map(lambda p: np.array(p)[:, :2]),                  # wrong shape
    st.lists(point, min_size=1, max_size=5).map(lambda p: np.vstack([p, [np.nan, 0, 0]])),       # NaN
    st.lists(point, min_size=1, max_size=5).map(lambda p: np.vstack([p, [0, -np.inf, 0]])),      # inf
    st.lists(point, min_size=1, max_size=5).map(lambda p: np.vstack([p, [0, 0, 2.0 ** 20 * EPS]])),  # beyond keys
    st.just(np.array([["a", "b", "c"]])),
)


@SETTINGS
@given(b=bounds, origin=point, good=st.lists(point, min_size=1, max_size=10), bad=bad_points)
def test_rejected_input_leaves_the_map_byte_identical(b, origin, good, bad):
    m = VoxelMap(EPS, 16, b)
    m.integrate(np.array(good, dtype=np.float64), origin)
    before = (m.arrays()["keys"].tobytes(), m.arrays()["counts"].tobytes())
    with pytest.raises(ValueError):
        m.integrate(bad, origin)
    with pytest.raises(ValueError):
        m.integrate(np.array(good, dtype=np.float64), [0.0, np.nan, 0.0])
    assert (m.arrays()["keys"].tobytes(), m.arrays()["counts"].tobytes()) == before
    assert pack_keys(m.observed_indices()).tolist() == m.arrays()["keys"].tolist()


# -- the loader -------------------------------------------------------------------------------------------

LOAD_MEMORY_LIMIT = 32 * 2 ** 20
"""Peak bytes any load of these small files may allocate: a file's declared sizes are checked
against the archive before anything of that size is allocated."""


@pytest.fixture(scope="module")
def valid_file(tmp_path_factory):
    m = VoxelMap(0.1, 64, ((0, 0, 0), (1, 1, 0.5)))
    rng = np.random.default_rng(3)
    m.integrate(rng.uniform([0, 0, 0], [1, 1, 0.5], (200, 3)), [0.5, 0.5, 0.25])
    path = tmp_path_factory.mktemp("valid") / "map.npz"
    m.save(path)
    return path.read_bytes()


def _load_fails_cleanly(path, data: bytes) -> None:
    path.write_bytes(data)
    tracemalloc.start()
    try:
        try:
            VoxelMap.load(path)
        except ValueError as exc:
            assert str(exc).strip()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < LOAD_MEMORY_LIMIT


@SETTINGS
@given(data=st.one_of(st.binary(max_size=4096), st.binary(max_size=200).map(lambda b: b"PK\x03\x04" + b)))
def test_arbitrary_bytes_are_a_value_error(tmp_path, data):
    _load_fails_cleanly(tmp_path / "map.npz", data)


@SETTINGS
@given(flips=st.lists(st.tuples(st.integers(0, 10 ** 6), st.integers(0, 255)), min_size=1, max_size=8),
       cut=st.one_of(st.none(), st.integers(0, 10 ** 6)))
def test_mutated_valid_files_load_or_are_a_value_error(tmp_path, valid_file, flips, cut):
    data = bytearray(valid_file)
    for pos, byte in flips:
        data[pos % len(data)] = byte
    _load_fails_cleanly(tmp_path / "map.npz", bytes(data[:None if cut is None else cut % len(data)]))


@SETTINGS
@given(member=st.sampled_from(["header.npy", "keys.npy", "counts.npy"]),
       flips=st.lists(st.tuples(st.integers(0, 10 ** 5), st.integers(0, 255)), min_size=1, max_size=6),
       cut=st.one_of(st.none(), st.integers(0, 10 ** 5)))
def test_mutated_members_in_a_sound_archive_load_or_are_a_value_error(tmp_path, valid_file, member, flips, cut):
    """Mutations inside one member, rewritten with a correct CRC: the npy headers, JSON and arrays are hit."""
    out = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(valid_file)) as zin, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = bytearray(zin.read(info))
            if info.filename == member:
                for pos, byte in flips:
                    data[pos % len(data)] = byte
                data = data[:None if cut is None else cut % (len(data) + 1)]
            zout.writestr(info.filename, bytes(data))
    _load_fails_cleanly(tmp_path / "map.npz", out.getvalue())


SMALL_BOUNDS = ((-0.25, -0.25, -0.25), (0.25, 0.25, 0.25))
_INSIDE_KEYS = [int(k) for k in pack_keys(np.array(list(itertools.product(range(-2, 2), repeat=3))))]
_KEY_DTYPES = [np.int64, np.uint64, np.int32, np.uint16]


@st.composite
def voxel_stores(draw):
    """Keys and counts of any integer dtype: some a store of the map's, most not (beyond the packing
    range, out of order, outside the bounds, counts above the cap)."""
    dtype = draw(st.sampled_from(_KEY_DTYPES))
    info = np.iinfo(dtype)
    key = st.one_of(st.sampled_from([k for k in _INSIDE_KEYS if info.min <= k <= info.max] or [0]),
                    st.integers(int(info.min), int(info.max)), st.integers(2 ** 63 - 3, 2 ** 64 - 1).filter(
                        lambda k: k <= info.max))
    keys = draw(st.lists(key, max_size=6))
    if draw(st.booleans()):
        keys = sorted(set(keys))
    count = st.one_of(st.integers(0, 20), st.integers(0, 300))
    counts = draw(st.lists(st.tuples(count, count), min_size=len(keys),
                           max_size=len(keys)))
    return np.array(keys, dtype=dtype), np.array(counts, dtype=np.int64).reshape(-1, 2)


@SETTINGS
@given(store=voxel_stores(), bounded=st.booleans())
def test_from_arrays_round_trips_through_save_and_load_or_refuses(tmp_path, store, bounded):
    keys, counts = store
    try:
        m = VoxelMap.from_arrays(keys, counts, EPS, 16, SMALL_BOUNDS if bounded else None)
    except ValueError as exc:
        assert str(exc).strip()
        return
    m.save(tmp_path / "m.npz")
    back = VoxelMap.load(tmp_path / "m.npz")
    assert np.array_equal(back.arrays()["keys"], keys.astype(np.int64))
    assert np.array_equal(back.arrays()["counts"], counts)
