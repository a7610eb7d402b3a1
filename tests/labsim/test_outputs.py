"""A mission's output folder: checked, written into and locked before the mission runs; never given
files of someone else's, and never taken from another run."""
import pytest
from click.testing import CliRunner
from hostile import entromap

from cli.main import main
from entromap.io.lock import LOCK, folder_lock
from labsim.mission.checkpoint import CHECKPOINT
from labsim.mission.outputs import claimed_output_dir, write_outputs

SHORT = ["--sensor", "raycast", "--world", "box", "--max-time", "5", "--quiet"]


def test_a_second_mission_on_a_folder_in_use_fails_at_once_naming_the_first(tmp_path):
    out = tmp_path / "run"
    with folder_lock(out):
        result = CliRunner().invoke(main, ["mission", *SHORT, "--out", str(out)])
        assert result.exit_code == 1 and isinstance(result.exception, SystemExit), result.output
        assert f"output folder {out} is in use by process" in result.output
        assert [p.name for p in out.iterdir()] == [LOCK]          # nothing of the second run


def test_a_file_dropped_into_a_running_missions_folder_is_named_with_the_checkpoint_and_the_resume(tmp_path):
    out = tmp_path / "run"
    with claimed_output_dir(out):
        (out / CHECKPOINT).write_bytes(b"the mission's checkpoint")
        (out / "notes.txt").write_text("someone's")
        with pytest.raises(ValueError) as caught:
            write_outputs(None, out, None)           # refused before the result is looked at
    message = str(caught.value)
    assert "notes.txt" in message and str(out / CHECKPOINT) in message
    assert f"entromap mission --resume {out}" in message
    assert sorted(p.name for p in out.iterdir()) == [CHECKPOINT, "notes.txt"]


def test_a_killed_missions_lock_file_does_not_make_its_folder_unusable(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / LOCK).write_text("process 1 (`entromap mission`)")      # left by a kill -9
    with claimed_output_dir(out):
        pass
    (out / CHECKPOINT).write_bytes(b"ck")
    with claimed_output_dir(out, checkpoint_ok=True):
        pass
    with pytest.raises(ValueError, match="--resume"):
        with claimed_output_dir(out):
            pass


@pytest.mark.slow     # the command in its own process (4 s)
def test_a_read_only_output_folder_fails_before_the_mission_runs(tmp_path):
    out = tmp_path / "ro"
    out.mkdir(mode=0o555)
    result = entromap(["mission", *SHORT, "--max-time", "3600", "--out", out], read_only_modes=True, timeout=60)
    assert result.returncode == 1 and "Traceback" not in result.stderr, result.stderr
    assert f"cannot write into output folder {out}: Permission denied" in result.stderr
    assert list(out.iterdir()) == []


@pytest.mark.slow     # the command in its own process (4 s)
def test_from_a_read_only_folder_the_message_names_the_folder_it_cannot_make(tmp_path):
    cwd = tmp_path / "ro"
    cwd.mkdir(mode=0o555)
    result = entromap(["mission", *SHORT], cwd=cwd, read_only_modes=True, timeout=60)
    assert result.returncode == 1 and "Traceback" not in result.stderr, result.stderr
    assert "cannot write runs: Permission denied" in result.stderr and "None" not in result.stderr
