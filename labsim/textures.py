"""Deterministic, tileable, high-contrast surface textures for the simulated worlds.

Stereo matching needs texture: a blank surface gives no disparity, in PyBullet as
on a real wall. Every texture here is a seeded pattern, periodic (so it tiles
without seams when a surface repeats it every ``texture_scale_m`` metres) and
histogram-equalised to the full 0–255 range (so it has the most contrast an
8-bit image holds). Textures are greyscale; a surface's colour comes from the
visual shape's RGBA tint, which keeps the colours of the world unsaturated and
the ceiling camera's marker colours unique.

The shipped PNGs in ``assets/textures`` are the output of :func:`write_textures`;
regenerate them with ``python -m labsim.textures``.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import cv2
import numpy as np

from entromap.validate import one_of
from labsim.assets import ASSETS_DIR

TEXTURE_DIR = ASSETS_DIR / "textures"
SIZE = 128
"""Edge of every shipped texture, in texels."""

KINDS = ("noise", "checker", "grain", "speckle")

CATALOGUE: dict[str, tuple[str, int]] = {
    "floor": ("noise", 101),
    "wall": ("speckle", 102),
    "crate": ("checker", 103),
    "wood": ("grain", 104),
    "fabric": ("noise", 105),
    "metal": ("speckle", 106),
    "tiles": ("checker", 107),
    "plastic": ("grain", 108),
}
"""Texture name -> (kind, seed) of every shipped texture."""


def make_texture(kind: str, seed: int, size: int = SIZE) -> np.ndarray:
    """One greyscale texture, ``(size, size)`` uint8, the same for the same arguments.

    Parameters
    ----------
    kind : {"noise", "checker", "grain", "speckle"}
        ``noise``: isotropic fractal (1/f) noise; ``checker``: an 8x8 checker board
        broken up by noise (a bare checker repeats, which misleads matching);
        ``grain``: noise stretched along one axis, like wood; ``speckle``: dots of
        random size and shade on a noise background.
    seed : int
        Seed of the pattern's random generator.
    size : int
        Edge in texels, a power of two of at least 16.
    """
    one_of("kind", kind, KINDS)
    if not isinstance(size, (int, np.integer)) or size < 16 or size & (size - 1):
        raise ValueError(f"size must be a power of two >= 16, got {size!r}")
    rng = np.random.default_rng(seed)
    if kind == "noise":
        field = _fractal_noise(rng, size, beta=1.2)
    elif kind == "grain":
        field = _fractal_noise(rng, size, beta=1.0, stretch=5.0)
    elif kind == "checker":
        cells = (np.arange(size) * 8 // size)
        board = ((cells[:, None] + cells[None, :]) % 2) * 2.0 - 1.0
        field = board + 0.9 * _unit(_fractal_noise(rng, size, beta=1.0))
    else:
        field = _unit(_fractal_noise(rng, size, beta=1.4)) + _speckles(rng, size)
    return _equalise(field)


def catalogue_textures(size: int = SIZE) -> dict[str, np.ndarray]:
    """Every texture of :data:`CATALOGUE`, by name."""
    return {name: make_texture(kind, seed, size) for name, (kind, seed) in CATALOGUE.items()}


def write_textures(directory=TEXTURE_DIR, size: int = SIZE) -> list[Path]:
    """Write the catalogue as ``<name>.png`` into ``directory``; return the paths.

    Each file is written to a temporary name and renamed, so an interrupted run
    never leaves a truncated PNG.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, image in catalogue_textures(size).items():
        ok, data = cv2.imencode(".png", image, [cv2.IMWRITE_PNG_COMPRESSION, 9])
        if not ok:
            raise RuntimeError(f"OpenCV could not encode texture {name!r}")
        path = directory / f"{name}.png"
        fd, tmp = tempfile.mkstemp(dir=directory, suffix=".png.tmp")
        with os.fdopen(fd, "wb") as fh:
            fh.write(data.tobytes())
        os.chmod(tmp, 0o644)    # mkstemp creates 0600; shipped assets are world-readable
        os.replace(tmp, path)
        paths.append(path)
    return paths


def texture_path(name: str) -> Path:
    """Path of the shipped texture ``name``; ValueError when there is none."""
    path = TEXTURE_DIR / f"{name}.png"
    if not path.is_file():
        known = sorted(p.stem for p in TEXTURE_DIR.glob("*.png"))
        raise ValueError(f"unknown texture {name!r}; shipped textures: {known}")
    return path


def _fractal_noise(rng: np.random.Generator, size: int, beta: float, stretch: float = 1.0) -> np.ndarray:
    """Periodic noise with a 1/f**beta spectrum between 2 and size/4 cycles per tile.

    Filtering white noise in the Fourier domain makes the field periodic, so the
    texture tiles seamlessly; the upper cut-off keeps features at least four
    texels wide, which the renderer's nearest-texel lookup does not alias away.
    """
    freq = np.fft.fftfreq(size) * size
    f = np.hypot(freq[:, None] * stretch, freq[None, :])
    amplitude = np.zeros_like(f)
    band = (f >= 2.0) & (np.hypot(freq[:, None], freq[None, :]) <= size / 4)
    amplitude[band] = f[band] ** -beta
    white = rng.standard_normal((size, size))
    return np.real(np.fft.ifft2(np.fft.fft2(white) * amplitude))


def _speckles(rng: np.random.Generator, size: int) -> np.ndarray:
    """Dots of radius 1.5–5 texels and shade ±1, wrapped around the tile edges."""
    n = size * size // 80
    centres = rng.uniform(0, size, (n, 2))
    radii = rng.uniform(1.5, 5.0, n)
    shades = rng.choice([-1.5, 1.5], n)
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float64)
    # Periodic distance so dots that cross an edge continue on the opposite side.
    dy = np.abs(yy[None] - centres[:, 0, None, None])
    dx = np.abs(xx[None] - centres[:, 1, None, None])
    d2 = np.minimum(dy, size - dy) ** 2 + np.minimum(dx, size - dx) ** 2
    covered = d2 <= (radii ** 2)[:, None, None]
    # Later dots are painted over earlier ones.
    top = n - 1 - np.argmax(covered[::-1], axis=0)
    return np.where(covered.any(axis=0), shades[top], 0.0)


def _unit(field: np.ndarray) -> np.ndarray:
    return (field - field.mean()) / (field.std() + 1e-12)


def _equalise(field: np.ndarray) -> np.ndarray:
    """Map values to their rank, spread uniformly over 0–255 (maximum contrast)."""
    flat = field.ravel()
    ranks = np.empty(flat.size, dtype=np.float64)
    ranks[np.argsort(flat, kind="stable")] = np.arange(flat.size)
    return np.round(ranks * (255.0 / (flat.size - 1))).astype(np.uint8).reshape(field.shape)


if __name__ == "__main__":
    for written in write_textures():
        print(written)
