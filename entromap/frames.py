"""Rigid transforms and the camera frames (4x4 world-from-frame matrices).

The *optical* frame of a camera has x right, y down and z forward (OpenCV's
convention); ``Pose.matrix()`` is the robot's *sensor* frame (x the heading p̂,
y left, z up). :func:`optical_pose` converts the one into the other.
"""
from __future__ import annotations

import numpy as np

from entromap.pose import Pose

# Columns of the optical axes (x right, y down, z forward) in the sensor frame
# (x heading, y left, z up).
OPTICAL_IN_SENSOR = np.array([[0.0, 0.0, 1.0, 0.0],
                              [-1.0, 0.0, 0.0, 0.0],
                              [0.0, -1.0, 0.0, 0.0],
                              [0.0, 0.0, 0.0, 1.0]])


def as_rigid_transform(T, name: str = "pose") -> np.ndarray:
    """Validate a 4x4 rigid transform (orthonormal rotation, last row 0 0 0 1).

    Parameters
    ----------
    T : array_like, shape (4, 4)
    name : str
        Argument name used in the error message.

    Returns
    -------
    numpy.ndarray
        ``T`` as float64.

    Raises
    ------
    ValueError
        If ``T`` is not a finite 4x4 rigid transform.
    """
    try:
        arr = np.asarray(T, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a 4x4 numeric matrix, got {type(T).__name__}") from exc
    if arr.shape != (4, 4):
        raise ValueError(f"{name} must have shape (4, 4), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite")
    if not np.allclose(arr[3], [0.0, 0.0, 0.0, 1.0]):
        raise ValueError(f"{name} must have last row [0, 0, 0, 1], got {arr[3].tolist()}")
    R = arr[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise ValueError(f"{name} must have a proper orthonormal rotation block")
    return arr


def optical_pose(sensor_pose) -> np.ndarray:
    """World-from-optical 4x4 transform of a camera whose sensor pose is given.

    Parameters
    ----------
    sensor_pose : Pose or array_like, shape (4, 4)
        The sensor pose Y (heading p̂ along the optical axis), or its
        world-from-sensor matrix as returned by :meth:`Pose.matrix`.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
    """
    T = sensor_pose.matrix() if isinstance(sensor_pose, Pose) else as_rigid_transform(sensor_pose, "sensor_pose")
    return T @ OPTICAL_IN_SENSOR
