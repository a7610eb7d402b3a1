"""Package names imported on first use (PEP 562), so that a light module of a package (the strategy
registry, the validators) is read without the heavy ones (the compiled kernels, SciPy)."""
from __future__ import annotations

import importlib
from typing import Callable


def lazy_names(package: str, homes: dict[str, str]) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """A package's ``__getattr__`` and ``__dir__`` serving each name of ``homes`` (name -> module
    that defines it) from its module, imported when the name is first asked for."""
    def __getattr__(name: str) -> object:
        if name not in homes:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(homes[name]), name)

    def __dir__() -> list[str]:
        return sorted({*vars(importlib.import_module(package)), *homes})
    return __getattr__, __dir__
