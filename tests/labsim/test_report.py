"""`entromap report DIR`: a self-contained report.html, loaded in Debian's headless Chromium."""
from __future__ import annotations

import base64
import io
import json
import re
import shutil
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from click.testing import CliRunner

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from cli.main import main  # noqa: E402
from labsim.mission.plots import entropy_plot  # noqa: E402
from room_maps import wall_and_floor_map  # noqa: E402

CHROMIUM = Path("/usr/bin/chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A mission output folder made of real parts: a map, the entropy plot, a picture, a summary."""
    d = tmp_path_factory.mktemp("run") / "lab-2r"
    d.mkdir()
    m = wall_and_floor_map(scans=4, step_m=0.4)
    m.save(d / "map.npz")
    rows = [(10.0 * k, 1000.0 - 20 * k, 1000.0 - 12 * k, 1000.0 - 11 * k) for k in range(20)]
    entropy_plot(rows, 2, d / "entropy.png", title="test")
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, 1], [1, 0])
    fig.savefig(d / "mission.png")
    plt.close(fig)
    summary = {"robots": 2, "strategy": "coordinated", "sensor": "raycast", "seed": 0, "world": "lab",
               "mission_time_s": 190.0, "initial_entropy_bits": 1000.0, "final_entropy_bits": 620.0,
               "final_entropy_fraction": 0.62, "stop_reason": "entropy_fraction",
               "distance_m": {"0": 12.5, "1": 9.75}, "accuracy": {"occupied_precision": 0.99}}
    (d / "summary.json").write_text(json.dumps(summary))
    return d, len(m.occupied_centres())


def test_report_is_self_contained(run_dir):
    d, n = run_dir
    res = CliRunner().invoke(main, ["report", str(d)])
    assert res.exit_code == 0, res.output
    page = (d / "report.html").read_text()
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", page)       # nothing to fetch
    assert "http://" not in page.replace("http-equiv", "") and "https://" not in page
    pngs = re.findall(r'src="data:image/png;base64,([^"]+)"', page)
    assert len(pngs) == 2 and base64.b64decode(pngs[0]) == (d / "entropy.png").read_bytes()
    data = json.loads(re.search(r'<script id="map-data" type="application/json">(.*?)</script>', page).group(1))
    assert len(base64.b64decode(data["centres"])) == 12 * n and len(base64.b64decode(data["colors"])) == 3 * n
    assert "coordinated" in page and "distance_m.1" in page and "9.75" in page


def test_report_speaks_plain_language_with_units_and_a_colour_legend(run_dir):
    d, _ = run_dir
    assert CliRunner().invoke(main, ["report", str(d)]).exit_code == 0
    page = (d / "report.html").read_text()
    head = page[:page.index("<details>")]
    for shown in ("<th>Why the mission stopped</th><td>the map&#x27;s entropy fell to the stop fraction",
                  "<th>Mission time (simulated)</th><td>190 s</td>", "<th>Entropy left, H / H0</th><td>62.0%</td>",
                  "<th>Map entropy at the end</th><td>620 bits</td>",
                  "<th>Occupied voxels that are obstacles (precision)</th><td>99.0%</td>"):
        assert shown in head, shown
    assert "stop_reason" not in head and "entropy_fraction" not in head    # no raw keys before the details
    assert 'class="legend-bar" style="background: linear-gradient(to right, rgb(' in head
    assert "E[C] = 1: surely occupied" in head and "1 m squares" in head


@pytest.mark.parametrize("broken, message", [
    ("summary.json", "not valid JSON"), ("entropy.png", "not a PNG"), ("map.npz", "not an entromap map"),
    ("mission.png", "does not exist"), ("folder", "not a folder"),
])
def test_bad_run_folders_give_one_line_errors_and_no_report(run_dir, tmp_path, broken, message):
    src, _ = run_dir
    d = tmp_path / "run"
    shutil.copytree(src, d)
    (d / "report.html").unlink(missing_ok=True)
    if broken == "folder":
        d = d / "summary.json"
    elif broken == "mission.png":
        (d / broken).unlink()
    else:
        (d / broken).write_bytes(b"\x00garbage" * 10)
    res = CliRunner().invoke(main, ["report", str(d)])
    assert res.exit_code == 1 and message in res.output and len(res.output.strip().splitlines()) == 1, res.output
    assert not list(tmp_path.rglob("*.html")) and not list(tmp_path.rglob(".report*"))


@pytest.mark.slow   # several seconds: the full suite runs it, the fast loop does not
@pytest.mark.skipif(not CHROMIUM.exists(), reason="no Chromium at /usr/bin/chromium (apt-get install chromium; "
                                                  "scripts/bootstrap.sh does)")
def test_report_renders_the_map_in_headless_chromium(run_dir, tmp_path):
    playwright = pytest.importorskip("playwright.sync_api", reason="playwright is in the test extra")
    d, n = run_dir
    assert CliRunner().invoke(main, ["report", str(d), "--color-by", "entropy"]).exit_code == 0
    errors, requests = [], []
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=FLAGS, headless=True)
        try:
            page = browser.new_page(viewport={"width": 1200, "height": 900})
            page.on("console", lambda msg: msg.type == "error" and errors.append(msg.text))
            page.on("pageerror", lambda exc: errors.append(str(exc)))
            page.on("request", lambda req: requests.append(req.url))
            page.goto((d / "report.html").as_uri())
            page.wait_for_function("window.entromapViewer && window.entromapViewer.frames > 0", timeout=20000)
            drawn = page.evaluate("window.entromapViewer")
            labels = page.locator(".axis-label").all_inner_texts()
            canvas = page.locator("#map-canvas")
            shot = canvas.screenshot(path=str(tmp_path / "map.png"))
            page.screenshot(path=str(tmp_path / "report.png"), full_page=True)
            canvas.hover()
            page.mouse.down()
            page.mouse.move(700, 300)
            page.mouse.up()
            page.wait_for_function("window.entromapViewer.frames > 1", timeout=10000)
            turned = canvas.screenshot()
        finally:
            browser.close()
    assert errors == []
    assert all(u.startswith(("file://", "data:")) for u in requests), requests
    assert drawn["instances"] == n and drawn["gridLines"] >= 4
    assert labels == ["x (1 m)", "y (1 m)", "z (1 m)"]
    pixels = plt.imread(io.BytesIO(shot))[..., :3]
    background = np.array([0.97, 0.97, 0.96])
    painted = np.abs(pixels - background).max(axis=2) > 0.1
    assert painted.mean() > 0.02, painted.mean()              # the cubes cover part of the canvas
    assert len(np.unique((pixels[painted] * 20).round(), axis=0)) > 5   # shaded and coloured, not one flat colour
    assert not np.array_equal(plt.imread(io.BytesIO(turned)), plt.imread(io.BytesIO(shot)))   # dragging orbits
    grey = (np.abs(pixels - 0.72).max(axis=2) < 0.06) & (np.ptp(pixels, axis=2) < 0.04)
    red = (pixels[..., 0] > 0.6) & (pixels[..., 1] < 0.35) & (pixels[..., 2] < 0.35)
    # the floor grid (where the map's own floor voxels do not hide it) and the x axis
    assert grey.sum() > 80 and red.sum() > 5, (grey.sum(), red.sum())
    assert (tmp_path / "report.png").stat().st_size > 10_000
