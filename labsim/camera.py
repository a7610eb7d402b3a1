"""A rendered stereo camera: PyBullet's TinyRenderer images of a rectified pair.

The camera renders every body in its PyBullet client, so robots occlude one
another. The images go to :class:`entromap.stereo.StereoRig`, whose intrinsics
are those implied by PyBullet's projection matrix. TinyRenderer samples pixel
``(u, v)`` (column, row from the top) at the ray through ``u - W/2`` and
``v - (H/2 - 1)`` focal lengths off the axis, not through the pixel centre;
:func:`tiny_renderer_intrinsics` gives that principal point, which tests check
against ray casts.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from labsim.bullet import p

from entromap.body import CAMERA_HEIGHT, CAMERA_HFOV_DEG, CAMERA_WIDTH
from entromap.frames import as_rigid_transform
from entromap.stereo import StereoRig
from entromap.validate import integer, non_negative, number

# OpenGL eye frame (x right, y up, looking down -z) from the optical frame (x right, y down, z forward).
_GL_FROM_OPTICAL = np.diag([1.0, -1.0, -1.0, 1.0])


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics of a ``width`` x ``height`` image (pixels; ``fy`` may differ from ``fx``)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @property
    def K(self) -> np.ndarray:
        """3x3 camera matrix."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def rays(self, stride: int = 1) -> np.ndarray:
        """Optical-frame directions ``(H', W', 3)`` with z = 1 through every ``stride``-th pixel."""
        v, u = np.mgrid[0:self.height:stride, 0:self.width:stride].astype(np.float64)
        return np.stack([(u - self.cx) / self.fx, (v - self.cy) / self.fy, np.ones_like(u)], axis=-1)


def _check_camera_args(width, height, hfov_deg):
    for name, val in (("width", width), ("height", height)):
        integer(name, val, 8)
    number("hfov_deg", hfov_deg, 1.0, 170.0)


def projection_matrix(width: int, height: int, hfov_deg: float, near: float, far: float) -> list[float]:
    """PyBullet projection matrix (column-major 16 floats) of a square-pixel camera.

    PyBullet's ``fov`` argument is the VERTICAL field of view, so the
    horizontal one is converted through the focal length ``fx = (W/2) / tan(hfov/2)``.
    """
    _check_camera_args(width, height, hfov_deg)
    if not 0 < near < far:
        raise ValueError(f"need 0 < near < far, got near={near!r}, far={far!r}")
    fx = 0.5 * width / np.tan(np.radians(hfov_deg) / 2)
    vfov_deg = np.degrees(2 * np.arctan(0.5 * height / fx))
    return list(p.computeProjectionMatrixFOV(vfov_deg, width / height, near, far))


def tiny_renderer_intrinsics(width: int, height: int, projection) -> Intrinsics:
    """Intrinsics of TinyRenderer images drawn with a PyBullet ``projection`` matrix."""
    P = np.asarray(projection, dtype=np.float64).reshape(4, 4).T
    if P[0, 1] != 0 or P[0, 2] != 0 or P[1, 2] != 0:
        raise ValueError("projection must be a symmetric, unskewed frustum")
    return Intrinsics(int(width), int(height), fx=P[0, 0] * width / 2, fy=P[1, 1] * height / 2,
                      cx=width / 2, cy=height / 2 - 1)


def view_matrix(T_world_optical) -> list[float]:
    """PyBullet view matrix (column-major 16 floats) of a camera at ``T_world_optical``."""
    T = as_rigid_transform(T_world_optical, "T_world_optical")
    view = _GL_FROM_OPTICAL @ np.linalg.inv(T)
    return view.T.reshape(-1).tolist()


class StereoCamera:
    """Left and right TinyRenderer cameras of a rectified rig.

    Parameters
    ----------
    client : int
        PyBullet physics client id.
    width, height : int
        Pixels per image.
    hfov_deg : float
        Horizontal field of view, degrees.
    baseline_m : float
        Right camera offset along the left optical x axis, metres.
    min_depth, max_depth : float
        Depth range of the rig's points, metres.
    gray : bool
        Return (H, W) gray images instead of (H, W, 3) RGB.
    ambient, diffuse : float
        TinyRenderer lighting coefficients. No specular term: a highlight moves
        between the two views and would be matched as a false surface.
    light_direction : sequence of 3 floats
        Direction towards the (directional) light in the world frame.
    near, far : float
        Clipping planes in metres (``far`` beyond ``max_depth`` keeps far surfaces textured).
    """

    def __init__(self, client: int, width: int = CAMERA_WIDTH, height: int = CAMERA_HEIGHT,
                 hfov_deg: float = CAMERA_HFOV_DEG,
                 baseline_m: float = 0.09, min_depth: float = 0.2, max_depth: float = 4.0, *,
                 gray: bool = False, ambient: float = 0.6, diffuse: float = 0.4,
                 light_direction=(0.4, 0.3, 1.0), near: float = 0.02, far: float = 50.0):
        self.client = int(client)
        self.hfov_deg = float(hfov_deg)
        self._projection = projection_matrix(width, height, hfov_deg, near, far)
        self.intrinsics = tiny_renderer_intrinsics(width, height, self._projection)
        intr = self.intrinsics
        self.rig = StereoRig(intr.width, intr.height, intr.fx, intr.cx, intr.cy,
                             baseline_m, min_depth, max_depth)
        if not np.isclose(intr.fx, intr.fy, rtol=1e-6):
            raise ValueError(f"projection gives fx={intr.fx} but fy={intr.fy}; the rig needs square pixels")
        light = np.asarray(light_direction, dtype=np.float64)
        if light.shape != (3,) or not np.isfinite(light).all() or not light.any():
            raise ValueError(f"light_direction must be a non-zero 3-vector, got {light_direction!r}")
        for name, val in (("ambient", ambient), ("diffuse", diffuse)):
            non_negative(name, val)
        self.gray = bool(gray)
        self._light = dict(lightDirection=light.tolist(), lightAmbientCoeff=float(ambient),
                           lightDiffuseCoeff=float(diffuse), lightSpecularCoeff=0.0, shadow=0)
        self._right_in_left = np.eye(4)
        self._right_in_left[0, 3] = self.rig.baseline

    @property
    def K(self) -> np.ndarray:
        """3x3 camera matrix shared by both cameras."""
        return self.intrinsics.K

    def capture(self, T_world_optical) -> tuple[np.ndarray, np.ndarray]:
        """Render the pair seen from the left camera pose ``T_world_optical`` (4x4, world-from-left-optical).

        Returns
        -------
        left, right : numpy.ndarray, uint8
            (H, W, 3) RGB images, or (H, W) gray ones when ``gray`` is set.
        """
        T = as_rigid_transform(T_world_optical, "T_world_optical")
        return self.render(T), self.render(T @ self._right_in_left)

    def render(self, T_world_optical) -> np.ndarray:
        """One image from a camera at ``T_world_optical`` with this rig's intrinsics."""
        w, h = self.intrinsics.width, self.intrinsics.height
        out = p.getCameraImage(w, h, view_matrix(T_world_optical), self._projection,
                               renderer=p.ER_TINY_RENDERER, flags=p.ER_NO_SEGMENTATION_MASK,
                               physicsClientId=self.client, **self._light)
        rgba = np.asarray(out[2], dtype=np.uint8).reshape(h, w, 4)
        if self.gray:
            return cv2.cvtColor(rgba, cv2.COLOR_RGBA2GRAY)
        return np.ascontiguousarray(rgba[:, :, :3])
