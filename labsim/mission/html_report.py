"""A mission's one-page report: ``report.html``, self-contained (no network).

It holds the summary (``summary.json``) as tables, ``entropy.png`` and ``mission.png`` as data
URIs, and an interactive 3-D view of the final team map (``map.npz``): its occupied voxels as
instanced cubes drawn by a small WebGL2 viewer (``viewer.js`` beside this module) written inline,
with the voxel centres and colours embedded as base64.
"""
from __future__ import annotations

import base64
import html
import json
from pathlib import Path

import numpy as np

from entromap.io.atomic import atomic_path
from entromap.io.files import read_text, regular_file
from entromap.io.mesh import occupied_rule, occupied_voxels
from entromap.map import VoxelMap

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PICTURES = (("entropy.png", "Map entropy against simulated time"),
            ("mission.png", "The map, the robots' paths, viewpoints and gazes at several instants"))
HEADLINE = (("world", "World", "{}"), ("robots", "Robots", "{}"), ("strategy", "Exploration strategy", "{}"),
            ("sensor", "Range sensor", "{}"), ("seed", "Seed (start poses and noise)", "{}"),
            ("stop_reason", "Why the mission stopped", "{}"),
            ("mission_time_s", "Mission time (simulated)", "{:,.0f} s"),
            ("initial_entropy_bits", "Map entropy at the start", "{:,.0f} bits"),
            ("final_entropy_bits", "Map entropy at the end", "{:,.0f} bits"),
            ("final_entropy_fraction", "Entropy left, H / H0", "{:.1%}"),
            ("accuracy.observed_share", "Volume observed", "{:.1%}"),
            ("accuracy.occupied_precision", "Occupied voxels that are obstacles (precision)", "{:.1%}"),
            ("accuracy.occupied_recall", "Obstacle voxels found (recall)", "{:.1%}"),
            ("wall_time_s", "Computer time", "{:,.1f} s"))
"""The summary figures a newcomer reads first: (summary.json key, dotted into tables; label; format)."""
STOP_REASONS = {"entropy_fraction": "the map's entropy fell to the stop fraction of its start",
                "time_limit": "the time limit", "all_done": "no robot had anything left to explore",
                "reachable_free_observed": "the robots had seen the free space they can reach",
                "interrupted": "interrupted (Ctrl-C)"}
MAX_VOXELS = 2_000_000
"""Most occupied voxels the page embeds (32 bytes of base64 each)."""


def write_report(run_dir, threshold: float | None = None, color_by: str = "coverage", out=None, name=None) -> Path:
    """Write ``run_dir/report.html`` (or ``out``) from a mission's output folder, titled ``name``
    (the folder's name by default); returns its path. The 3-D view shows the map's occupied voxels
    (:meth:`entromap.VoxelMap.occupied`: the robots' own rule, or E[C] > ``threshold``)."""
    d = Path(run_dir)
    if not d.is_dir():
        raise ValueError(f"{d} is not a mission output folder (not a folder)")
    summary = _summary(d / "summary.json")
    pictures = [(name, caption, _png(d / name)) for name, caption in PICTURES]
    m = VoxelMap.load(d / "map.npz")
    centres, colors = occupied_voxels(m, threshold, color_by)
    if len(centres) > MAX_VOXELS:
        raise ValueError(f"{d / 'map.npz'}: {len(centres)} occupied voxels are more than the report embeds "
                         f"({MAX_VOXELS}); raise the threshold")
    lowest = m.model.obstacle_coverage if threshold is None else threshold    # the colour scale's low end
    page = _page(name or d.name, summary, pictures, m.voxel_size, centres, colors, occupied_rule(m, threshold),
                 lowest, color_by, m.bounds)
    target = Path(out) if out is not None else d / "report.html"
    with atomic_path(target, suffix=".html") as tmp:
        tmp.write_text(page, encoding="utf-8")
    return target


def _summary(path: Path) -> dict:
    if not path.exists():
        raise ValueError(f"{path} does not exist (is {path.parent} a mission output folder?)")
    try:
        data = json.loads(read_text(path, "summary"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path} is not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path} does not hold a JSON object")
    return data


def _png(path: Path) -> bytes:
    data = regular_file(path, "picture").read_bytes()
    if not data.startswith(PNG_MAGIC) or len(data) < 33:
        raise ValueError(f"{path} is not a PNG image")
    return data


