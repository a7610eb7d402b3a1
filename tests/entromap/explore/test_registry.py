"""The strategy registry: names known without the strategies' code, each resolving to its function."""
import subprocess
import sys
from pathlib import Path

import pytest

from entromap.explore.registry import DEFAULT_STRATEGY, EQ33_STRATEGIES, STRATEGIES, TEAM_AWARE, register_strategy

ROOT = Path(__file__).resolve().parents[3]


def test_the_names_come_without_numpy_numba_or_scipy():
    code = ("import sys; from entromap.explore.registry import STRATEGIES, DEFAULT_STRATEGY; "
            "assert DEFAULT_STRATEGY in STRATEGIES and len(list(STRATEGIES)) > 10; "
            "print(sorted(m for m in ('numpy', 'numba', 'scipy', 'entromap.map') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr


def test_each_declared_name_is_its_modules_function():
    assert DEFAULT_STRATEGY in STRATEGIES and TEAM_AWARE <= set(STRATEGIES) and EQ33_STRATEGIES <= set(STRATEGIES)
    for name in STRATEGIES:
        fn = STRATEGIES[name]
        assert fn.__name__ == name.replace("-", "_") and fn.__module__.startswith("entromap.explore."), name
    with pytest.raises(KeyError):
        STRATEGIES["coordinatd"]


def test_a_name_is_registered_once():
    with pytest.raises(ValueError, match="'coordinated' is already registered"):
        register_strategy("coordinated")(lambda ctx: None)
    with pytest.raises(ValueError, match="non-empty string"):
        register_strategy("")
    register_strategy("test-alone", team_aware=False, eq33=True)(fn := lambda ctx: None)
    try:
        assert STRATEGIES["test-alone"] is fn and list(STRATEGIES)[-1] == "test-alone"
        assert "test-alone" in EQ33_STRATEGIES and "test-alone" not in TEAM_AWARE
    finally:
        del STRATEGIES["test-alone"]
    assert "test-alone" not in STRATEGIES and "test-alone" not in EQ33_STRATEGIES
