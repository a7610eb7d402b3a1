"""File-system errors and Ctrl-C at the command line: one line naming the path and the cause, a
non-zero exit, nothing half-written; messages name the real culprit, with long values shortened."""
import signal
import subprocess
import sys
import time

import pytest
from click.testing import CliRunner
from hostile import CHECKOUT, disk_limit
from room_maps import wall_and_floor_map

from cli.main import main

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


def test_report_over_a_folder_is_one_line_and_leaves_no_staging_file(saved_map, tmp_path):
    from labsim.mission.html_report import PICTURES, PNG_MAGIC

    run = tmp_path / "run"
    run.mkdir()
    (run / "summary.json").write_text('{"world": "lab"}')
    for name, _ in PICTURES:
        (run / name).write_bytes(PNG_MAGIC + bytes(64))
    (run / "map.npz").write_bytes(saved_map.read_bytes())
    (run / "report.html").mkdir()             # what the report would replace is a folder
    result = CliRunner().invoke(main, ["report", str(run)])
    _one_line_error(result, f"cannot write {run / 'report.html'}: Is a directory")
    assert not [p for p in run.iterdir() if ".partial-" in p.name]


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
    result = CliRunner().invoke(main, ["mission", "--world", "w" * length, "--out", str(tmp_path / "run")])
    _one_line_error(result, "unknown world 'wwww")
    assert "cannot write" not in result.output and len(result.output) < 400


def test_a_long_option_value_is_shortened_in_clicks_own_messages():
    result = CliRunner().invoke(main, ["export", "--color-by", "c" * 10_000, "a.npz", "b.ply"])
    assert result.exit_code == 2 and "more)" in result.output and len(result.output) < 1000


@pytest.mark.slow      # 25 processes
def test_ctrl_c_while_the_command_line_starts_prints_no_traceback(saved_map):
    """From the moment the entry point runs (`entromap` is cli.__main__:run; the process says 'go' a few
    bytecodes before, hence the first delay of 1 ms) to the command's end: cli.main's imports of click and
    the libraries took the first 50 ms."""
    code = (f"import sys; sys.argv = ['entromap', 'info', {str(saved_map)!r}]; from cli.__main__ import run; "
            "sys.stdout.write('go\\n'); sys.stdout.flush(); run()")
    for delay_ms in range(1, 100, 4):
        p = subprocess.Popen([sys.executable, "-c", code], cwd=CHECKOUT, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        p.stdout.readline()
        time.sleep(delay_ms / 1000)
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
        assert "Traceback" not in err and "KeyboardInterrupt" not in err, (delay_ms, err)
        assert p.returncode in (0, 130), (delay_ms, p.returncode, err)      # 0: it had finished
