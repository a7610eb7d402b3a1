"""The behaviour pin: a short default mission's summary.json, field for field, against a stored one.

A refactor must leave the default mission event for event as it was; this test says which summary
field moved. Fields measured on the machine's clock (``WALL_CLOCK_FIELDS``) and the package versions
(``PROVENANCE_FIELDS``) are left out of the comparison; floats compare with a relative tolerance of
1e-9. The pin file records the versions it was pinned with: a mission is reproducible only with the
same versions (``requirements/*.lock``), so a failure names the packages that differ.

When behaviour changes on purpose (navigation, the evidence default, ...), re-pin with one command
and commit the new ``tests/data/mission_pin.json`` with the change that explains it::

    ENTROMAP_REPIN=1 .venv/bin/python -m pytest tests/labsim/test_mission_pin.py
"""
import json
import math
import os
from pathlib import Path

import pytest

from labsim.mission.config import MissionConfig
from labsim.mission.runner import PROVENANCE_FIELDS, WALL_CLOCK_FIELDS, MissionRunner
from labsim.provenance import package_versions

PIN = Path(__file__).resolve().parents[1] / "data" / "mission_pin.json"
CONFIG = dict(sensor="raycast", world="lab", robots=2, seed=0, max_time_s=150.0)
"""The default configuration but for the sensor (ray cast, to stay fast) and a 150 s limit."""
REL_TOL = 1e-9


def pinned_fields(summary: dict) -> dict:
    """The summary as summary.json holds it (a JSON round trip), less the wall-clock fields."""
    content = json.loads(json.dumps(summary))
    for key in (*WALL_CLOCK_FIELDS, *PROVENANCE_FIELDS):
        content.pop(key, None)
    return content


def differences(expected, actual, where="summary") -> list[str]:
    """Every place where ``actual`` differs from ``expected``, as 'field: expected → actual'."""
    if isinstance(expected, dict) and isinstance(actual, dict):
        out = [f"{where}.{k}: missing (pinned {expected[k]!r})" for k in expected if k not in actual]
        out += [f"{where}.{k}: not pinned (now {actual[k]!r})" for k in actual if k not in expected]
        for k in expected.keys() & actual.keys():
            out += differences(expected[k], actual[k], f"{where}.{k}")
        return out
    if isinstance(expected, list) and isinstance(actual, list):
        if len(expected) != len(actual):
            return [f"{where}: {len(expected)} items pinned, {len(actual)} now"]
        return [d for i, (e, a) in enumerate(zip(expected, actual)) for d in differences(e, a, f"{where}[{i}]")]
    numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (expected, actual))
    if numbers and (math.isclose(expected, actual, rel_tol=REL_TOL, abs_tol=0.0)
                    or (math.isnan(expected) and math.isnan(actual))):
        return []
    return [] if not numbers and expected == actual else [f"{where}: {expected!r} → {actual!r}"]


def test_comparison_names_the_field_that_moved():
    pinned = {"a": 1.0, "b": {"c": [1, 2.0]}, "d": None, "e": float("nan")}
    assert differences(pinned, json.loads(json.dumps(pinned))) == []
    assert differences(pinned, {**pinned, "a": 1.0 + 1e-12}) == []
    assert differences(pinned, {**pinned, "a": 1.0 + 1e-6}) == ["summary.a: 1.0 → 1.000001"]
    assert differences(pinned, {**pinned, "b": {"c": [1, 3.0]}}) == ["summary.b.c[1]: 2.0 → 3.0"]
    assert differences(pinned, {**pinned, "d": 0}) == ["summary.d: None → 0"]
    assert differences(pinned, {k: v for k, v in pinned.items() if k != "d"}) == ["summary.d: missing (pinned None)"]


@pytest.mark.slow     # a whole mission (about 8 s)
def test_default_mission_runs_as_pinned():
    summary = pinned_fields(MissionRunner(MissionConfig(**CONFIG)).run().summary)
    if os.environ.get("ENTROMAP_REPIN") == "1":
        PIN.parent.mkdir(exist_ok=True)
        tmp = PIN.with_suffix(".tmp")
        tmp.write_text(json.dumps({"config": CONFIG, "versions": package_versions(), "summary": summary},
                                  indent=1) + "\n")
        tmp.replace(PIN)
    pinned = json.loads(PIN.read_text())
    assert pinned["config"] == CONFIG, f"{PIN} was pinned with another configuration: re-pin"
    diff = differences(pinned["summary"], summary)
    moved = {name: f"{v} → {package_versions().get(name)}" for name, v in pinned["versions"].items()
             if package_versions().get(name) != v}
    assert not diff, (f"{len(diff)} summary field(s) differ from {PIN.name} "
                      f"(re-pin with ENTROMAP_REPIN=1 if on purpose)"
                      + (f"; pinned with other package versions: {moved}" if moved else "")
                      + ":\n" + "\n".join(diff[:30]))
