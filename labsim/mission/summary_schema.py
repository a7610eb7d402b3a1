"""The fields of a mission's ``summary.json``, declared once: name, JSON type, unit and meaning.

The runner builds its summary in this order and refuses a field not declared here
(:func:`ordered`); the tests check a real mission's summary against the types
(:func:`problems`), and the user guide's page of the fields is rendered from here
(:func:`render_page`; ``python -m labsim.mission.summary_schema docs/guide/summary.md``
re-renders it). Two names depend on the configuration: ``{free}`` stands for
``free_volume_fraction`` and ``{reachable}`` for
:data:`labsim.mission.reachable.REACHABLE_FRACTION`, both formatted as ``0.9``.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

KINDS = ("integer", "number", "string", "object", "list of numbers")
"""The JSON types a field (or, for a field keyed by robot or fraction, each of its values) has."""


@dataclass(frozen=True)
class SummaryField:
    name: str
    kind: str
    """One of :data:`KINDS`."""
    unit: str
    meaning: str
    by: str | None = None
    """``"robot"``: an object keyed by robot id (``"0"``, ``"1"``, ...) whose values are of ``kind``;
    ``"fraction"``: keyed by each of ``report_fractions``."""
    nullable: bool = False
    """The value (or each keyed value) may be null: nothing to measure, or never reached."""
    wall_clock: bool = False
    """Measured on the machine's clock: a rerun with the same seed changes it."""
    provenance: bool = False
    """Says what produced the run, not what it did."""

    def type_text(self) -> str:
        value = f"{self.kind} or null" if self.nullable else self.kind
        return f"{self.by} → {value}" if self.by else value


_F = SummaryField   # the table below, short
SUMMARY = (
    _F("robots", "integer", "", "Team size."),
    _F("strategy", "string", "", "Exploration strategy (`mission --help` lists them)."),
    _F("sensor", "string", "", "Range sensor: `stereo` (rendered images, matched) or `raycast`."),
    _F("seed", "integer", "", "Seed of the start poses and every noise."),
    _F("world", "string", "", "The world's name."),
    _F("voxel_size_m", "number", "m", "Voxel edge of every map."),
    _F("bins", "integer", "", "Coverage bins of each voxel's pdf."),
    _F("initial_entropy_bits", "number", "bits", "Entropy H0 of the team map before the first batch."),
    _F("final_entropy_bits", "number", "bits", "Entropy of the team map at the end."),
    _F("final_entropy_fraction", "number", "", "Final entropy over the initial, H/H0."),
    _F("mission_time_s", "number", "s", "Simulated time at the end (at most `max_time_s`)."),
    _F("time_to_entropy_fraction_s", "number", "s",
       "When the team map's H/H0 first fell to each of `report_fractions` (null: never).", by="fraction",
       nullable=True),
    _F("viewpoints", "integer", "", "Viewpoints each robot selected and set off to.", by="robot"),
    _F("acquisitions", "integer", "", "Batches each robot acquired.", by="robot"),
    _F("distance_m", "number", "m", "Distance each robot drove.", by="robot"),
    _F("idle_s", "number", "s", "Simulated time each robot was done or could not move.", by="robot"),
    _F("done_at_s", "number", "s", "When each robot that is done at the end became done (those still working "
                                   "are not listed).", by="robot"),
    _F("path_planning_ms", "number", "ms", "Median wall time of a robot's path planning (null: it planned none).",
       by="robot", nullable=True, wall_clock=True),
    _F("robot_final_entropy_bits", "number", "bits", "Entropy of each robot's own map at the end.", by="robot"),
    _F("failed_at_s", "number", "s", "When each robot failed by a scheduled fault (others are not listed).",
       by="robot"),
    _F("messages", "object", "", "Per robot, per kind (`viewpoint`, `measurements`, `way`): the `count` and `bytes` it "
                                 "sent."),
    _F("messages_dropped", "integer", "", "Messages the bus dropped."),
    _F("message_rate", "object", "1/min, bytes/min",
       "`bytes_per_robot_per_min`, `messages_per_robot_per_min`, and the same per kind."),
    _F("radio", "object", "", "What the links did: `preset`, `delivery_ratio`, `bytes_per_robot_per_min` per "
                              "link state, `overflow`, `superseded`, `held` and each link's counts "
                              "([The radio](configuration.md#the-radio))."),
    _F("accuracy", "object", "", "The team map against the ground truth: `coverage_mae`, `calibration`, "
                                 "`calibration_error`, occupied precision and recall (within a voxel and "
                                 "`_strict`), `boundary_voxels`, `observed_share`, `observed_free_share`."),
    _F("time_to_{free}_free_observed_s", "number", "s",
       "When the team map first observed this share of the world's free volume (null: never).", nullable=True),
    _F("reachable_free_share", "number", "", "Share of the free volume a robot could see from a reachable place "
                                             "that the team map observed."),
    _F("time_to_{free}_reachable_free_observed_s", "number", "s",
       "When the team map first observed this share of the reachable free volume (null: never).", nullable=True),
    _F("time_to_{reachable}_reachable_free_observed_s", "number", "s",
       "The same at the higher share (null: never).", nullable=True),
    _F("observed_voxels", "integer", "", "Voxels each robot's own batches observed.", by="robot"),
    _F("overlap_rate", "number", "", "Σ of the robots' observed voxels over the team's, − 1: work done twice."),
    _F("workload_cv", "number", "", "Coefficient of variation of the robots' observed voxels."),
    _F("coordination_changed_share", "number", "",
       "Share of the sampled selections whose choice differs from the one made without teammates "
       "([Tracing](../tracing.md#did-coordination-change-anything); null: none sampled).", nullable=True),
    _F("redundant_entropy_bits", "number", "bits", "Entropy a robot removed within a minute of a teammate "
                                                   "removing it from the same voxels."),
    _F("stop_reason", "string", "", "`entropy_fraction`, `reachable_free_observed`, `all_done`, `time_limit` or "
                                    "`interrupted`."),
    _F("resumed_from_s", "list of numbers", "s", "Simulated times of the checkpoints the mission was resumed from."),
    _F("wall_time_s", "number", "s", "Wall time of the mission (with the time before each checkpoint resumed).",
       wall_clock=True),
    _F("versions", "object", "", "Version of each package that produced the run (`absent` if not installed).",
       provenance=True),
    _F("numpy_kernels", "string", "", "NumPy's kernels above x86-64-v3 the run used (empty: the x86-64-v3 ones "
                                      "every machine runs; others when NumPy was imported before entromap).",
       provenance=True),
)
WALL_CLOCK_FIELDS = tuple(f.name for f in SUMMARY if f.wall_clock)
PROVENANCE_FIELDS = tuple(f.name for f in SUMMARY if f.provenance)


