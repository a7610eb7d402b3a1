"""An output folder belongs to one run: its lock fails a second run at once, naming the first."""
import os
import subprocess
import sys

import pytest

from entromap.io.lock import LOCK, folder_lock


def test_a_second_lock_on_the_folder_fails_naming_the_holder(tmp_path):
    out = tmp_path / "run"
    with folder_lock(out):
        assert (out / LOCK).is_file()
        with pytest.raises(ValueError, match=f"output folder {out} is in use by process {os.getpid()} "):
            with folder_lock(out):
                pass
    assert not out.exists()            # made for the run, which wrote nothing: nothing is left
    with folder_lock(out):             # free again
        (out / "result").write_text("kept")
    assert [p.name for p in out.iterdir()] == ["result"]


@pytest.mark.slow      # a process importing entromap (3 s)
def test_the_lock_goes_with_a_killed_holder(tmp_path):
    """kill -9 leaves the lock file but not the lock: `mission --resume` can go on."""
    out = tmp_path / "run"
    code = (f"from entromap.io.lock import folder_lock; import os; held = folder_lock({str(out)!r}); "
            f"held.__enter__(); os._exit(9)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 9
    assert (out / LOCK).exists()       # left behind by the killed process, but not locked
    with folder_lock(out):
        pass


def test_a_folder_that_cannot_be_made_is_a_value_error(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(ValueError, match="cannot write into output folder"):
        with folder_lock(tmp_path / "file" / "run"):
            pass
