"""summary.json's fields, declared once: the check names what is wrong, and the guide's page is the schema's."""
import json
from pathlib import Path

import pytest

from labsim.mission.config import MissionConfig
from labsim.mission.reachable import REACHABLE_FRACTION
from labsim.mission.summary_schema import SUMMARY, field_names, ordered, problems, render_page

ROOT = Path(__file__).resolve().parents[2]
CFG = MissionConfig()


def _pinned_summary() -> dict:
    """A real two-robot mission's summary (the behaviour pin's), with the fields the pin leaves out."""
    summary = json.loads((ROOT / "tests" / "data" / "mission_pin.json").read_text())["summary"]
    return {**summary, "path_planning_ms": {"0": 12.5, "1": None}, "wall_time_s": 8.0, "versions": {"numpy": "2"},
            "numpy_kernels": ""}


def _problems(summary):
    return problems(summary, 2, CFG.report_fractions, CFG.free_volume_fraction, REACHABLE_FRACTION)


def test_a_real_summary_has_no_problems_and_is_in_schema_order():
    summary = _pinned_summary()
    assert _problems(summary) == []
    names = field_names(CFG.free_volume_fraction, REACHABLE_FRACTION)
    assert list(ordered(summary, CFG.free_volume_fraction, REACHABLE_FRACTION)) == list(names) == \
        [n for n in names if n in summary]


@pytest.mark.parametrize("change, problem", [
    (lambda s: s.pop("overlap_rate"), "overlap_rate: missing"),
    (lambda s: s.update(extra=1), "extra: not declared"),
    (lambda s: s.update(robots=2.0), "robots: 2.0 is not integer"),
    (lambda s: s.update(stop_reason=None), "stop_reason: None is not string"),
    (lambda s: s.update(viewpoints={"0": 27, "1": "29"}), "viewpoints: '29' is not robot → integer"),
    (lambda s: s.update(distance_m={"0": 1.0, "2": 1.0}), "distance_m: keys ['0', '2'] are not the mission's robots"),
    (lambda s: s["time_to_entropy_fraction_s"].pop("0.3"), "time_to_entropy_fraction_s: keys"),
    (lambda s: s.update(resumed_from_s=[1.0, "x"]), "resumed_from_s: [1.0, 'x'] is not list of numbers"),
    (lambda s: s.update(idle_s=[0.0, 0.0]), "idle_s: not an object keyed by robot"),
])
def test_problems_name_the_field_and_what_is_wrong(change, problem):
    summary = _pinned_summary()
    change(summary)
    found = _problems(summary)
    assert len(found) == 1 and found[0].startswith(problem), found


def test_nullable_fields_take_null_and_others_do_not():
    summary = _pinned_summary()
    summary.update(coordination_changed_share=None, **{f"time_to_{CFG.free_volume_fraction:g}_free_observed_s": None})
    assert _problems(summary) == []
    summary["reachable_free_share"] = None
    assert _problems(summary) == ["reachable_free_share: None is not number"]


def test_the_runner_cannot_write_an_undeclared_field():
    summary = _pinned_summary()
    with pytest.raises(ValueError, match=r"missing \['robots'\], undeclared \['team'\]"):
        ordered({**{k: v for k, v in summary.items() if k != "robots"}, "team": 2}, CFG.free_volume_fraction,
                REACHABLE_FRACTION)


def test_the_guides_page_is_rendered_from_the_schema():
    page = (ROOT / "docs" / "guide" / "summary.md").read_text(encoding="utf-8")
    assert page == render_page(), "re-render: python -m labsim.mission.summary_schema docs/guide/summary.md"
    rows = [line.split("|")[1].strip().strip("`") for line in page.splitlines() if line.startswith("| `")]
    assert len(rows) == len(SUMMARY) and "time_to_F_free_observed_s" in rows and "versions" in rows
