"""Branch and bound over views (entromap.explore.bound): the bounds hold, and the pruned search chooses
exactly what scoring every view does, on random maps."""
import numpy as np
import pytest

from entromap import VoxelMap
from entromap.explore import Pose, SelectionContext, Teammate
from entromap.explore import baselines
from entromap.explore.bound import best_first, box_sums, cone_bounds, summed_volume
from entromap.explore.cones import GazeRing, cone_sums, cone_table
from entromap.explore.trace import SelectionTrace

EPS, R, ALPHA = 0.1, 1.5, 0.5


def test_box_sums_are_the_sums_over_the_boxes_clipped_to_the_volume():
    rng = np.random.default_rng(0)
    w = rng.random((7, 5, 4))
    lo = rng.integers(-3, 8, (50, 3))
    hi = lo + rng.integers(0, 6, (50, 3))
    got = box_sums(summed_volume(w), lo, hi)
    want = [w[max(a, 0):max(b, 0), max(c, 0):max(d, 0), max(e, 0):max(f, 0)].sum()
            for (a, c, e), (b, d, f) in zip(lo, hi)]
    assert np.allclose(got, want)


def test_negative_weights_count_as_nothing_in_the_summed_volume():
    w = np.array([[[1.0, -2.0], [-1e-17, 3.0]]])
    assert box_sums(summed_volume(w), np.zeros((1, 3), int), np.array([[1, 2, 2]]))[0] == 4.0
    assert w[0, 0, 1] == -2.0                                   # the weights themselves are left as they are


@pytest.mark.parametrize("occlusion,block", [(False, 4), (True, 4), (True, 8)])
def test_cone_bounds_bound_every_cone_sum(occlusion, block):
    rng = np.random.default_rng(1)
    shape = (30, 30, 7)
    w = rng.random(shape) * (rng.random(shape) < 0.3)
    blocked = rng.random(shape) < 0.1 if occlusion else None
    ring = GazeRing(np.array([0.0, 0.0, -0.2]), np.array([0.98, 0.0, 0.0]), np.array([0.0, 0.98, 0.0]), 72)
    table = cone_table(ring, 12.0, ALPHA, with_ancestors=occlusion)
    origins = np.column_stack([rng.integers(-5, 35, 400), rng.integers(-5, 35, 400), rng.integers(0, 7, 400)])
    axes = rng.integers(0, 72, 400)
    sums = cone_sums(table, origins, axes, w[None], blocked=blocked)[0][:, 0]
    bounds = cone_bounds(table, summed_volume(w), origins, axes, block=block)
    assert np.all(bounds >= sums) and sums.max() > 0
    assert np.median(bounds[sums > 0] / sums[sums > 0]) < 6          # a bound, not the whole volume
    which = rng.integers(0, 400, 900)                                 # views picked from the apexes
    assert np.array_equal(cone_bounds(table, summed_volume(w), origins, np.tile(axes, 3)[:900], which=which),
                          cone_bounds(table, summed_volume(w), origins[which], np.tile(axes, 3)[:900]))


def test_best_first_finds_the_argmax_and_runner_up_of_all_the_values_ties_to_the_first():
    rng = np.random.default_rng(2)
    for trial in range(200):
        n = int(rng.integers(1, 600))
        values = np.round(rng.normal(0.2, 0.5, n), 1)                     # many ties
        values[rng.random(n) < 0.2] = -np.inf                             # views that cannot count
        bounds = np.where(rng.random(n) < 0.3, values, values + rng.random(n))
        seen = []
        got = best_first(bounds, lambda part: seen.append(len(part)) or values[part], places=2,
                         chunk=int(rng.integers(1, 40)))
        assert np.all((got == values) | (got == -np.inf))
        k = int(np.argmax(values))
        if values[k] > 0:
            assert int(np.argmax(got)) == k
            rest, mine = values.copy(), got.copy()
            rest[k] = mine[k] = -np.inf
            assert int(np.argmax(mine)) == int(np.argmax(rest)) and np.max(mine) == np.max(rest)
    assert sum(seen) < n                                                  # the last one pruned some


def test_a_search_that_finds_nothing_evaluates_every_view_of_a_positive_bound_in_doubling_parts():
    rng = np.random.default_rng(5)
    bounds = rng.uniform(-0.2, 1.0, 5000)
    parts = []
    got = best_first(bounds, lambda part: parts.append(len(part)) or np.full(len(part), -np.inf), chunk=100)
    assert np.all(got == -np.inf)
    assert sum(parts) >= np.sum(bounds > 0) and parts[:4] == [100, 200, 400, 800]
    values = np.full(5000, -np.inf)
    values[np.argsort(-bounds)[3000]] = 0.5 * bounds[np.argsort(-bounds)[3000]]   # one worth it, late
    parts.clear()
    got = best_first(bounds, lambda part: parts.append(len(part)) or values[part], chunk=100)
    assert int(np.argmax(got)) == int(np.argmax(values)) and parts[-1] == 100   # found: back to small parts


