"""The mission command's progress: phases, a bar towards the nearer stop, closing lines, no banner."""
import io
import math
import subprocess
import sys
from pathlib import Path

import pytest

from cli.progress import COMPILING, LOADING, WRITING, MissionProgress, closing_lines, completion, eta_s


@pytest.mark.parametrize("time_s, fraction, expected", [
    (0.0, 1.0, (0.0, "entropy")),
    (100.0, 0.75, (0.5, "entropy")),          # half-way from 1 to 0.5, far from the 3 600 s limit
    (2700.0, 0.9, (0.75, "time")),            # the limit is nearer than the entropy stop
    (4000.0, 0.4, (1.0, "entropy")),          # past both: a full bar
])
def test_the_bar_shows_the_nearer_stop(time_s, fraction, expected):
    done, nearer = completion(time_s, fraction, stop_fraction=0.5, max_time_s=3600.0)
    assert (pytest.approx(done), nearer) == expected


def _curve(fraction, stop_fraction=0.5, end_s=3000.0):
    """(wall s, completion) samples a second apart of an H/H0 curve, and the wall time it reaches the stop."""
    samples = [(float(w), completion(0.0, fraction(w), stop_fraction, 3600.0)[0]) for w in range(int(end_s))]
    return samples, next(w for w, done in samples if done >= 1.0)


def _mean_pace_eta(samples):
    (start, _), (now, done) = samples[0], samples[-1]
    return (1 - done) * (now - start) / done


def _last_third_pace_eta(samples):
    (start, _), (now, done) = samples[0], samples[-1]
    then = now - (now - start) / 3
    before = next(d for w, d in samples if w >= then)
    return (1 - done) * (now - then) / (done - before)


def test_the_eta_of_a_steady_pace_is_exact():
    steady = [(float(w), w / 100) for w in range(0, 51)]          # 1 % a second: 50 s left at 50 %
    assert eta_s(steady) == pytest.approx(50.0)
    assert eta_s(steady[:1]) is None and eta_s(steady[:3]) is None          # too soon to tell
    assert eta_s([(float(w), 0.2) for w in range(10)]) is None              # no gain yet
    stalled = [(float(w), min(w, 6) / 10 + 1e-12 * w) for w in range(10)]
    assert eta_s(stalled) is None                                           # all but stalled: no estimate


@pytest.mark.parametrize("name, fraction", [
    ("exponential decay", lambda w: math.exp(-w / 300)),
    ("exponential decay to a floor near the stop", lambda w: 0.4 + 0.6 * math.exp(-w / 300)),
    ("slower than exponential", lambda w: 1 - 0.12 * math.log1p(w / 10)),
])
def test_the_eta_of_a_slowing_entropy_within_30_percent_once_a_third_has_passed(name, fraction):
    samples, end = _curve(fraction)
    for share in (1 / 3, 1 / 2, 3 / 4):
        now = int(share * end)
        assert eta_s(samples[:now + 1]) == pytest.approx(end - now, rel=0.3), (name, share)
    now = int(end // 3)
    if name == "exponential decay to a floor near the stop":      # where the pace so far promises too soon
        assert _mean_pace_eta(samples[:now + 1]) < 0.5 * (end - now)
        assert _last_third_pace_eta(samples[:now + 1]) < 0.7 * (end - now)


class _Log(io.StringIO):
    def isatty(self):
        return False


def test_off_a_terminal_a_line_per_phase_and_per_tenth():
    log = _Log()
    with MissionProgress(stream=log) as progress:
        progress.aim(0.5, 3600.0)
        progress.on_loaded(0.0)
        for k in range(1, 101):                  # H/H0 from 1 down to 0.5 in 100 cycles
            progress(float(k), 1.0 - 0.005 * k)
        progress.writing()
    lines = log.getvalue().splitlines()
    assert [LOADING in lines[0], COMPILING in lines[1], WRITING in lines[-1]] == [True, True, True]
    shares = [int(line.split("]")[1].split("%")[0]) for line in lines[2:-1]]
    assert len(shares) == 10 and all(10 * k <= s <= 10 * k + 1 for k, s in enumerate(shares, 1)), lines
    assert "H/H0 0.500 → 0.5" in lines[-2]


def test_quiet_prints_nothing():
    log = _Log()
    with MissionProgress(quiet=True, stream=log) as progress:
        progress.on_loaded(0.0)
        progress(10.0, 0.9)
        progress.writing()
    assert log.getvalue() == ""


def test_closing_lines_name_the_outputs_and_the_next_commands():
    text = "\n".join(closing_lines("runs/box", record_name="m.rrd"))
    for part in ("runs/box/:", "report.html", "map.ply", "MeshLab", "entromap info runs/box/map.npz",
                 "entromap export runs/box/map.npz runs/box/map.bt", "entromap view runs/box",
                 "entromap mission --config runs/box/config.toml"):
        assert part in text, part
    assert "entromap view" not in "\n".join(closing_lines("runs/box"))


def test_no_pybullet_banner_and_light_imports():
    code = ("import sys, labsim.bullet, entromap.io; from entromap import VoxelMap; "
            "print(sorted(m for m in ('open3d', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "pybullet build time" not in out.stdout + out.stderr
    assert out.stdout.strip() == "[]"        # `info` and reading a map start without them


def test_the_help_of_mission_and_compare_loads_none_of_open3d_pybullet_numba_scipy():
    code = ("import sys; from click.testing import CliRunner; from cli.main import main; "
            "outs = [CliRunner().invoke(main, [c, '--help']).output for c in ('mission', 'compare')]; "
            "assert 'information-rate-assigned-uncoordinated' in outs[0], outs[0]; "
            "print(sorted(m for m in ('open3d', 'pybullet', 'matplotlib', 'numba', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=Path(__file__).resolve().parents[2])
    assert out.stdout.strip() == "[]", out.stdout + out.stderr
