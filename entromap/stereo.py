"""Range from a rectified stereo pair: disparity, depth and a filtered point cloud.

The paper's robots computed range with SRI's Small Vision System, an area
correlation engine with left-right and texture filtering (§VI). Here OpenCV's
semi-global matcher (Hirschmüller) plays that part: its disparities pass a
left-right consistency check, become depth ``z = fx * B / d`` and points, and
Open3D's statistical outlier removal drops the isolated mismatches that would
otherwise be mapped as obstacles floating in free space.

Points come in the left camera's *optical* frame (x right, y down, z forward),
or in the world frame given a world-from-optical pose; :mod:`entromap.frames`
holds the frames and :func:`~entromap.frames.optical_pose`.

References
----------
.. [1] H. Hirschmüller, "Stereo processing by semiglobal matching and mutual
   information", IEEE TPAMI 30(2), 2008.
.. [2] Rocha, Dias & Carvalho, "Entropy Gradient-based Exploration with
   Cooperative Robots in 3-D Mapping Missions", §VI.
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields

import cv2
import numpy as np

from entromap.frames import as_rigid_transform
from entromap.geometry import as_points, pack_keys
from entromap.io.o3d import open3d
from entromap.validate import integer, non_negative, number, positive


@dataclass(frozen=True)
class StereoRig:
    """A calibrated, rectified stereo pair and its matching parameters.

    Pixel ``(u, v)`` is column ``u``, row ``v`` of the image; the left camera's
    optical centre is the origin of the points. Both cameras share the pinhole
    intrinsics (``fy = fx``) and the right one sits ``baseline`` metres along
    the left optical x axis.

    Parameters
    ----------
    width, height : int
        Image size in pixels.
    fx : float
        Focal length in pixels (also fy).
    cx, cy : float
        Principal point in pixels.
    baseline : float
        Distance between the optical centres, in metres.
    min_depth, max_depth : float
        Depth range in metres kept by :meth:`points`; ``min_depth`` fixes the
        disparity search range ``fx * baseline / min_depth``.
    block_size : int
        Odd SGBM matching window, in pixels (small suits 160x120 images).
    uniqueness_ratio : int
        Percent by which the best matching cost must beat the second best.
    speckle_window : int
        Largest disparity blob, in pixels, removed as a speckle (0 disables).
    speckle_range : int
        Disparity variation, in pixels, within one connected blob.
    lr_tolerance : float
        Largest left/right disparity disagreement, in pixels, of a kept match.
    outlier_neighbors : int
        Neighbours of Open3D's statistical outlier removal (0 disables it).
    outlier_std_ratio : float
        Points whose mean neighbour distance exceeds the cloud's mean by this
        many standard deviations are dropped.
    outlier_voxel : float or None
        Edge (m) of the cells whose centroids the outlier removal judges;
        None takes one pixel's footprint at ``max_depth``, ``max_depth / fx``.
        Stereo points thin out as 1/z², so on the raw cloud the removal would
        mostly discard valid far points; on the centroids density is nearly
        even, and there are about a third as many points to search.
    """

    width: int
    height: int
    fx: float
    cx: float
    cy: float
    baseline: float
    min_depth: float
    max_depth: float
    block_size: int = 5
    uniqueness_ratio: int = 20
    speckle_window: int = 60
    speckle_range: int = 2
    lr_tolerance: float = 1.0
    outlier_neighbors: int = 12
    outlier_std_ratio: float = 2.0
    outlier_voxel: float | None = None
    _matcher: object = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        for name, minimum in (("width", 8), ("height", 8), ("block_size", 1), ("uniqueness_ratio", 0),
                              ("speckle_window", 0), ("speckle_range", 0), ("outlier_neighbors", 0)):
            object.__setattr__(self, name, integer(name, getattr(self, name), minimum))
        for name in ("fx", "baseline", "min_depth", "max_depth", "outlier_std_ratio"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        for name in ("cx", "cy"):
            object.__setattr__(self, name, number(name, getattr(self, name)))
        object.__setattr__(self, "lr_tolerance", non_negative("lr_tolerance", self.lr_tolerance))
        voxel = self.max_depth / self.fx if self.outlier_voxel is None else self.outlier_voxel
        object.__setattr__(self, "outlier_voxel", positive("outlier_voxel", voxel))
        if self.min_depth >= self.max_depth:
            raise ValueError(f"min_depth ({self.min_depth}) must be below max_depth ({self.max_depth})")
        if self.block_size % 2 == 0:
            raise ValueError(f"block_size must be odd, got {self.block_size}")
        if self.num_disparities >= self.width:
            raise ValueError(f"min_depth {self.min_depth} m needs {self.num_disparities} disparities, "
                             f"more than the image width {self.width}")
        channels_area = self.block_size ** 2
        matcher = cv2.StereoSGBM_create(
            minDisparity=0, numDisparities=self.num_disparities, blockSize=self.block_size,
            P1=8 * channels_area, P2=32 * channels_area, disp12MaxDiff=-1, preFilterCap=31,
            uniquenessRatio=self.uniqueness_ratio, speckleWindowSize=self.speckle_window,
            speckleRange=self.speckle_range, mode=cv2.StereoSGBM_MODE_SGBM_3WAY)
        object.__setattr__(self, "_matcher", matcher)

    def __reduce__(self):
        # The OpenCV matcher does not pickle; rebuild it from the parameters.
        return (type(self), tuple(getattr(self, f.name) for f in fields(self) if f.init))

    @property
    def num_disparities(self) -> int:
        """SGBM search range: the disparity of ``min_depth`` rounded up to a multiple of 16."""
        d_max = self.fx * self.baseline / self.min_depth
        return int(16 * np.ceil((d_max + 1.0) / 16.0))

    @property
    def K(self) -> np.ndarray:
        """3x3 camera matrix of the left camera."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fx, self.cy], [0.0, 0.0, 1.0]])

    def disparity(self, left, right) -> np.ndarray:
        """Left-image disparity of a rectified pair.

        Parameters
        ----------
        left, right : numpy.ndarray, uint8, shape (height, width) or (height, width, 3)
            Gray or RGB images of the left and right cameras.

        Returns
        -------
        numpy.ndarray, float32, shape (height, width)
            Subpixel disparity in pixels (``u_left - u_right``); NaN where there
            is no match or the match fails the left-right check.
        """
        gl = self._gray(left, "left")
        gr = self._gray(right, "right")
        if np.shape(left) != np.shape(right):
            raise ValueError(f"left and right must have the same shape, got {np.shape(left)} and {np.shape(right)}")
        d_left = self._match(gl, gr)
        # The right image's disparity is the left one of the mirrored, swapped pair.
        d_right = self._match(gr[:, ::-1], gl[:, ::-1])[:, ::-1]
        return _left_right_check(d_left, d_right, self.lr_tolerance)

    def _match(self, left: np.ndarray, right: np.ndarray) -> np.ndarray:
        """SGBM disparity (float32 pixels, <= 0 where invalid) of the left image."""
        n = self.num_disparities
        # SGBM leaves the first numDisparities columns blank; black padding lets
        # the pixels there whose match is still inside the right image be matched.
        pad = [cv2.copyMakeBorder(np.ascontiguousarray(img), 0, 0, n, 0, cv2.BORDER_CONSTANT, value=0)
               for img in (left, right)]
        return self._matcher.compute(*pad)[:, n:].astype(np.float32) / np.float32(16.0)

    def depth(self, disparity) -> np.ndarray:
        """Depth ``z = fx * baseline / d`` in metres (float32 (H, W)), NaN where invalid or outside the range."""
        disp = self._disparity_map(disparity)
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.float32(self.fx * self.baseline) / disp
        z[~((z >= self.min_depth) & (z <= self.max_depth))] = np.nan
        return z

    def points(self, disparity, pose=None) -> np.ndarray:
        """Filtered 3-D points of a disparity map.

        Parameters
        ----------
        disparity : numpy.ndarray, shape (height, width)
            From :meth:`disparity`; NaN or non-positive entries are ignored.
        pose : array_like, shape (4, 4), optional
            World-from-left-optical transform. Without it the points are in the
            left optical frame (x right, y down, z forward).

        Returns
        -------
        numpy.ndarray, float64, shape (N, 3)
            Points with depth in ``[min_depth, max_depth]`` that survive the
            statistical outlier removal, in row-major pixel order.
        """
        T = None if pose is None else as_rigid_transform(pose, "pose")
        z = self.depth(disparity)
        v, u = np.nonzero(np.isfinite(z))
        zz = z[v, u].astype(np.float64)
        pts = np.column_stack([(u - self.cx) * zz / self.fx, (v - self.cy) * zz / self.fx, zz])
        pts = self.remove_outliers(pts)
        if T is not None:
            pts = pts @ T[:3, :3].T + T[:3, 3]
        return pts

    def remove_outliers(self, points) -> np.ndarray:
        """Open3D statistical outlier removal on the centroids of ``outlier_voxel`` cells.

        Parameters
        ----------
        points : array_like, shape (N, 3)
            A cloud in any frame (the cells are aligned with its axes).

        Returns
        -------
        numpy.ndarray, shape (M, 3)
            The points whose cell centroid is not an outlier, in their input order;
            a cloud of at most ``outlier_neighbors`` cells is returned whole.
        """
        pts = as_points(points, "points")
        k = self.outlier_neighbors
        if k == 0 or len(pts) == 0:
            return pts
        cell = np.floor(pts / self.outlier_voxel).astype(np.int64)
        _, which, count = np.unique(pack_keys(cell), return_inverse=True, return_counts=True)
        if len(count) <= k:
            return pts
        centroids = np.column_stack([np.bincount(which, pts[:, i], len(count)) for i in range(3)]) / count[:, None]
        o3d = open3d()
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(centroids))
        _, keep = cloud.remove_statistical_outlier(nb_neighbors=k, std_ratio=self.outlier_std_ratio)
        kept = np.zeros(len(count), dtype=bool)
        kept[np.asarray(keep, dtype=np.int64)] = True
        return pts[kept[which]]

    def _gray(self, img, name: str) -> np.ndarray:
        arr = np.asarray(img)
        if arr.dtype != np.uint8:
            raise ValueError(f"{name} must be a uint8 image, got dtype {arr.dtype}")
        if arr.ndim not in (2, 3) or arr.shape[:2] != (self.height, self.width) \
                or (arr.ndim == 3 and arr.shape[2] != 3):
            raise ValueError(f"{name} must have shape ({self.height}, {self.width}) or "
                             f"({self.height}, {self.width}, 3), got {arr.shape}")
        return cv2.cvtColor(arr, cv2.COLOR_RGB2GRAY) if arr.ndim == 3 else np.ascontiguousarray(arr)

    def _disparity_map(self, disparity) -> np.ndarray:
        disp = np.asarray(disparity)
        if not np.issubdtype(disp.dtype, np.floating):
            raise ValueError(f"disparity must be a float array, got dtype {disp.dtype}")
        if disp.shape != (self.height, self.width):
            raise ValueError(f"disparity must have shape ({self.height}, {self.width}), got {disp.shape}")
        return disp.astype(np.float32)


def _left_right_check(d_left: np.ndarray, d_right: np.ndarray, tolerance: float) -> np.ndarray:
    """NaN out left disparities whose right-image match does not point back to them."""
    h, w = d_left.shape
    valid = d_left > 0
    u = np.broadcast_to(np.arange(w), (h, w))
    u_right = np.rint(u - np.where(valid, d_left, 0.0)).astype(np.int64)
    valid &= u_right >= 0
    rows = np.broadcast_to(np.arange(h)[:, None], (h, w))
    back = d_right[rows, np.clip(u_right, 0, w - 1)]
    valid &= (back > 0) & (np.abs(back - d_left) <= tolerance)
    return np.where(valid, d_left, np.float32(np.nan)).astype(np.float32)
