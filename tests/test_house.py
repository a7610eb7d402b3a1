"""House rules checked over the source: functions small enough to read at a glance, NumPy loaded after
entromap, Open3D through its stand-in."""
import ast
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("entromap", "labsim", "cli", "benchmarks")
LONGEST_FUNCTION = 60
"""Lines from ``def`` to the function's last line, decorators excluded."""


@lru_cache(maxsize=None)
def parsed(path: Path) -> ast.Module:
    """The syntax tree of a source file, parsed once for all the rules read from it."""
    return ast.parse(path.read_text(encoding="utf-8"))


def function_lengths(root: Path, packages=PACKAGES) -> dict[str, int]:
    """``path:line name`` → length in lines of every function and method under ``packages``."""
    out = {}
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            for node in ast.walk(parsed(path)):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    out[f"{path.relative_to(root)}:{node.lineno} {node.name}"] = node.end_lineno - node.lineno + 1
    return out


def test_no_function_is_longer_than_sixty_lines():
    long = {name: n for name, n in function_lengths(ROOT).items() if n > LONGEST_FUNCTION}
    assert not long, f"functions over {LONGEST_FUNCTION} lines: " + ", ".join(
        f"{name} ({n})" for name, n in sorted(long.items(), key=lambda kv: -kv[1]))


def test_the_measure_counts_from_def_to_the_last_line_without_decorators(tmp_path):
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "m.py").write_text("@staticmethod\ndef f():\n    x = 1\n\n    return x\n")
    assert function_lengths(tmp_path, ("pkg",)) == {"pkg/m.py:2 f": 4}


NUMERIC = ("numpy", "scipy", "open3d", "cv2", "numba", "matplotlib", "pybullet")
"""Modules that load NumPy: a script must import entromap (or labsim) before them, or NumPy picks its own
kernels and the script's missions are not those of the CLI (:mod:`entromap.determinism`)."""


def numpy_before_entromap(path: Path) -> bool:
    """Whether the module imports NumPy (or a module that loads it) at top level before entromap."""
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
            [node.module or ""] if isinstance(node, ast.ImportFrom) else []
        for name in names:
            top = name.split(".")[0]
            if top in ("entromap", "labsim", "cli"):
                return False
            if top in NUMERIC:
                return True
    return False


def test_benchmarks_import_entromap_before_numpy(tmp_path):
    scripts = sorted((ROOT / "benchmarks").glob("*.py")) + sorted((ROOT / "scripts").glob("*.py"))
    late = [p.name for p in scripts if numpy_before_entromap(p)]
    assert not late, f"benchmarks and scripts importing NumPy before entromap: {late}"
    (tmp_path / "m.py").write_text("import argparse\nimport numpy as np\nimport entromap\n")
    assert numpy_before_entromap(tmp_path / "m.py")


def imports_of(path: Path, module: str) -> list[int]:
    """Lines of ``path`` that import ``module`` (or one of its submodules) directly, at any depth."""
    lines = []
    for node in ast.walk(parsed(path)):
        names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
            [node.module or ""] if isinstance(node, ast.ImportFrom) and node.level == 0 else []
        if any(n == module or n.startswith(module + ".") for n in names):
            lines.append(node.lineno)
    return lines


def test_the_packages_import_open3d_only_through_its_stand_in(tmp_path):
    # a direct import loads Open3D's Plotly viewer and Dash with it (entromap.io.o3d)
    stand_in = ROOT / "entromap" / "io" / "o3d.py"
    direct = [f"{p.relative_to(ROOT)}:{n}" for package in ("entromap", "labsim", "cli")
              for p in sorted((ROOT / package).rglob("*.py")) if p != stand_in for n in imports_of(p, "open3d")]
    assert not direct, f"open3d imported directly (use entromap.io.o3d.open3d): {direct}"
    (tmp_path / "m.py").write_text("def f():\n    import open3d.core as c\n    return c\n")
    assert imports_of(tmp_path / "m.py", "open3d") == [2]
