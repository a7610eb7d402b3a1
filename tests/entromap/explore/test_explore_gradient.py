"""Eqs. (25)-(28) and the gradient field over Γ."""
import numpy as np
import pytest

from entromap import VoxelMap
from entromap.explore import ExploreParams, Pose, gradient_field
from entromap.explore.gradient import entropy_gradient, gaze_direction, normalised_magnitude, plane_gradient
from entromap.explore.plane import plane_axes

from explore_maps import explore_columns


def test_gradient_is_the_backward_difference_over_epsilon():
    h = np.zeros((3, 3, 3))
    h[1, 1, 1], h[0, 1, 1], h[1, 0, 1], h[1, 1, 0] = 7.0, 1.0, 3.0, 6.0
    g = entropy_gradient(h, [[1, 1, 1]], 0.5)
    assert np.allclose(g, [[(7 - 1) / 0.5, (7 - 3) / 0.5, (7 - 6) / 0.5]])


def test_gradient_component_without_a_lower_neighbour_is_zero():
    h = np.arange(27, dtype=float).reshape(3, 3, 3)
    g = entropy_gradient(h, [[0, 1, 1], [1, 0, 0]], 1.0)
    assert np.allclose(g, [[0.0, 3.0, 1.0], [9.0, 0.0, 0.0]])


def test_projection_normalisation_and_gaze():
    p, q = plane_axes(Pose([0, 0, 0], yaw=0.0), "level")
    g = plane_gradient([[3.0, 4.0, 12.0], [0.0, 0.0, 5.0]], p, q)
    assert np.allclose(g, [[3.0, 4.0, 0.0], [0.0, 0.0, 0.0]])
    assert np.allclose(gaze_direction(g), [[0.6, 0.8, 0.0], [0.0, 0.0, 0.0]])
    # The largest level gradient: log2 b per voxel on both axes, normalised to exactly 1.
    eps, b = 0.1, 128
    top = np.log2(b) / eps
    assert normalised_magnitude([[top, top, 0.0]], eps, b) == pytest.approx([1.0])
    assert normalised_magnitude([[top, 0.0, 0.0]], eps, b) == pytest.approx([1 / np.sqrt(2)])
    assert normalised_magnitude([[top, top, top]], eps, b) == pytest.approx([1.0])   # clipped


def test_field_is_within_unit_interval_and_peaks_on_the_frontier(half_map):
    xy, val = gradient_field(half_map, Pose([1.05, 1.05, 0.35]))
    assert xy.shape == (40 * 24, 2) and val.shape == (40 * 24,)
    assert np.all((val >= 0) & (val <= 1))
    peak = xy[val == val.max()]
    assert np.allclose(peak[:, 0], 2.05)        # the first unexplored column
    assert val.max() == pytest.approx((7 - half_map.voxel_entropy([[1.0, 1.0, 0.35]])[0]) / (7 * np.sqrt(2)))


def test_field_stays_in_unit_interval_on_a_tilted_plane_of_a_noisy_map():
    rng = np.random.default_rng(3)
    m = VoxelMap(0.1, 128, ((0, 0, 0), (2.0, 2.0, 0.7)))
    cols = [tuple(c) for c in rng.integers(0, 20, size=(120, 2))]
    explore_columns(m, cols, times=1)
    explore_columns(m, cols[:40], times=30)     # some columns well known, next to unknown ones
    xy, val = gradient_field(m, Pose([1.0, 1.0, 0.35], yaw=0.7, pitch=0.3, roll=0.2), ExploreParams(plane="sensor"))
    assert len(val) > 0 and val.max() > 0.3
    assert np.all((val >= 0) & (val <= 1))


def test_unbounded_field_needs_a_radius():
    m = VoxelMap(0.1, 128)
    with pytest.raises(ValueError, match="radius"):
        gradient_field(m, Pose([0, 0, 0.35]))
    xy, val = gradient_field(m, Pose([0, 0, 0.35]), radius=0.5)
    c = (np.arange(-10, 10) + 0.5) * 0.1
    in_disc = np.hypot(*np.meshgrid(c, c)) <= 0.5
    assert len(xy) == in_disc.sum() and np.all(np.hypot(*xy.T) <= 0.5)
    assert np.all(val == 0)                        # the unobserved prior is flat
