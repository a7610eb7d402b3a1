"""The table cache: what a process reads back is what it would have built, and a bad file is rebuilt."""
import numpy as np
import pytest

from entromap import cache, sensor_model
from entromap.sensor_model import SensorModel, built_tables


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_tables_read_back_are_those_built(folder, monkeypatch):
    model = SensorModel(count_cap=40, p_false_alarm=0.07)
    built = built_tables(model, 16)
    first = model.tables(16)                                   # builds and writes
    assert len(list(folder.glob("tables-*.npz"))) == 1
    monkeypatch.setattr(sensor_model, "built_tables", lambda *a: pytest.fail("built again, not read"))
    second = SensorModel(count_cap=40, p_false_alarm=0.07, evidence="per-scan").tables(16)   # same tables: reads
    assert len(list(folder.glob("tables-*.npz"))) == 1
    for a, b, c in zip(built, first, second):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a, c)
        assert not c.flags.writeable
    monkeypatch.undo()
    monkeypatch.setenv(cache.CACHE_ENV, str(folder))
    SensorModel(count_cap=41, p_false_alarm=0.07).tables(16)
    assert len(list(folder.glob("tables-*.npz"))) == 2          # another cap, another file


@pytest.mark.parametrize("damage", [b"", b"not a zip", None])
def test_a_damaged_or_foreign_file_is_rebuilt(folder, damage):
    calls = []

    def build():
        calls.append(1)
        return np.ones((3, 3)), np.zeros((3, 3))
    cache.cached_arrays("t", {"k": 1}, build, ((3, 3), (3, 3)))
    path, = folder.glob("t-*.npz")
    if damage is None:                                  # a whole file of other shapes
        np.savez(path, a0=np.ones((2, 2)), a1=np.ones((2, 2)))
    else:
        path.write_bytes(damage)
    again = cache.cached_arrays("t", {"k": 1}, build, ((3, 3), (3, 3)))
    assert len(calls) == 2 and again[0].shape == (3, 3)
    assert cache.cached_arrays("t", {"k": 1}, build, ((3, 3), (3, 3)))[1].sum() == 0 and len(calls) == 2


def test_caching_off_or_unwritable_still_builds(tmp_path, monkeypatch):
    monkeypatch.setenv(cache.CACHE_ENV, "off")
    assert cache.cache_folder() is None
    assert cache.cached_arrays("t", {}, lambda: (np.ones(2),), ((2,),))[0].tolist() == [1, 1]
    blocker = tmp_path / "file"
    blocker.write_text("a file where the folder would be")
    monkeypatch.setenv(cache.CACHE_ENV, str(blocker / "cache"))
    assert cache.cached_arrays("t", {}, lambda: (np.ones(2),), ((2,),))[0].tolist() == [1, 1]
    assert list(tmp_path.iterdir()) == [blocker]


def test_the_folder_follows_xdg_unless_chosen(monkeypatch, tmp_path):
    monkeypatch.delenv(cache.CACHE_ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache.cache_folder() == tmp_path / "entromap"
