import threading
import time

import numpy as np

from entromap import VoxelMap
from entromap.map import Scan
from entromap.recent_scans import RecentScans
from entromap.sensor_model import SensorModel

BOUNDS = ((0, 0, 0), (2, 2, 1))
ORIGIN = np.array([0.05, 1.05, 0.35])
ENDS = np.array([[1.95, y, 0.35] for y in np.linspace(0.05, 1.95, 20)])


def test_a_batch_two_robots_receive_is_traced_once_and_integrates_alike():
    mine, theirs = VoxelMap(0.1, 128, BOUNDS), VoxelMap(0.1, 128, BOUNDS)
    mine.integrate(ENDS[:3], ORIGIN)                      # the maps differ: the scan does not depend on them
    a = mine.shared_scan(ENDS.copy(), ORIGIN.copy())
    b = theirs.shared_scan(ENDS.copy(), ORIGIN.copy())
    assert b is a
    alone = VoxelMap(0.1, 128, BOUNDS)
    alone.integrate(ENDS, ORIGIN)
    theirs.integrate_scan(b)
    assert np.array_equal(theirs.observed_keys(), alone.observed_keys())
    assert np.array_equal(theirs.observed_counts(), alone.observed_counts())


def test_other_rays_a_cut_another_range_grid_or_model_trace_afresh():
    m = VoxelMap(0.1, 128, BOUNDS)
    a = m.shared_scan(ENDS, ORIGIN)
    cut = np.zeros(len(ENDS), dtype=bool)
    cut[0] = True
    others = [m.shared_scan(ENDS[1:], ORIGIN), m.shared_scan(ENDS, ORIGIN + 0.01), m.shared_scan(ENDS, ORIGIN, cut=cut),
              m.shared_scan(ENDS, ORIGIN, max_range=1.0),
              VoxelMap(0.1, 128, ((0, 0, 0), (2, 2, 2))).shared_scan(ENDS, ORIGIN),
              VoxelMap(0.1, 128, BOUNDS, SensorModel(evidence="per-scan")).shared_scan(ENDS, ORIGIN)]
    assert all(s is not a for s in others)
    assert not np.array_equal(others[2].counts, a.counts)                  # the cut ray has no hit


def test_a_robots_own_batch_is_traced_and_not_kept():
    m = VoxelMap(0.1, 128, BOUNDS)
    own = m.scan(ENDS, ORIGIN)
    assert m.scan(ENDS, ORIGIN) is not own and m.shared_scan(ENDS, ORIGIN) is not own
    assert np.array_equal(m.shared_scan(ENDS, ORIGIN).keys, own.keys)


def scan_of(n: int) -> Scan:
    return Scan(np.arange(n, dtype=np.int64), np.zeros((n, 2), dtype=np.uint8), ())


def test_the_least_recently_used_scans_go_first_and_a_scan_beyond_the_budget_is_not_kept():
    recent = RecentScans(budget=3 * 10 * 10)                 # three scans of 10 voxels (10 bytes each)
    traced = []

    def get(key, n=10):
        return recent.get(key, lambda: traced.append(key) or scan_of(n))

    for key in "abc":
        get(key)
    get("a")                                                 # b is now the least recently used
    get("d")
    assert traced == ["a", "b", "c", "d"] and len(recent) == 3 and recent.held == 300
    get("a"), get("c"), get("d")
    assert traced == ["a", "b", "c", "d"]
    get("b")
    assert traced[-1] == "b" and len(recent) == 3
    big = get("e", n=31)                                     # 310 bytes: traced, not kept
    assert len(big.keys) == 31 and len(recent) == 3 and recent.held == 300
    get("e", n=31)
    assert traced.count("e") == 2


def test_threads_getting_at_once_keep_the_budget_and_the_count_of_bytes_held():
    recent = RecentScans(budget=40 * 10 * 10)

    def work(first):
        for i in range(2000):
            key = (first + i) % 97
            scan = recent.get(key, lambda: time.sleep(0) or scan_of(10 + key % 3))
            assert len(scan.keys) == 10 + key % 3

    threads = [threading.Thread(target=work, args=(7 * t,)) for t in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert 10 * 10 * len(recent) <= recent.held <= 12 * 10 * len(recent) and recent.held <= recent.budget