def field_names(free: float, reachable: float) -> dict[str, SummaryField]:
    """Each field by its name in a mission with these fractions, in summary order."""
    return {f.name.format(free=f"{free:g}", reachable=f"{reachable:g}"): f for f in SUMMARY}


def ordered(values: dict, free: float, reachable: float) -> dict:
    """``values`` in the schema's order; ValueError naming any field missing or not declared here."""
    names = field_names(free, reachable)
    missing, extra = [n for n in names if n not in values], [n for n in values if n not in names]
    if missing or extra:
        raise ValueError(f"summary fields do not match labsim.mission.summary_schema: missing {missing}, "
                         f"undeclared {extra}")
    return {n: values[n] for n in names}


def problems(summary: dict, robots: int, report_fractions, free: float, reachable: float) -> list[str]:
    """Every way ``summary`` (as read back from summary.json) differs from the schema: fields missing or
    undeclared, values of the wrong type, keys that are no robot or fraction of the mission."""
    names = field_names(free, reachable)
    out = [f"{n}: missing" for n in names if n not in summary]
    out += [f"{n}: not declared" for n in summary if n not in names]
    keys = {"robot": {str(i) for i in range(robots)}, "fraction": {f"{f:g}" for f in report_fractions}}
    for name in names.keys() & summary.keys():
        spec, value = names[name], summary[name]
        if spec.by is None:
            values = [value]
        elif not isinstance(value, dict):
            out.append(f"{name}: not an object keyed by {spec.by}")
            continue
        else:
            values = list(value.values())
            stray = set(value) - keys[spec.by]
            if stray or (spec.by == "fraction" and set(value) != keys["fraction"]):
                out.append(f"{name}: keys {sorted(value)} are not the mission's {spec.by}s {sorted(keys[spec.by])}")
        out += [f"{name}: {v!r} is not {spec.type_text()}" for v in values
                if not (v is None and spec.nullable) and not _is(spec.kind, v)]
    return out


def _is(kind: str, v) -> bool:
    number = isinstance(v, (int, float)) and not isinstance(v, bool)
    return {"integer": isinstance(v, int) and not isinstance(v, bool), "number": number,
            "string": isinstance(v, str), "object": isinstance(v, dict),
            "list of numbers": isinstance(v, list) and all(_is("number", x) for x in v)}[kind]


def render_page() -> str:
    """The user guide's page of the summary's fields (docs/guide/summary.md)."""
    from labsim.mission.config import MissionConfig
    from labsim.mission.reachable import REACHABLE_FRACTION

    cfg = MissionConfig()
    fractions = ", ".join(f"{f:g}" for f in cfg.report_fractions)
    lines = ["# The summary", "",
             "<!-- rendered from labsim/mission/summary_schema.py: "
             "python -m labsim.mission.summary_schema docs/guide/summary.md -->", "",
             "Every mission writes `DIR/summary.json`: one JSON object with these fields, in this order. "
             "A type `robot → integer` is an object keyed by robot id (`\"0\"`, `\"1\"`, ...), "
             f"`fraction → number` one keyed by each of `report_fractions` ({fractions} by default). "
             f"In three names F stands for `free_volume_fraction` and R for {REACHABLE_FRACTION:g}: by default "
             f"`time_to_{cfg.free_volume_fraction:g}_free_observed_s`. Fields marked *clock* are measured on the machine's clock: the only "
             "ones a rerun with the same seed and package versions changes.", "",
             "| field | type | unit | meaning |", "|---|---|---|---|"]
    for f in SUMMARY:
        name = f.name.replace("{free}", "F").replace("{reachable}", "R")
        meaning = f.meaning + (" *clock*" if f.wall_clock else "")
        lines.append(f"| `{name}` | {f.type_text()} | {f.unit} | {meaning} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    page = Path(sys.argv[1])
    tmp = page.with_suffix(".tmp")
    tmp.write_text(render_page(), encoding="utf-8")
    tmp.replace(page)
