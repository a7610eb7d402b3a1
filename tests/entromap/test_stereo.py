"""entromap.stereo on synthetic rectified pairs (no simulator: a known shift is a known disparity)."""
import dataclasses

import cv2
import numpy as np
import pytest

from entromap.pose import Pose
from entromap.frames import as_rigid_transform
from entromap.stereo import StereoRig

W, H = 160, 120
FX = 80 / np.tan(np.radians(30))


def make_rig(**kw):
    args = dict(width=W, height=H, fx=FX, cx=80.0, cy=59.0, baseline=0.09, min_depth=0.2, max_depth=4.0)
    args.update(kw)
    return StereoRig(**args)


def texture(seed, shape=(H, W + 40)):
    """Value noise with 3-pixel cells, like a textured surface seen at a metre or two."""
    rng = np.random.default_rng(seed)
    small = rng.integers(0, 256, (shape[0] // 3 + 1, shape[1] // 3 + 1), dtype=np.uint8)
    big = cv2.resize(small, (small.shape[1] * 3, small.shape[0] * 3), interpolation=cv2.INTER_LINEAR)
    return big[:shape[0], :shape[1]]


def fronto_parallel_pair(d, seed=0):
    """Left/right views of a textured plane at disparity ``d`` (subpixel shift by resampling)."""
    tex = texture(seed).astype(np.float32)
    left = tex[:, 20:20 + W]
    shift = np.float32([[1, 0, 20 + d], [0, 1, 0]])            # right(u) = tex(u + 20 + d) = left(u + d)
    right = cv2.warpAffine(tex, shift, (W, H), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP)
    return np.rint(left).astype(np.uint8), np.rint(right).astype(np.uint8)


def random_pose(seed):
    rng = np.random.default_rng(seed)
    return Pose(rng.uniform(-2, 2, 3), *rng.uniform(-0.5, 0.5, 3)).matrix()


@pytest.mark.parametrize("d", [5.25, 12.5, 30.75])
def test_disparity_of_a_shifted_texture_is_the_shift(d):
    left, right = fronto_parallel_pair(d)
    disp = make_rig().disparity(left, right)
    assert disp.dtype == np.float32 and disp.shape == (H, W)
    inner = disp[8:-8, int(np.ceil(d)) + 4:-8]
    assert np.isfinite(inner).mean() > 0.9
    assert abs(np.nanmedian(inner) - d) < 0.25          # SGBM subpixel fits lock towards integers
    assert np.nanpercentile(np.abs(inner - d), 95) < 0.5


def test_pixels_left_of_the_search_range_are_matched_when_their_match_is_in_view():
    """SGBM alone blanks the first numDisparities columns; the padding recovers those with a match."""
    d = 10.0
    left, right = fronto_parallel_pair(d)
    rig = make_rig()
    assert rig.num_disparities == 64
    disp = rig.disparity(left, right)
    assert np.isfinite(disp[8:-8, 14:60]).mean() > 0.9
    # a left pixel whose match lies off the right image has no valid disparity
    assert np.isfinite(disp[:, :int(d) - 2]).mean() < 0.1


def test_blank_images_give_no_disparity():
    rig = make_rig()
    flat = np.full((H, W), 153, np.uint8)
    assert np.isnan(rig.disparity(flat, flat)).all()
    assert len(rig.points(rig.disparity(flat, flat))) == 0


def test_unrelated_images_are_mostly_rejected():
    """Left-right consistency and uniqueness reject what is not a real correspondence."""
    rig = make_rig()
    disp = rig.disparity(texture(1)[:, :W], texture(2)[:, :W])
    assert np.isfinite(disp).mean() < 0.05


def test_rgb_and_gray_inputs_agree():
    left, right = fronto_parallel_pair(8.5)
    rig = make_rig()
    rgb = lambda g: np.repeat(g[:, :, None], 3, axis=2)
    np.testing.assert_array_equal(rig.disparity(left, right), rig.disparity(rgb(left), rgb(right)))


def test_points_follow_the_pinhole_model():
    rig = make_rig(outlier_neighbors=0)
    d = 10.0
    disp = np.full((H, W), d, np.float32)
    disp[0, 0] = np.nan
    pts = rig.points(disp)
    assert pts.dtype == np.float64 and pts.shape == (H * W - 1, 3)
    z = FX * 0.09 / d
    np.testing.assert_allclose(pts[:, 2], z)
    # row-major pixel order: the first point is pixel (u=1, v=0)
    np.testing.assert_allclose(pts[0], [(1 - 80.0) * z / FX, (0 - 59.0) * z / FX, z])
    np.testing.assert_allclose(pts[-1], [(W - 1 - 80.0) * z / FX, (H - 1 - 59.0) * z / FX, z])


def test_points_outside_the_depth_range_are_dropped():
    rig = make_rig(outlier_neighbors=0)
    disp = np.full((H, W), 10.0, np.float32)
    disp[:, :40] = FX * 0.09 / 0.1         # 0.1 m: nearer than min_depth
    disp[:, 40:80] = FX * 0.09 / 5.0       # 5 m: beyond max_depth
    disp[:, 80:90] = -1.0
    z = rig.points(disp)[:, 2]
    assert len(z) == H * (W - 90)
    assert np.all((z >= 0.2) & (z <= 4.0))


def test_points_in_world_frame_with_a_pose():
    rig = make_rig(outlier_neighbors=0)
    disp, _ = np.meshgrid(np.linspace(5, 40, W, dtype=np.float32), np.arange(H))
    T = random_pose(4)
    local = rig.points(disp)
    world = rig.points(disp, T)
    np.testing.assert_allclose(world, local @ T[:3, :3].T + T[:3, 3], atol=1e-12)
    back = (world - T[:3, 3]) @ T[:3, :3]
    np.testing.assert_allclose(back, local, atol=1e-12)


def test_outlier_removal_drops_a_floating_blob_and_keeps_the_surface():
    """A few pixels of mismatch at 0.3 m in front of a wall at 1.5 m must not become an obstacle."""
    rig = make_rig()
    d_wall = FX * 0.09 / 1.5
    disp = np.full((H, W), d_wall, np.float32)
    disp[50:53, 70:73] = FX * 0.09 / 0.3
    pts = rig.points(disp)
    assert not np.any(pts[:, 2] < 1.0)
    assert len(pts) > 0.97 * (H * W - 9)
    unfiltered = dataclasses.replace(rig, outlier_neighbors=0).points(disp)
    assert np.sum(unfiltered[:, 2] < 1.0) == 9


def test_same_inputs_same_outputs():
    left, right = fronto_parallel_pair(7.3, seed=5)
    a, b = make_rig(), make_rig()
    da, db = a.disparity(left, right), b.disparity(left, right)
    np.testing.assert_array_equal(da, db)
    np.testing.assert_array_equal(a.points(da, random_pose(1)), b.points(db, random_pose(1)))


def test_num_disparities_covers_min_depth():
    for min_depth in (0.2, 0.3, 0.5):
        rig = make_rig(min_depth=min_depth)
        assert rig.num_disparities % 16 == 0
        assert rig.num_disparities > FX * 0.09 / min_depth
    np.testing.assert_allclose(make_rig().K, [[FX, 0, 80], [0, FX, 59], [0, 0, 1]])


@pytest.mark.parametrize("kw, word", [
    (dict(baseline=0.0), "baseline"), (dict(baseline=-0.1), "baseline"), (dict(fx=0.0), "fx"),
    (dict(fx=float("nan")), "fx"), (dict(min_depth=4.0), "min_depth"), (dict(min_depth=5.0), "min_depth"),
    (dict(min_depth=0.0), "min_depth"), (dict(width=0), "width"), (dict(height=7.5), "height"),
    (dict(cx="a"), "cx"), (dict(uniqueness_ratio=-1), "uniqueness_ratio"),
    (dict(cx=float("inf")), "cx"), (dict(block_size=4), "block_size"), (dict(lr_tolerance=-1), "lr_tolerance"),
    (dict(min_depth=0.01), "disparities"), (dict(outlier_voxel=0.0), "outlier_voxel"),
])
def test_bad_rig_parameters(kw, word):
    with pytest.raises(ValueError, match=word):
        make_rig(**kw)


def test_bad_images():
    rig = make_rig()
    left, right = fronto_parallel_pair(8.0)
    with pytest.raises(ValueError, match="left.*uint8"):
        rig.disparity(left.astype(np.float32), right)
    with pytest.raises(ValueError, match="right.*shape"):
        rig.disparity(left, right[:, :-1])
    with pytest.raises(ValueError, match="left.*shape"):
        rig.disparity(left.T.copy(), right)
    with pytest.raises(ValueError, match="right.*shape"):
        rig.disparity(left, np.zeros((H, W, 4), np.uint8))
    with pytest.raises(ValueError, match="same shape"):
        rig.disparity(np.repeat(left[:, :, None], 3, axis=2), right)


def test_bad_disparity_and_pose():
    rig = make_rig()
    disp = np.full((H, W), 10.0, np.float32)
    with pytest.raises(ValueError, match="disparity.*shape"):
        rig.points(disp[:, :-1])
    with pytest.raises(ValueError, match="disparity.*float"):
        rig.points(disp.astype(np.int16))
    with pytest.raises(ValueError, match="pose.*shape"):
        rig.points(disp, np.eye(3))
    with pytest.raises(ValueError, match="pose.*rotation"):
        rig.points(disp, np.diag([2.0, 1, 1, 1]))
    with pytest.raises(ValueError, match="pose.*last row"):
        rig.points(disp, np.vstack([np.eye(4)[:3], [1, 0, 0, 1]]))
    with pytest.raises(ValueError, match="pose.*finite"):
        rig.points(disp, np.full((4, 4), np.nan))
    assert as_rigid_transform(random_pose(2)).shape == (4, 4)


def test_rig_pickles_for_worker_processes():
    import pickle

    rig = make_rig(block_size=7, outlier_voxel=0.05)
    copy = pickle.loads(pickle.dumps(rig))
    assert copy == rig and copy.outlier_voxel == 0.05
    left, right = fronto_parallel_pair(9.0)
    np.testing.assert_array_equal(copy.disparity(left, right), rig.disparity(left, right))
