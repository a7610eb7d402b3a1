"""entromap.visibility_estimate: (r̂, α̂) from a batch, eq. (14), without the stereo pipeline's libraries."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from entromap.visibility_estimate import measured_visibility


def test_measured_visibility_eq14_on_a_hand_made_batch():
    origin = np.array([1.0, 2.0, 0.5])
    heading = np.array([0.0, 2.0, 0.0])                      # not unit: normalised inside
    v = np.array([[0.0, 3.0, 0.0],                          # on the heading, 3 m
                  [1.0, 1.0, 0.0],                          # 45 degrees, sqrt(2) m
                  [0.0, 1.0, -np.sqrt(3.0)]])               # 60 degrees below, 2 m
    r_hat, alpha_hat = measured_visibility(origin + v, origin, heading)
    assert r_hat == pytest.approx((3.0 + np.sqrt(2.0) + 2.0) / 3)
    assert alpha_hat == pytest.approx(np.radians(60.0))
    # one point behind the sensor sets alpha_hat to its angle
    _, alpha_back = measured_visibility(origin + np.vstack([v, [[0.0, -1.0, 0.0]]]), origin, heading)
    assert alpha_back == pytest.approx(np.pi)


def test_measured_visibility_bad_input():
    with pytest.raises(ValueError, match="at least one"):
        measured_visibility(np.empty((0, 3)), np.zeros(3), [1.0, 0, 0])
    with pytest.raises(ValueError, match="heading"):
        measured_visibility(np.ones((2, 3)), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match="at the origin"):
        measured_visibility(np.zeros((2, 3)), np.zeros(3), [1.0, 0, 0])
    with pytest.raises(ValueError, match="points"):
        measured_visibility(np.full((2, 3), np.nan), np.zeros(3), [1.0, 0, 0])
    with pytest.raises(ValueError, match="origin"):
        measured_visibility(np.ones((2, 3)), [0.0, np.inf, 0.0], [1.0, 0, 0])


def test_the_survey_controller_imports_neither_opencv_nor_open3d():
    code = ("import sys, entromap.agent, entromap.explore; "
            "heavy = sorted({'cv2', 'open3d'} & set(sys.modules)); assert not heavy, heavy")
    proc = subprocess.run([sys.executable, "-c", code], cwd=Path(__file__).parents[2], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
