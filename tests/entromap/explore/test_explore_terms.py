"""Eqs. (29)-(33) on hand-computed cases, and ρ on a real map with a wall and a teammate."""
import numpy as np
import pytest

from entromap import VoxelMap
from entromap.explore import ExploreParams, Pose, SelectionContext, Teammate, utility
from entromap.explore.cost import cost_factor
from entromap.explore.interference import non_interference
from entromap.explore.nonredundancy import non_redundancy
from entromap.explore.reachability import reachability, swept_maxima
from entromap.explore.team import body_mask, body_layers
from entromap.geometry import VoxelGrid

from explore_maps import explore_columns


def test_non_redundancy_is_one_without_overlap_and_decays_with_xi():
    assert np.allclose(non_redundancy([0.0, 500.0, 1000.0], 500.0), [1.0, np.exp(-1), np.exp(-2)])


def test_cost_is_distance_over_range():
    assert np.allclose(cost_factor([0.0, 1.0, 2.0], 2.0), [0.0, 0.5, 1.0])


def test_utility_of_eq_33():
    assert utility([0.5], [0.5], [0.8], [1.0], [0.5], 0.1) == pytest.approx([0.5 * 0.5 * 0.8 - 0.05])


def test_reachability_is_the_clearest_margin_or_zero_through_a_teammate():
    assert np.allclose(reachability([0.3, 0.0, 1.0, 0.3], [False, False, False, True]), [0.7, 1.0, 0.0, 0.0])


def test_swept_maxima_on_a_small_box():
    cov = np.full((9, 5, 3), 0.1)
    cov[3, 1, 1] = 0.9                       # an obstacle 1 voxel off the path along j = 2.5
    cov[5, 2, 0] = 0.8                       # on the path, but below the body's lowest layer
    bits = np.zeros((9, 5, 3), dtype=np.int64)
    bits[7, 3, 1] = 0b100
    start = np.array([1.5, 2.5])
    # A body of radius 0.9 voxel passes the obstacle; one of radius 1 sweeps it.
    c1, b1 = swept_maxima(cov, bits, start, [[6.5, 2.5]], [2], 0.9, 1)
    c2, b2 = swept_maxima(cov, bits, start, [[6.5, 2.5]], [2], 1.0, 1)
    assert c1[0] == pytest.approx(0.1) and c2[0] == pytest.approx(0.9) and b1[0] == b2[0] == 0
    # the teammate bit at (7, 3) is 1 voxel from the end of a path to (6.5, 3.5)
    _, b3 = swept_maxima(cov, bits, start, [[6.5, 3.5]], [2], 1.0, 1)
    assert b3[0] == 0b100
    # a body reaching out of the box (the mapped volume) is blocked
    c4, _ = swept_maxima(cov, bits, start, [[6.5, 4.5]], [2], 1.0, 1)
    assert c4[0] == 1.0
    # a body whose top is below its lowest obstructing layer sweeps nothing
    c5, _ = swept_maxima(cov, bits, start, [[6.5, 2.5]], [0], 1.0, 1)
    assert c5[0] == 0.0


def test_non_interference_is_the_distance_from_the_line_of_sight_over_r():
    gaze = np.array([[1.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0]])
    centres = np.zeros((3, 3))
    mates = np.array([[1.0, 0.5, 0.0], [1.0, -0.2, 0.0]])
    eta = non_interference(gaze, centres, mates, np.array([0b01, 0b11, 0b00]), 2.0)
    assert np.allclose(eta, [0.25, 0.1, 1.0])
    assert np.allclose(non_interference(gaze, centres, np.empty((0, 3)), np.zeros(3, dtype=np.int64), 2.0), 1)


def test_body_of_a_teammate_is_a_cylinder_from_the_floor_to_its_sensor():
    grid = VoxelGrid(0.1, ((0, 0, 0), (1, 1, 0.7)))
    mask = body_mask(grid, grid.lo_index, grid.hi_index, [0.5, 0.5, 0.33], 0.2, 0.0)
    assert set(np.flatnonzero(mask.any(axis=(0, 1)))) == {0, 1, 2, 3}     # up to the sensor's voxel
    col = mask[:, :, 0]
    assert col[5, 5] and col[3, 5] and not col[3, 3] and col.sum() == 12  # centres within 0.2 m
    assert body_layers(grid, 0.1, 0.35) == (1, 3)                           # clearance skips layer 0


@pytest.fixture(scope="module")
def walled_map():
    """4 x 2 x 0.7 m, explored free everywhere (20 times), with a wall at x in [2, 2.1) seen 20 times.

    The wall is seen face on (rays along x, as many per voxel and scan as the sensor model
    counts), so no ray grazes a wall voxel it does not end in: per-ray evidence would count
    such a ray as free evidence there.
    """
    m = VoxelMap(0.1, 128, ((0, 0, 0), (4.0, 2.0, 0.7)))
    explore_columns(m, [(i, j) for i in range(40) for j in range(20)], times=1)
    wall = np.array([[2.05, (j + 0.5) * 0.1, z] for j in range(20) for z in (0.15, 0.25, 0.35, 0.45, 0.55)])
    for _ in range(20):
        for p in wall:
            m.integrate(np.repeat(p[None], m.model.rays_per_scan, axis=0), [1.0, p[1], p[2]])
    return m


def _rho_to(ctx, target, teammates=True):
    i = int(np.flatnonzero(np.all(np.isclose(ctx.candidates.centres, target), axis=1))[0])
    return ctx.reachability([i], teammates=teammates)[0]


def test_reachability_is_near_zero_behind_a_wall_and_zero_through_a_teammate(walled_map):
    m = walled_map
    pose = Pose([1.05, 1.05, 0.35])
    seen_once = 1 - m.expected_coverage([[0.15, 0.15, 0.35]])[0]     # free evidence from one ray
    ctx = SelectionContext(m, pose, 2.0, 0.5, [], ExploreParams(standoff_m=0.0, path="straight"))
    assert _rho_to(ctx, [1.55, 1.05, 0.35]) == pytest.approx(seen_once)
    behind = _rho_to(ctx, [2.85, 1.05, 0.35])
    assert behind <= 1 - m.expected_coverage([[2.05, 1.05, 0.35]])[0] + 1e-12 and behind < 0.1
    mate = Teammate(Pose([1.05, 1.55, 0.35]), 2.0, 0.5, 0.205)
    ctx = SelectionContext(m, pose, 2.0, 0.5, [mate], ExploreParams(standoff_m=0.0, path="straight"))
    assert _rho_to(ctx, [1.05, 1.75, 0.35]) == 0.0                     # straight through the teammate
    assert _rho_to(ctx, [1.05, 1.75, 0.35], teammates=False) > 0.5     # ignoring it (uncoordinated)
    assert _rho_to(ctx, [1.55, 1.05, 0.35]) == pytest.approx(seen_once)