def _rows(value, prefix: str = ""):
    """(dotted key, text) rows of a nested summary."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _rows(v, f"{prefix}.{k}" if prefix else str(k))
    else:
        yield prefix, _fmt(value)


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}" if abs(v) < 1e4 else f"{v:,.0f}"
    return "–" if v is None else str(v)


def _table(rows) -> str:
    body = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in rows)
    return f"<table>{body}</table>"


def _headline(summary: dict) -> list[tuple[str, str]]:
    """(label, text) of the :data:`HEADLINE` figures the summary has, in plain words and units."""
    out = []
    for key, label, form in HEADLINE:
        value = summary
        for part in key.split("."):
            value = value.get(part) if isinstance(value, dict) else None
        if value is None:
            continue
        if key == "stop_reason":
            value = STOP_REASONS.get(value, value)
        try:
            out.append((label, form.format(value)))
        except (TypeError, ValueError):        # a hand-edited summary: show what is there
            out.append((label, _fmt(value)))
    return out


def _legend(color_by: str, lowest: float) -> str:
    """The colour scale of the 3-D view as a bar with its two ends named."""
    from matplotlib import colormaps

    if color_by == "coverage":
        cmap, lo, ends = colormaps["viridis"], lowest, (f"E[C] = {lowest:g}: just over the threshold",
                                                            "E[C] = 1: surely occupied")
        title = "colour: expected coverage E[C] of the voxel (how sure the map is that it is occupied)"
    else:
        cmap, lo, ends = colormaps["magma"], 0.0, ("0 bits: certain", "log2 b bits: nothing known")
        title = "colour: the voxel's entropy H (how uncertain the map still is about it)"
    stops = ", ".join("rgb({},{},{})".format(*(round(255 * c) for c in cmap(v)[:3])) for v in np.linspace(lo, 1, 9))
    return (f'<div class="legend"><div>{html.escape(title)}</div>'
            f'<div class="legend-bar" style="background: linear-gradient(to right, {stops})"></div>'
            f'<div class="legend-ends"><span>{html.escape(ends[0])}</span><span>{html.escape(ends[1])}</span></div>'
            f'</div>')


def _page(name, summary, pictures, voxel_size, centres, colors, rule, lowest, color_by, bounds) -> str:
    head = _headline(summary)
    shown = {k.split(".")[0] for k, _, _ in HEADLINE if "." not in k}
    rest = [r for k, v in summary.items() if k not in shown for r in _rows(v, k)]
    data = json.dumps({
        "voxel_size": voxel_size,
        "bounds": None if bounds is None else [list(map(float, b)) for b in bounds],
        "centres": base64.b64encode(np.ascontiguousarray(centres, dtype="<f4").tobytes()).decode(),
        "colors": base64.b64encode(np.round(np.asarray(colors) * 255).astype(np.uint8).tobytes()).decode(),
    })
    figures = "".join(f'<figure><img alt="{html.escape(n)}" src="data:image/png;base64,'
                      f'{base64.b64encode(png).decode()}"><figcaption>{html.escape(c)} ({html.escape(n)})'
                      f'</figcaption></figure>' for n, c, png in pictures)
    viewer = (Path(__file__).with_name("viewer.js")).read_text(encoding="utf-8")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'">
<title>entromap mission {html.escape(name)}</title>
<style>
body {{ font: 14px/1.4 system-ui, sans-serif; margin: 1.5em auto; max-width: 1100px; color: #222; }}
h1 {{ font-size: 1.4em; }} h2 {{ font-size: 1.1em; margin-top: 1.6em; }}
table {{ border-collapse: collapse; margin: .5em 0; }} th, td {{ padding: 2px 10px; border-bottom: 1px solid #ddd; text-align: left; }}
th {{ font-weight: 600; }} td {{ font-variant-numeric: tabular-nums; }}
#map-view {{ position: relative; }}
#map-canvas {{ width: 100%; height: 520px; border: 1px solid #ccc; display: block; touch-action: none; }}
.axis-label {{ position: absolute; font-weight: 600; font-size: 12px; pointer-events: none;
               transform: translate(4px, -50%); }}
.legend {{ max-width: 520px; margin: .6em 0; color: #444; }} .legend-bar {{ height: 14px; border: 1px solid #bbb; }}
.legend-ends {{ display: flex; justify-content: space-between; font-size: 12px; }}
figure {{ margin: 1em 0; }} figure img {{ max-width: 100%; }} figcaption {{ color: #555; }}
details summary {{ cursor: pointer; }}
</style></head><body>
<h1>entromap mission {html.escape(name)}</h1>
{_table(head)}
<h2>The final team map</h2>
<p>Each cube is a {voxel_size:g} m voxel the robots' map believes occupied ({html.escape(rule)}, with
E[C] the expected coverage): the obstacles as the robots saw them. Grey lines: the floor, in 1 m squares;
red, green, blue: the x, y and z axes, 1 m long.</p>
{_legend(color_by, lowest)}
<div id="map-view"><canvas id="map-canvas"></canvas></div>
<p id="map-status"></p>
<h2>Pictures</h2>
{figures}
<details><summary>Every figure of summary.json</summary>{_table(rest)}</details>
<script id="map-data" type="application/json">{data}</script>
<script>{viewer}</script>
</body></html>
"""
