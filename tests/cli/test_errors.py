"""File-system errors and Ctrl-C at the command line: one line naming the path and the cause, a
non-zero exit, nothing half-written; messages name the real culprit, with long values shortened."""
import os
import signal
import stat
import subprocess
import sys
import time

import pytest
from click.testing import CliRunner
from hostile import CHECKOUT, disk_limit, entromap
from room_maps import wall_and_floor_map

from cli.main import main
from entromap import VoxelMap

LONG = "n" * 300            # longer than a file name may be


@pytest.fixture(scope="module")
def saved_map(tmp_path_factory):
    path = tmp_path_factory.mktemp("map") / "room.npz"
    wall_and_floor_map(scans=1, points=500).save(path)
    return path


def _one_line_error(result, *texts):
    assert result.exit_code == 1 and isinstance(result.exception, SystemExit), result.output
    assert result.output.startswith("Error: ") and result.output.count("\n") == 1, result.output
    for text in texts:
        assert text in result.output, result.output


def test_export_to_a_name_the_file_system_refuses_is_one_line(saved_map, tmp_path):
    result = CliRunner().invoke(main, ["export", str(saved_map), str(tmp_path / f"{LONG}.ply")])
    _one_line_error(result, "cannot write", "File name too long")
    assert len(result.output) < 300 and list(tmp_path.iterdir()) == []


def test_report_on_a_full_disk_is_one_line_and_keeps_the_previous_report(saved_map, tmp_path):
    from labsim.mission.html_report import PICTURES, PNG_MAGIC

    run = tmp_path / "run"
    run.mkdir()
    (run / "summary.json").write_text('{"world": "lab"}')
    for name, _ in PICTURES:
        (run / name).write_bytes(PNG_MAGIC + bytes(64))
    (run / "map.npz").write_bytes(saved_map.read_bytes())
    (run / "report.html").write_text("the previous report")
    with disk_limit(1000):
        result = CliRunner().invoke(main, ["report", str(run)])
    _one_line_error(result, f"cannot write {run / 'report.html'}: File too large")
    assert (run / "report.html").read_text() == "the previous report"
    assert not [p for p in run.iterdir() if ".partial-" in p.name]


def test_an_output_that_is_a_device_fifo_or_folder_is_not_replaced(saved_map, tmp_path):
    """As root, the rename would replace /dev/full itself."""
    os.mkfifo(tmp_path / "pipe.ply")
    result = CliRunner().invoke(main, ["export", str(saved_map), str(tmp_path / "pipe.ply")])
    _one_line_error(result, f"cannot write {tmp_path / 'pipe.ply'}: it exists and is not a regular file")
    (tmp_path / "dir.npz").mkdir()
    with pytest.raises(ValueError, match="exists and is not a regular file"):
        VoxelMap.load(saved_map).save(tmp_path / "dir.npz")
    assert stat.S_ISFIFO(os.stat(tmp_path / "pipe.ply").st_mode) and (tmp_path / "dir.npz").is_dir()


def test_integrate_on_a_full_disk_is_one_line_and_keeps_the_previous_map(tmp_path):
    graph = tmp_path / "g.txt"
    graph.write_text("NODE 0 0 0 0 0 0\n" + "".join(f"{x} {y} 1\n" for x in range(-20, 20) for y in range(-20, 20)))
    out = tmp_path / "m.npz"
    out.write_bytes(b"the previous map")
    with disk_limit(2000):
        result = CliRunner().invoke(main, ["integrate", str(graph), "--out", str(out), "--quiet"])
    _one_line_error(result, f"cannot write {out}: File too large")
    assert out.read_bytes() == b"the previous map" and sorted(p.name for p in tmp_path.iterdir()) == ["g.txt", "m.npz"]


@pytest.mark.parametrize("length", [300, 10_000])
def test_a_long_world_name_fails_as_a_world_name_shortened(tmp_path, length):
    result = CliRunner().invoke(main, ["mission", "--world", "w" * length, "--out", str(tmp_path / "run"), "--quiet"])
    _one_line_error(result, "unknown world 'wwww")
    assert "cannot write" not in result.output and len(result.output) < 400


def test_a_long_option_value_is_shortened_in_clicks_own_messages():
    result = CliRunner().invoke(main, ["export", "--color-by", "c" * 10_000, "a.npz", "b.ply"])
    assert result.exit_code == 2 and "more)" in result.output and len(result.output) < 1000


