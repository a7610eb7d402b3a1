"""Rendered stereo camera and ray-cast range camera in small PyBullet scenes built here."""
import cv2
import numpy as np
from labsim.bullet import p
import pytest

from entromap.pose import Pose
from entromap.frames import optical_pose
from labsim.camera import StereoCamera, projection_matrix, view_matrix
from labsim.rangecam import RangeCamera, RangeNoise

ROOM = np.array([[-1.0, -2.0, 0.0], [4.0, 2.0, 2.0]])     # inner faces of a closed room
EYE = Pose([0.0, 0.0, 0.4], yaw=0.0, pitch=np.radians(12))

# (normal, in-plane axis a, in-plane axis b) of the six faces of a box
_FACES = [((1, 0, 0), (0, 1, 0), (0, 0, 1)), ((-1, 0, 0), (0, -1, 0), (0, 0, 1)),
          ((0, 1, 0), (-1, 0, 0), (0, 0, 1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
          ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (-1, 0, 0), (0, 1, 0))]


def write_texture(path, seed, size=256, cell=4):
    """Two octaves of value noise: fine cells for near surfaces, coarse ones that survive at range."""
    rng = np.random.default_rng(seed)
    up = lambda a: cv2.resize(a, (size, size), interpolation=cv2.INTER_NEAREST)
    tex = 0.5 * up(rng.random((size // cell, size // cell))) + 0.5 * up(rng.random((size // cell // 4,) * 2))
    cv2.imwrite(str(path), np.rint(255 * tex).astype(np.uint8))
    return str(path)


def box(client, centre, half_extents, texture=None, rgba=(1, 1, 1, 1), tile_m=2.0):
    """A static box whose visual mesh carries explicit UVs (the texture repeats every ``tile_m``)."""
    he = np.asarray(half_extents, float)
    verts, uvs, normals, idx = [], [], [], []
    for n, a, b in map(lambda f: [np.array(v, float) for v in f], _FACES):
        base = len(verts)
        for sa, sb in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            v = n * he + sa * a * he + sb * b * he
            verts.append(v.tolist())
            uvs.append([v @ a / tile_m, v @ b / tile_m])
            normals.append(n.tolist())
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    vis = p.createVisualShape(p.GEOM_MESH, vertices=verts, indices=idx, uvs=uvs, normals=normals,
                              rgbaColor=list(rgba), physicsClientId=client)
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=he.tolist(), physicsClientId=client)
    body = p.createMultiBody(0, col, vis, basePosition=list(centre), physicsClientId=client)
    if texture is not None:
        tid = p.loadTexture(texture, physicsClientId=client)
        p.changeVisualShape(body, -1, textureUniqueId=tid, physicsClientId=client)
    return body


def build_room(client, texture, clutter=True):
    """A closed, textured room (walls 0.1 m thick outside ROOM) with a few boxes on the floor."""
    lo, hi = ROOM
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    for axis in range(3):
        for side, face in ((-1, lo), (1, hi)):
            centre, he = mid.copy(), half + 0.1
            centre[axis] = face[axis] + side * 0.05
            he[axis] = 0.05
            box(client, centre, he, texture)
    if clutter:
        box(client, [1.5, 0.4, 0.3], [0.2, 0.2, 0.3], texture)
        box(client, [2.2, -0.6, 0.4], [0.15, 0.3, 0.4], texture)
        box(client, [0.9, -0.25, 0.1], [0.1, 0.1, 0.1], texture)


@pytest.fixture
def client():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


@pytest.fixture
def texture(tmp_path):
    return write_texture(tmp_path / "noise.png", seed=7)


@pytest.fixture
def room(client, texture):
    build_room(client, texture)
    return client


def depth_error(rig, pts_optical, true_depth):
    """Depth error of each optical-frame point against the true depth of its pixel."""
    u = np.rint(pts_optical[:, 0] / pts_optical[:, 2] * rig.fx + rig.cx).astype(int)
    v = np.rint(pts_optical[:, 1] / pts_optical[:, 2] * rig.fx + rig.cy).astype(int)
    return pts_optical[:, 2] - true_depth[v, u], true_depth[v, u]


def test_intrinsics_are_those_of_the_projection_matrix(client):
    cam = StereoCamera(client, width=160, height=120, hfov_deg=60.0)
    fx = 80 / np.tan(np.radians(30))
    assert cam.rig.fx == pytest.approx(fx, rel=1e-6)
    assert cam.intrinsics.fy == pytest.approx(fx, rel=1e-6)
    assert (cam.rig.cx, cam.rig.cy) == (80.0, 59.0)
    np.testing.assert_allclose(cam.K, cam.rig.K, rtol=1e-6)
    P = np.array(projection_matrix(160, 120, 60.0, 0.02, 50.0)).reshape(4, 4).T
    vfov = 2 * np.arctan(60 / fx)                          # PyBullet's fov argument is vertical
    assert P[1, 1] == pytest.approx(1 / np.tan(vfov / 2))
    assert P[0, 0] == pytest.approx(1 / np.tan(np.radians(30)))
    assert StereoCamera(client, 320, 240, 90.0).rig.fx == pytest.approx(160.0, rel=1e-6)


@pytest.mark.parametrize("width, height", [(160, 120), (161, 121), (320, 240)])
def test_intrinsics_give_the_rendered_depth_of_every_pixel(client, width, height):
    """TinyRenderer's z-buffer on a slanted plane equals ray casts through the rig's principal point."""
    q = p.getQuaternionFromEuler([0.0, 0.5, 0.6])
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.05, 4, 4], physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_BOX, halfExtents=[0.05, 4, 4], physicsClientId=client)
    p.createMultiBody(0, col, vis, basePosition=[2, 0, 0], baseOrientation=q, physicsClientId=client)
    near, far = 0.02, 50.0
    T = optical_pose(Pose([0.0, 0.0, 0.0]))
    out = p.getCameraImage(width, height, view_matrix(T), projection_matrix(width, height, 60.0, near, far),
                           renderer=p.ER_TINY_RENDERER, physicsClientId=client)
    zbuf = np.reshape(out[3], (height, width))
    rendered = far * near / (far - (far - near) * zbuf)
    cast = RangeCamera(client, width, height, 60.0, max_range=10.0).depth(T)
    seen = np.isfinite(cast) & (rendered < 9.0)
    assert seen.mean() > 0.9
    assert np.max(np.abs(rendered - cast)[seen]) < 1e-3      # pixel centres (cx - 0.5) would be off by cm


def test_renderer_and_ray_caster_share_the_pixel_grid(client):
    """An off-centre box on an empty background: the rendered silhouette is the ray-cast one."""
    box(client, [2.0, 0.5, 0.6], [0.05, 0.3, 0.2], rgba=(0.2, 0.4, 0.9, 1))
    cam, rc = StereoCamera(client, gray=True), RangeCamera(client)
    T = optical_pose(Pose([0.0, 0.0, 0.5], yaw=0.05, pitch=0.03))
    right = T.copy()
    right[:3, 3] += 0.09 * T[:3, 0]                         # baseline along the optical x axis
    for image, pose in zip(cam.capture(T), (T, right)):
        rendered = image < 250                             # the background is white
        cast = np.isfinite(rc.depth(pose))
        assert 500 < cast.sum() < 5000
        assert np.mean(rendered == cast) > 0.998
    # the box sits left of the image centre, since world +y is the camera's left
    assert np.nonzero(cast)[1].mean() < 80


def test_stereo_depth_agrees_with_ray_cast(room):
    cam, rc = StereoCamera(room), RangeCamera(room, max_range=8.0)
    rig = cam.rig
    for yaw in (0.0, 0.6):
        T = optical_pose(Pose(EYE.position, yaw=yaw, pitch=EYE.pitch))
        truth = rc.depth(T)
        assert np.isfinite(truth).all()                    # closed room: every ray hits
        disp = rig.disparity(*cam.capture(T))
        assert np.isfinite(disp).mean() > 0.75
        err, z = depth_error(rig, rig.points(disp), truth)
        near = z < 2.0
        assert near.sum() > 8000
        assert np.median(np.abs(err[near])) < 0.03
        assert np.mean(np.abs(err[near]) > 0.10) < 0.08


def test_untextured_wall_gives_no_disparity(client):
    box(client, [1.5, 0.0, 0.5], [0.05, 3.0, 3.0])
    cam = StereoCamera(client)
    for yaw in (0.0, 0.3):
        disp = cam.rig.disparity(*cam.capture(optical_pose(Pose([0, 0, 0.5], yaw=yaw))))
        assert np.isfinite(disp).mean() < 0.005


def test_a_body_in_front_occludes_the_view(room, texture):
    cam, rc = StereoCamera(room), RangeCamera(room)
    T = optical_pose(EYE)
    centre = (slice(40, 80), slice(60, 100))
    before = cam.rig.depth(cam.rig.disparity(*cam.capture(T)))[centre]
    blocker = box(room, [0.85, 0.0, 0.25], [0.05, 0.3, 0.25], texture)
    after = cam.rig.depth(cam.rig.disparity(*cam.capture(T)))[centre]
    truth = rc.depth(T)[centre]
    p.removeBody(blocker, physicsClientId=room)
    assert np.nanmedian(before) > 1.5
    assert np.all(truth < 0.9)
    assert np.nanmedian(np.abs(after - truth)) < 0.02
    assert np.isfinite(after).mean() > 0.8


def test_points_land_on_the_room_walls_in_world_frame(client, texture):
    build_room(client, texture, clutter=False)
    cam, rc = StereoCamera(client), RangeCamera(client, max_range=8.0)
    T = optical_pose(Pose([0.5, 0.3, 0.4], yaw=-0.8, pitch=np.radians(12)))

    def wall_distance(pts):
        return np.min(np.abs(np.concatenate([pts - ROOM[0], pts - ROOM[1]], axis=1)), axis=1)

    cast = rc.scan(T)
    assert len(cast) == 160 * 120
    assert np.max(wall_distance(cast)) < 1e-6
    stereo = cam.rig.points(cam.rig.disparity(*cam.capture(T)), T)
    near = np.linalg.norm(stereo - T[:3, 3], axis=1) < 2.0
    assert np.median(wall_distance(stereo[near])) < 0.02
    assert np.all(np.isfinite(stereo))


def test_range_noise_follows_its_model(client):
    box(client, [2.05, 0.0, 0.5], [0.05, 3.0, 3.0])     # wall face at x = 2: depth 2 m everywhere
    noise = RangeNoise(sigma0_m=0.01, k_per_m=0.02)
    rc = RangeCamera(client, noise=noise)
    T = optical_pose(Pose([0.0, 0.0, 0.5]))
    pts = rc.scan(T, np.random.default_rng(3))
    depth = pts[:, 0]
    assert len(pts) == 160 * 120
    assert np.std(depth) == pytest.approx(noise.std(2.0), rel=0.05)
    assert abs(np.mean(depth) - 2.0) < 0.005
    # each point stays on its pixel's ray
    exact = RangeCamera(client).scan(T)
    cos = np.sum((pts - T[:3, 3]) * (exact - T[:3, 3]), axis=1)
    cos /= np.linalg.norm(pts - T[:3, 3], axis=1) * np.linalg.norm(exact - T[:3, 3], axis=1)
    np.testing.assert_allclose(cos, 1.0, atol=1e-12)
    k = RangeNoise.stereo_like(fx=138.564, baseline_m=0.09, sigma_disparity_px=0.25).k_per_m
    assert k == pytest.approx(0.25 / (138.564 * 0.09))


def test_same_seed_same_images_and_points(room):
    cam, T = StereoCamera(room), optical_pose(EYE)
    rc = RangeCamera(room, noise=RangeNoise(0.005, 0.02))
    (l1, r1), (l2, r2) = cam.capture(T), cam.capture(T)
    np.testing.assert_array_equal(l1, l2)
    np.testing.assert_array_equal(r1, r2)
    assert not np.array_equal(l1, r1)
    np.testing.assert_array_equal(cam.rig.points(cam.rig.disparity(l1, r1), T),
                                  cam.rig.points(cam.rig.disparity(l2, r2), T))
    a = rc.scan(T, np.random.default_rng(11))
    np.testing.assert_array_equal(a, rc.scan(T, np.random.default_rng(11)))
    assert not np.array_equal(a, rc.scan(T, np.random.default_rng(12)))


def test_scan_stride_range_and_misses(client, texture):
    box(client, [2.05, 0.0, 0.5], [0.05, 3.0, 3.0], texture)
    T = optical_pose(Pose([0.0, 0.0, 0.5]))
    assert len(RangeCamera(client, stride=2).scan(T)) == 80 * 60
    assert len(RangeCamera(client, max_range=1.5).scan(T)) == 0          # wall beyond reach: no points
    turned = optical_pose(Pose([0.0, 0.0, 0.5], yaw=np.pi))
    assert len(RangeCamera(client).scan(turned)) == 0
    assert np.isnan(RangeCamera(client).depth(turned)).all()


def test_capture_formats(client, texture):
    box(client, [2.05, 0.0, 0.5], [0.05, 3.0, 3.0], texture)
    T = optical_pose(Pose([0.0, 0.0, 0.5]))
    left, right = StereoCamera(client).capture(T)
    assert left.shape == right.shape == (120, 160, 3) and left.dtype == np.uint8
    gray, _ = StereoCamera(client, gray=True).capture(T)
    assert gray.shape == (120, 160) and gray.dtype == np.uint8
    np.testing.assert_allclose(gray, cv2.cvtColor(left, cv2.COLOR_RGB2GRAY), atol=1)


def test_view_matrix_matches_pybullet_look_at():
    T = optical_pose(Pose([1.0, 2.0, 0.4]))
    expected = p.computeViewMatrix([1, 2, 0.4], [2, 2, 0.4], [0, 0, 1])
    np.testing.assert_allclose(view_matrix(T), expected, atol=1e-6)


def test_bad_camera_input(client):
    cam, rc = StereoCamera(client), RangeCamera(client, noise=RangeNoise(0.01, 0.0))
    for bad in (np.eye(3), np.diag([1.0, 1, 2, 1]), np.full((4, 4), np.nan)):
        with pytest.raises(ValueError, match="T_world_optical"):
            cam.capture(bad)
        with pytest.raises(ValueError, match="T_world_optical"):
            rc.scan(bad, np.random.default_rng(0))
    with pytest.raises(TypeError, match="rng"):
        rc.scan(np.eye(4))
    for kw, word in ((dict(width=0), "width"), (dict(hfov_deg=0.0), "hfov_deg"),
                     (dict(baseline_m=0.0), "baseline"), (dict(min_depth=5.0), "min_depth"),
                     (dict(light_direction=(0, 0, 0)), "light_direction")):
        with pytest.raises(ValueError, match=word):
            StereoCamera(client, **kw)
    for kw, word in ((dict(max_range=0.0), "max_range"), (dict(stride=0), "stride"), (dict(hfov_deg=200.0), "hfov_deg")):
        with pytest.raises(ValueError, match=word):
            RangeCamera(client, **kw)
    with pytest.raises(TypeError, match="noise must be an instance of RangeNoise"):
        RangeCamera(client, noise=0.1)
    with pytest.raises(ValueError, match="k_per_m"):
        RangeNoise(0.01, -1.0)


def test_a_teammate_occludes_the_view_in_the_lab():
    from entromap.body import CAMERA_HEIGHT, CAMERA_HFOV_DEG, CAMERA_WIDTH
    from labsim.sim import Simulation
    from labsim.world import load_world

    with Simulation(load_world("lab"), n_robots=2) as sim:
        me, mate = sim.robots
        x, y, yaw = me.base_pose()
        rc = RangeCamera(sim.client, CAMERA_WIDTH, CAMERA_HEIGHT, CAMERA_HFOV_DEG)   # the stereo head's pixel grid
        cam, T = me.stereo_camera, me.T_world_optical()
        centre = (slice(45, 75), slice(65, 95))
        open_view = rc.depth(T)[centre]
        mate.set_base_pose(x + np.cos(yaw), y + np.sin(yaw), yaw)      # 1 m ahead, body ~0.2 m in radius
        truth = rc.depth(T)[centre]
        stereo = cam.rig.depth(cam.rig.disparity(*cam.capture(T)))[centre]
    assert np.nanmedian(open_view) > 1.5
    assert np.nanmax(truth) < 0.9
    assert np.isfinite(stereo).mean() > 0.8
    assert np.nanmedian(np.abs(stereo - truth)) < 0.03
