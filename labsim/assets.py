"""Where files named inside world and URDF files may come from.

A relative name resolves against the folder of the file naming it and must stay
inside that folder or the shipped ``assets`` tree: a world file handed over by
someone else cannot make the simulator read ``../../../etc/...``. A path written
as absolute is taken as the user's explicit choice.
"""
from __future__ import annotations

from pathlib import Path

_INSTALLED = Path(__file__).resolve().parent / "_assets"
ASSETS_DIR = _INSTALLED if _INSTALLED.is_dir() else Path(__file__).resolve().parents[1] / "assets"
"""The shipped assets: ``labsim/_assets`` in an installed package (pyproject maps the tree's ``assets/``
there), the checkout's ``assets/`` folder otherwise (a checkout or an editable install)."""
WORLD_DIR = ASSETS_DIR / "worlds"


def list_worlds() -> list[str]:
    """Names of the shipped worlds (cheap to import: the command line's help lists them)."""
    return sorted(p.stem for p in WORLD_DIR.glob("*.toml"))


def resolve_reference(base_dir: Path, name: str) -> Path:
    """The file ``name`` refers to from a file in ``base_dir`` (ValueError when it escapes)."""
    given = Path(name)
    if given.is_absolute():
        return given.resolve()
    path = (base_dir / given).resolve()
    for root in (base_dir.resolve(), ASSETS_DIR):
        if path.is_relative_to(root):
            return path
    raise ValueError(f"{name!r} resolves to {path}, outside {base_dir.resolve()} and the shipped assets "
                     f"(write an absolute path to use a file elsewhere)")