def random_map(rng) -> VoxelMap:
    """3 x 3 x 0.7 m seen by a few scans from random spots: rays of random lengths (their ends hit,
    covering voxels that hide what is behind them) and random boxes, seen a random number of times."""
    m = VoxelMap(EPS, 128, ((0, 0, 0), (3.0, 3.0, 0.7)))
    for _ in range(int(rng.integers(2, 6))):
        origin = np.array([*rng.uniform(0.2, 2.8, 2), 0.35])
        d = rng.normal(size=(1500, 3)) * [1.0, 1.0, 0.15]
        ends = origin + d / np.linalg.norm(d, axis=1, keepdims=True) * rng.uniform(0.3, 2.5, (1500, 1))
        corner = rng.uniform(0.0, 2.7, 2)
        box = np.column_stack([rng.uniform(*corner[[0]] + [0, 0.3], (300, 2)), rng.uniform(0.05, 0.5, 300)])
        box[:, 1] += corner[1] - corner[0]
        points = np.clip(np.vstack([ends, box]), 0.01, [2.99, 2.99, 0.69])
        for _ in range(int(rng.integers(1, 4))):
            m.integrate(points, origin)
    return m


def exhaustive(ctx, view_gain, coordinate, rate):
    """Every view scored (:func:`baselines.score_views`): the value, position and gaze of the argmax and
    the runner-up's value, or None when no value is positive."""
    views = baselines.score_views(ctx, view_gain, coordinate)
    if views is None:
        return None
    u = baselines.view_values(ctx, views, rate)
    k = int(np.argmax(u))
    if u[k] <= 0:
        return None
    rest = u.copy()
    rest[k] = -np.inf
    return u[k], ctx.candidates.centres[views.which[k]], views.gaze[k], rest.max()


@pytest.mark.parametrize("seed", range(6))
def test_the_pruned_search_chooses_as_scoring_every_view_does_on_random_maps(seed):
    rng = np.random.default_rng(seed)
    m = random_map(rng)
    mates = [Teammate(Pose([*rng.uniform(0.3, 2.7, 2), 0.35], rng.uniform(-np.pi, np.pi)), R, ALPHA)
             for _ in range(int(rng.integers(0, 3)))]
    pose = Pose([*rng.uniform(0.3, 2.7, 2), 0.35], rng.uniform(-np.pi, np.pi))
    gain, rate = [(baselines.unobserved_gain, False), (baselines.scan_gain, True)][seed % 2]
    coordinate, traced = seed % 3 != 0, seed % 4 < 2
    trace = SelectionTrace() if traced else None
    ctx = baselines.rebuilt(SelectionContext(m, pose, R, ALPHA, mates, trace=trace), whole_map=seed % 3 == 1)
    want = exhaustive(ctx, gain, coordinate, rate)
    got = baselines.best_view(ctx, gain, coordinate, rate)
    assert (got is None) == (want is None)
    if got is not None:
        assert got.utility == want[0]
        assert np.array_equal(got.position, want[1]) and np.allclose(got.gaze, want[2])
        if traced and np.isfinite(want[3]):
            trace.settle(got, "own")
            assert trace.runner_up.utility == want[3]


def test_a_fan_found_a_part_at_a_time_is_the_fan_found_at_once(monkeypatch):
    from explore_maps import walled_room
    ctx = baselines.rebuilt(SelectionContext(walled_room(), Pose([1.0, 1.2, 0.35], 0.0), R, ALPHA), whole_map=True)
    whole = baselines.view_fan(ctx)
    monkeypatch.setattr(baselines, "FAN_VIEWS", 100)
    parts = baselines.view_fan(ctx)
    assert len(whole.which) > 10 * baselines.FAN_VIEWS
    for a, b in zip(whole, parts):
        assert np.array_equal(a, b)


def test_the_coarse_bound_drops_only_views_below_the_least_share_before_their_ways_are_found():
    from explore_maps import walled_room
    ctx = baselines.rebuilt(SelectionContext(walled_room(), Pose([1.0, 1.2, 0.35], 0.0), R, ALPHA), whole_map=True)
    gain = baselines.scan_gain(ctx)
    every = baselines.view_fan(ctx)
    kept = baselines.view_fan(ctx, worth=baselines.worth_walking(ctx, gain, summed_volume(gain.voxels)))
    assert 0 < len(kept.which) < len(every.which)                      # some views of an observed room show little
    share = baselines.score_fan(ctx, every, gain, coordinate=False).share
    keys = set(zip(every.which.tolist(), every.look.tolist()))
    kept_keys = set(zip(kept.which.tolist(), kept.look.tolist()))
    assert kept_keys <= keys
    dropped = np.array([(w, k) not in kept_keys for w, k in zip(every.which.tolist(), every.look.tolist())])
    assert np.all(share[dropped] < gain.least_share) and np.any(share[~dropped] >= gain.least_share)
    near = baselines.rebuilt(SelectionContext(walled_room(), Pose([1.0, 1.2, 0.35], 0.0), R, ALPHA))
    refine = baselines.scan_gain(near)._replace(least_share=0.0)
    assert baselines.worth_walking(near, refine, summed_volume(refine.voxels)) is None   # nothing is below 0
