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
from entromap.io.mesh import occupied_voxels
from entromap.map import VoxelMap

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PICTURES = (("entropy.png", "Map entropy against simulated time"),
            ("mission.png", "The map, the robots' paths, viewpoints and gazes at several instants"))
HEADLINE = ("world", "robots", "strategy", "sensor", "seed", "stop_reason", "mission_time_s",
            "initial_entropy_bits", "final_entropy_bits", "final_entropy_fraction", "wall_time_s")
MAX_VOXELS = 2_000_000
"""Most occupied voxels the page embeds (32 bytes of base64 each)."""


def write_report(run_dir, threshold: float = 0.5, color_by: str = "coverage", out=None, name=None) -> Path:
    """Write ``run_dir/report.html`` (or ``out``) from a mission's output folder, titled ``name``
    (the folder's name by default); returns its path."""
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
    page = _page(name or d.name, summary, pictures, m.voxel_size, centres, colors, threshold, color_by)
    target = Path(out) if out is not None else d / "report.html"
    with atomic_path(target, suffix=".html") as tmp:
        tmp.write_text(page, encoding="utf-8")
    return target


def _summary(path: Path) -> dict:
    if not path.is_file():
        raise ValueError(f"{path} does not exist (is {path.parent} a mission output folder?)")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path} is not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path} does not hold a JSON object")
    return data


def _png(path: Path) -> bytes:
    if not path.is_file():
        raise ValueError(f"{path} does not exist")
    data = path.read_bytes()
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


def _page(name, summary, pictures, voxel_size, centres, colors, threshold, color_by) -> str:
    head = [(k, _fmt(summary[k])) for k in HEADLINE if k in summary]
    rest = [r for k, v in summary.items() if k not in HEADLINE for r in _rows(v, k)]
    data = json.dumps({
        "voxel_size": voxel_size,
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
#map-canvas {{ width: 100%; height: 520px; border: 1px solid #ccc; display: block; touch-action: none; }}
figure {{ margin: 1em 0; }} figure img {{ max-width: 100%; }} figcaption {{ color: #555; }}
details summary {{ cursor: pointer; }}
</style></head><body>
<h1>entromap mission {html.escape(name)}</h1>
{_table(head)}
<h2>The final team map</h2>
<p>Voxels with E[C] &gt; {threshold:g}, coloured by {html.escape(color_by)}
({'viridis: E[C] from 0 to 1' if color_by == 'coverage' else 'magma: entropy from 0 to log2 b bits'}).</p>
<canvas id="map-canvas"></canvas>
<p id="map-status"></p>
<h2>Pictures</h2>
{figures}
<details><summary>Every figure of summary.json</summary>{_table(rest)}</details>
<script id="map-data" type="application/json">{data}</script>
<script>{viewer}</script>
</body></html>
"""
