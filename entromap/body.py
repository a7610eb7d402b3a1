"""What the robot software knows of its own platform: a vertical cylinder carrying the sensor.

One description serves the planner (footprint and height band), reachability
(eq. 30) and the body filters; the simulator builds it from the platform's URDF
(:func:`labsim.robot.scout_body`), a real robot from its datasheet.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from entromap.validate import number, positive

CAMERA_WIDTH, CAMERA_HEIGHT, CAMERA_HFOV_DEG = 160, 120, 60.0
"""The Scout's stereo head (§VI): 160 × 120 px over a 60° horizontal field of view."""


def half_fovs(width: int = CAMERA_WIDTH, height: int = CAMERA_HEIGHT, hfov_deg: float = CAMERA_HFOV_DEG
              ) -> tuple[float, float]:
    """(vertical, horizontal) half fields of view, rad, of a pinhole camera of square pixels."""
    horizontal = math.radians(hfov_deg) / 2
    return math.atan(math.tan(horizontal) * height / width), horizontal


@dataclass(frozen=True)
class RobotBody:
    """A ground robot's body and sensor mount (SI units).

    The defaults are the Nomad Scout with its stereo head, as modelled in
    ``assets/robots/scout.urdf``.
    """

    radius_m: float = 0.205
    """Radius of the footprint (the body is a vertical cylinder standing on the floor), m."""
    height_m: float = 0.475
    """Top of the body above the floor, m."""
    sensor_forward_m: float = 0.1
    """How far ahead of the base centre the sensor sits, along the heading, m."""
    sensor_height_m: float = 0.44
    """Height of the sensor above the floor, m."""
    sensor_pitch_rad: float = 0.2094
    """Tilt of the sensor towards the floor (the Scout's stereo head: 12°), rad."""
    vertical_half_fov_rad: float = half_fovs()[0]
    """Half the camera's vertical field of view (the Scout's: 23.4°), rad."""
    horizontal_half_fov_rad: float = half_fovs()[1]
    """Half the camera's horizontal field of view (the Scout's: 30°), rad."""

    def __post_init__(self):
        positive("RobotBody.radius_m", self.radius_m)
        positive("RobotBody.height_m", self.height_m)
        number("RobotBody.sensor_forward_m", self.sensor_forward_m, -self.radius_m, self.radius_m)
        positive("RobotBody.sensor_height_m", self.sensor_height_m)
        number("RobotBody.sensor_pitch_rad", self.sensor_pitch_rad, -np.pi / 2, np.pi / 2)
        number("RobotBody.vertical_half_fov_rad", self.vertical_half_fov_rad, 0.0, np.pi / 2, lo_open=True)
        number("RobotBody.horizontal_half_fov_rad", self.horizontal_half_fov_rad, 0.0, np.pi, lo_open=True)

    def elevation_range(self) -> tuple[float, float]:
        """Lowest and highest elevation the sensor sees (rad): its pitch ± half its vertical field."""
        return -self.sensor_pitch_rad - self.vertical_half_fov_rad, -self.sensor_pitch_rad + self.vertical_half_fov_rad

    def base_from_sensor(self, sensor_xy, gaze_xy) -> np.ndarray:
        """Base centres (N, 2) that put the sensor at ``sensor_xy`` (N, 2) looking along ``gaze_xy`` (N, 2)."""
        sensor_xy = np.asarray(sensor_xy, dtype=np.float64).reshape(-1, 2)
        g = np.asarray(gaze_xy, dtype=np.float64).reshape(-1, 2)
        norm = np.sqrt(g[:, 0] * g[:, 0] + g[:, 1] * g[:, 1])[:, None]
        unit = np.divide(g, norm, out=np.zeros_like(g), where=norm > 0)
        return sensor_xy - self.sensor_forward_m * unit

    def base_of(self, sensor_position, yaw: float) -> np.ndarray:
        """The base centre (2,) under a sensor at ``sensor_position`` with heading ``yaw``
        (:meth:`base_from_sensor` of one pose, in scalars: it runs for every teammate of every batch)."""
        c, s = float(np.cos(yaw)), float(np.sin(yaw))
        norm = math.sqrt(c * c + s * s)
        x, y = float(sensor_position[0]), float(sensor_position[1])
        return np.array([x - self.sensor_forward_m * (c / norm), y - self.sensor_forward_m * (s / norm)])
