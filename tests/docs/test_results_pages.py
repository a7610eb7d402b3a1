"""The results pages are what the CSVs give: re-rendered, they match byte for byte."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from benchmark_modules import load_benchmark

import labsim.experiments.report  # noqa: F401  (the tables' statistics: imported at collection, as other tests do)

ROOT = Path(__file__).resolve().parents[2]
render_results = load_benchmark("render_results")


def test_every_rendered_page_matches_its_csv():
    pages = render_results.render_all(ROOT / "benchmarks" / "results")
    assert render_results.differences(pages, ROOT / "docs" / "results") == [], \
        "re-render: .venv/bin/python benchmarks/render_results.py"


def _one_result(tmp_path, meta=None, extra_columns=None) -> Path:
    """A copy of one stored CSV (optionally with more columns) and its sidecar."""
    src = ROOT / "benchmarks" / "results" / "coordination_lab.csv"
    lines = src.read_text().splitlines()
    if extra_columns:
        header = ",".join(extra_columns)
        values = ",".join(f'"{v}"' for v in extra_columns.values())
        lines = [lines[0] + "," + header] + [line + "," + values for line in lines[1:]]
    csv_path = tmp_path / "results" / "coordination_lab.csv"
    csv_path.parent.mkdir()
    csv_path.write_text("\n".join(lines) + "\n")
    if meta is not None:
        csv_path.with_suffix(".meta.json").write_text(json.dumps(meta))
    return csv_path


def test_a_changed_csv_makes_its_page_out_of_date(tmp_path):
    csv_path = _one_result(tmp_path, meta={"title": "t", "command": "c", "fraction": 0.7})
    out = tmp_path / "pages"
    render_results.write(render_results.render_all(csv_path.parent), out)
    assert render_results.differences(render_results.render_all(csv_path.parent), out) == []
    text = csv_path.read_text().splitlines()
    csv_path.write_text("\n".join(text[:-1]) + "\n")            # one run fewer
    assert render_results.differences(render_results.render_all(csv_path.parent), out) == ["coordination_lab.md"]


def test_missing_provenance_reads_not_recorded(tmp_path):
    page = render_results.render_page(_one_result(tmp_path))
    assert "| command | not recorded |" in page and "| package versions | not recorded |" in page


def test_commit_and_versions_columns_are_shown_over_the_sidecar(tmp_path):
    csv_path = _one_result(tmp_path, meta={"commit": "aaaaaaa", "versions": {"numpy": "1.0"}},
                           extra_columns={"commit": "0123abc", "versions": "numpy=2.1.3;pybullet=3.2.7"})
    page = render_results.render_page(csv_path)
    assert "| commit | `0123abc` |" in page
    assert "| package versions | numpy 2.1.3, pybullet 3.2.7 |" in page


def test_sidecar_versions_are_shown(tmp_path):
    page = render_results.render_page(_one_result(tmp_path, meta={"versions": {"scipy": "1.14.1", "numpy": "2.1.3"}}))
    assert "| package versions | numpy 2.1.3, scipy 1.14.1 |" in page


def test_a_sidecar_with_an_unknown_key_is_refused_by_name(tmp_path):
    csv_path = _one_result(tmp_path, meta={"comand": "typo"})
    with pytest.raises(ValueError, match=r"coordination_lab\.meta\.json: unknown keys \['comand'\]"):
        render_results.render_page(csv_path)


def test_pair_with_a_missing_file_is_refused(tmp_path):
    csv_path = _one_result(tmp_path, meta={"pair_with": ["nothing.csv"]})
    with pytest.raises(ValueError, match="nothing.csv"):
        render_results.render_page(csv_path)


def test_write_replaces_the_folder_whole(tmp_path):
    out = tmp_path / "pages"
    out.mkdir()
    (out / "stale.md").write_text("old")
    render_results.write({"index.md": "# new\n", "a.png": b"\x89PNG"}, out)
    assert sorted(p.name for p in out.iterdir()) == ["a.png", "index.md"]
    assert not list(tmp_path.glob(".pages.partial*"))
    shutil.rmtree(out)
