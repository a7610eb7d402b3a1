"""Kernels dealt to threads (ray information, lines of sight, cone sums): the same result on any
number of threads, and in a forked child."""
import multiprocessing as mp

import numpy as np
import pytest

from entromap import VoxelMap, cores
from entromap.explore.sight import blocking_distance, visible_counts

ORIGIN = np.array([1.0, 1.0, 0.3])


@pytest.fixture
def threads():
    """Set the threads for a test, and restore the machine's count after it."""
    before = cores.threads()
    yield cores.set_threads
    cores.set_threads(before)


def rays_and_map():
    rng = np.random.default_rng(3)
    m = VoxelMap(0.05, 128, ((0, 0, 0), (2.0, 2.0, 0.6)))
    ends = rng.uniform((0, 0, 0), (2.0, 2.0, 0.6), (2000, 3))
    m.integrate(ends[:1000], ORIGIN)
    return m, ends


@pytest.mark.parametrize("n", [2, 3])
def test_ray_information_is_the_same_on_any_number_of_threads(threads, n):
    m, ends = rays_and_map()
    threads(1)
    alone = m.ray_information(ends, ORIGIN)
    threads(n)
    assert np.array_equal(m.ray_information(ends, ORIGIN), alone)
    assert np.count_nonzero(alone) > len(alone) // 2     # most rays still have something to tell


def test_visible_counts_are_the_same_on_any_number_of_threads(threads):
    rng = np.random.default_rng(4)
    blocked = np.zeros((40, 40, 12), dtype=bool)
    blocked[20, 5:35, :] = True                       # a wall across the middle
    distance = blocking_distance(blocked)
    spots = np.column_stack([rng.uniform(0.1, 1.9, (101, 2)), np.full(101, 0.3)])
    targets = rng.uniform((0.0, 0.0, 0.0), (2.0, 2.0, 0.6), (300, 3))
    weights = np.sort(rng.uniform(0, 1, 300))[::-1].copy()
    args = (spots, targets, weights, distance, np.zeros(3), 0.05, 1.5, -0.4, 0.4, 1000, np.full(101, -np.inf))
    threads(1)
    counts, best = visible_counts(*args)
    threads(2)
    counts2, best2 = visible_counts(*args)
    assert np.array_equal(counts, counts2) and np.array_equal(best, best2)
    assert len(set(counts.tolist())) > 1              # the wall hides targets from some spots: counts differ


def _child_information(queue):
    m, ends = rays_and_map()
    queue.put(m.ray_information(ends, ORIGIN))


def test_a_forked_child_deals_its_own_kernels(threads):
    threads(2)
    m, ends = rays_and_map()
    here = m.ray_information(ends, ORIGIN)            # the parent's pool has started
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_child_information, args=(queue,))
    child.start()
    there = queue.get(timeout=60)                     # a child waiting on its parent's threads would hang
    child.join(timeout=60)
    assert child.exitcode == 0 and np.array_equal(there, here)


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_bad_thread_counts_are_refused(threads, bad):
    with pytest.raises(ValueError, match="threads must be an integer"):
        threads(bad)


def test_cone_sums_are_the_same_on_any_number_of_threads(threads):
    from entromap.explore import Pose, SelectionContext
    from explore_maps import EPS, explore_columns
    m = explore_columns(VoxelMap(EPS, 128, ((0, 0, 0), (4.0, 2.4, 0.7))),
                        [(i, j) for i in range(20) for j in range(24)])
    ctx = SelectionContext(m, Pose([1.05, 1.25, 0.35]), 1.5, 0.5, search_radius=3.0)
    which = np.arange(len(ctx.candidates.index))
    weights = np.stack([ctx.entropy, (~ctx.observed).astype(float)])
    threads(1)
    alone = ctx.cone_sums(weights, which)
    threads(2)
    assert all(np.array_equal(a, b) for a, b in zip(alone, ctx.cone_sums(weights, which)))
    assert len(set(alone[0][:, 1].tolist())) > 10        # views that see more or less of the unexplored half


def test_a_pool_of_workers_shares_the_cores_out():
    alone, crowd = cores.shared_among(1), cores.shared_among(2 * cores.CORES)
    assert alone["initializer"] is crowd["initializer"] is cores.set_threads
    assert alone["initargs"] == (cores.CORES,) and crowd["initargs"] == (1,)     # never fewer than one each