def test_ctrl_c_that_click_catches_while_it_parses_exits_130_not_1():
    """The race the test below samples, made certain: the signal lands in click's make_context, where
    click turns it into its "Aborted!" and exit 1."""
    code = ("import signal, sys; import click.core as c; make = c.Command.make_context\n"
            "def late(self, *a, **k):\n    signal.raise_signal(signal.SIGINT)\n    return make(self, *a, **k)\n"
            "c.Command.make_context = late; sys.argv = ['entromap', 'info', 'no.npz']\n"
            "from cli.__main__ import run; run()")
    p = subprocess.run([sys.executable, "-c", code], cwd=CHECKOUT, capture_output=True, text=True, timeout=60)
    assert p.returncode == 130 and "Traceback" not in p.stderr, (p.returncode, p.stderr)


@pytest.mark.slow      # 25 processes
def test_ctrl_c_while_the_command_line_starts_prints_no_traceback(saved_map):
    """From the moment the entry point runs (`entromap` is cli.__main__:run; the process says 'go' a few
    bytecodes before, so the first delay leaves those to a loaded machine) to the command's end: cli.main's imports of click and
    the libraries took the first 50 ms."""
    code = (f"import sys; sys.argv = ['entromap', 'info', {str(saved_map)!r}]; from cli.__main__ import run; "
            "sys.stdout.write('go\\n'); sys.stdout.flush(); run()")
    for delay_ms in range(9, 100, 4):   # 'go' comes a few bytecodes before run(): a signal in between is Python's
        p = subprocess.Popen([sys.executable, "-c", code], cwd=CHECKOUT, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        p.stdout.readline()
        time.sleep(delay_ms / 1000)
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
        assert "Traceback" not in err and "KeyboardInterrupt" not in err, (delay_ms, err)
        assert p.returncode in (0, 130), (delay_ms, p.returncode, err)      # 0: it had finished


@pytest.mark.slow      # the command in its own process (5 s)
def test_compare_into_a_folder_it_cannot_write_fails_before_any_run(tmp_path):
    """Else the first run ran in full and was lost when its record could not be written."""
    out = tmp_path / "c"
    out.mkdir(mode=0o555)
    result = entromap(["compare", "--world", "box", "--robots", "1", "--strategies", "coordinated", "--seeds", "1",
                       "--max-time", "600", "--out", out], read_only_modes=True, timeout=60)
    assert result.returncode == 1 and "Traceback" not in result.stderr, result.stderr
    assert f"cannot write into output folder {out}: Permission denied" in result.stderr
    assert "1 runs" not in result.stderr and list(out.iterdir()) == []


def test_a_ctrl_c_that_python_wraps_while_a_module_imports_is_a_quiet_exit_130():
    """A Ctrl-C in a class body's __set_name__ reaches the entry point as a RuntimeError caused by it."""
    code = ("import signal, sys; import click.core as c; make = c.Command.make_context\n"
            "class Named:\n    def __set_name__(self, owner, name):\n        signal.raise_signal(signal.SIGINT)\n"
            "def late(self, *a, **k):\n    type('Owner', (), {'x': Named()})\n    return make(self, *a, **k)\n"
            "c.Command.make_context = late; sys.argv = ['entromap', 'info', 'no.npz']\n"
            "from cli.__main__ import run; run()")
    p = subprocess.run([sys.executable, "-c", code], cwd=CHECKOUT, capture_output=True, text=True, timeout=60)
    assert p.returncode == 130 and "Traceback" not in p.stderr, (p.returncode, p.stderr)


def test_a_ctrl_c_in_a_callback_python_cannot_raise_through_prints_no_traceback():
    """A Ctrl-C that lands in a weakref callback (an import lock's, say) is reported, not raised: the
    command goes on and prints nothing of it."""
    code = ("import signal, sys, weakref; import click.core as c; make = c.Command.make_context\n"
            "class Thing:\n    pass\n"
            "def late(self, *a, **k):\n    t = Thing(); ref = weakref.ref(t, lambda r: signal.raise_signal(signal.SIGINT))\n"
            "    del t\n    return make(self, *a, **k)\n"
            "c.Command.make_context = late; sys.argv = ['entromap', '--help']\n"
            "from cli.__main__ import run; run()")
    p = subprocess.run([sys.executable, "-c", code], cwd=CHECKOUT, capture_output=True, text=True, timeout=60)
    assert p.returncode in (0, 130) and "Traceback" not in p.stderr and "Exception ignored" not in p.stderr, \
        (p.returncode, p.stderr)
