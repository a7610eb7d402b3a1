"""Open3D for the file writers, without its Plotly viewer loaded up front.

``import open3d`` imports ``open3d.visualization``, which imports ``draw_plotly``, which imports Dash
and Plotly: about half of Open3D's import time, for a viewer the writers never use, and Open3D has no
switch for it. :func:`open3d` imports Open3D with a stand-in for that one module whose functions
import the real one when first called: all of Open3D is there, its Plotly viewer loads on first use.
The stand-in serves the names Open3D 0.20 takes from the module (:data:`VIEWER_NAMES`); any other
name loads the real module at once (slower, never wrong).
"""
from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path

VIEWER = "open3d.visualization.draw_plotly"
VIEWER_NAMES = ("get_plotly_fig", "draw_plotly", "draw_plotly_server")


def open3d() -> types.ModuleType:
    """The ``open3d`` module, imported (once) with its Plotly viewer deferred."""
    if "open3d" not in sys.modules:
        spec = importlib.util.find_spec("open3d")       # finds the package without importing it
        source = Path(spec.submodule_search_locations[0], "visualization", "draw_plotly.py")
        if source.is_file() and VIEWER not in sys.modules:
            sys.modules[VIEWER] = _DeferredViewer(source)
    import open3d as o3d
    return o3d


class _DeferredViewer(types.ModuleType):
    """Stands in for ``open3d.visualization.draw_plotly`` until one of its names is used."""

    def __init__(self, source: Path):
        super().__init__(VIEWER)
        self._source = source
        for name in VIEWER_NAMES:
            setattr(self, name, self._forward(name))

    def _forward(self, name: str):
        def call(*args, **kwargs):
            return getattr(self._real(), name)(*args, **kwargs)
        call.__name__ = call.__qualname__ = name
        return call

    def _real(self) -> types.ModuleType:
        if sys.modules.get(VIEWER) is self:
            spec = importlib.util.spec_from_file_location(VIEWER, self._source)
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            sys.modules[VIEWER] = module
        return sys.modules[VIEWER]

    def __getattr__(self, name: str):
        if name.startswith("__"):                 # what the import system probes for (__path__, ...)
            raise AttributeError(name)
        return getattr(self._real(), name)
