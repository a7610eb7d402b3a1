"""labsim.clearance: distance from the floor to obstacles in the robot's height band."""
import numpy as np
import pytest

from labsim.clearance import ClearanceMap
from labsim.solids import Solid
from labsim.transforms import transform

BOUNDS = ((0.0, 0.0, 0.0), (4.0, 3.0, 1.0))
CRATE = Solid("box", transform([2.0, 1.5, 0.25]), (1.0, 1.0, 0.5), "crate")
SHELF = Solid("box", transform([1.0, 1.5, 0.9]), (0.6, 0.6, 0.1), "shelf")    # above a 0.4 m robot


def test_clearance_is_the_distance_to_the_nearest_obstacle_or_wall():
    c = ClearanceMap([CRATE, SHELF], BOUNDS, (0.005, 0.4), resolution_m=0.01)
    xy = np.array([[2.0, 0.5],     # 0.5 m from the crate's face, 0.5 m from the y = 0 wall
                   [3.0, 1.5],     # 0.5 m from the crate, 1.0 m from the x = 4 wall
                   [2.0, 1.5],     # inside the crate
                   [1.0, 1.5],     # under the shelf: only the crate (0.5 m) and the x = 0 wall (1 m) count
                   [5.0, 1.5]])    # outside the bounds
    np.testing.assert_allclose(c.clearance(xy), [0.5, 0.5, 0.0, 0.5, 0.0], atol=0.011)


def test_a_taller_robot_meets_the_shelf():
    c = ClearanceMap([CRATE, SHELF], BOUNDS, (0.005, 1.0), resolution_m=0.01)
    assert c.clearance([[1.0, 1.5]])[0] == 0.0


@pytest.mark.parametrize("z_range, resolution", [((0.4, 0.1), 0.01), ((0.0, 0.4), 0.0)])
def test_bad_band_or_resolution_is_refused(z_range, resolution):
    with pytest.raises(ValueError, match="ClearanceMap needs"):
        ClearanceMap([CRATE], BOUNDS, z_range, resolution)


def test_a_raster_of_many_bands_has_the_whole_rasters_distances_up_to_the_cap():
    from scipy import ndimage

    from labsim.clearance import MAX_CLEARANCE_M, ROWS_AT_ONCE, _clearance_raster
    rng = np.random.default_rng(0)
    blocked = rng.random((3 * ROWS_AT_ONCE + 17, 60)) < 0.002
    blocked[:, [0, -1]] = True
    blocked[ROWS_AT_ONCE - 400:ROWS_AT_ONCE + 400] = False      # open floor across a band's edge
    whole = ndimage.distance_transform_edt(~blocked, sampling=0.01)
    banded = _clearance_raster(blocked, 0.01)
    assert whole.max() > MAX_CLEARANCE_M and banded.dtype == np.float32
    want = np.maximum(np.minimum(whole, MAX_CLEARANCE_M) - 0.005, 0.0).astype(np.float32)
    np.testing.assert_array_equal(banded, want)
