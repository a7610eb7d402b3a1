"""OctoMap files (``.bt`` binary trees, ``.ot`` full trees) through the octomap-python binding.

Export
------
* ``.bt`` — OctoMap's maximum-likelihood binary tree: a voxel is *occupied*
  where the map holds it occupied (:meth:`VoxelMap.occupied`: the sensor model's
  rule, or E[C] > threshold), *free* where it was observed and is not, and absent
  (unknown) where it was never observed. The binding prunes it.
* ``.ot`` — the full tree, one leaf per observed voxel holding the log-odds of
  its expected coverage, ``log(p / (1 − p))`` with p = E[C]. With ``color_by``
  it is a ``ColorOcTree`` coloured as the PLY export is (octovis shows the colours).

The map's bounds, bins and sensor model are not part of either format.

Import: how a coverage pdf is made from a stored probability
-------------------------------------------------------------
OctoMap keeps one occupancy probability p per leaf, not the evidence behind
it. Every leaf becomes a voxel (a pruned leaf is expanded to the voxels it
covers) whose pdf is the member of entromap's own sensor-model family,
``p(c) ∝ L_hit(c)^n_hit · L_free(c)^n_free``, with **the fewest observations**
``n_hit + n_free >= 1`` whose mean E[C] lies within ``COVERAGE_TOLERANCE`` of p
and on the same side of 0.5 (OctoMap's occupancy threshold): the broadest pdf
that says what the file says. Where no count pair is that close (p beyond what
the count cap reaches) it is the nearest one on the same side. A ``.bt`` leaf
holds the reading tree's clamping probability (0.971 occupied, 0.1192 free), so
its voxels come back as confident pdfs of those means; an ``.ot`` written by
:func:`write_octomap` comes back with every E[C] within the tolerance (where
the cap allows) and every voxel's class unchanged.

Both readers check the header and the node structure before the C++ reader
sees the file (it does not notice truncation and trusts the declared size), so
a bad file raises a ValueError naming the file and the problem.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from entromap.geometry import pack_keys
from entromap.io.atomic import WriteError, atomic_path
from entromap.io.mesh import voxel_colors
from entromap.sensor_model import COUNT_DTYPE

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from entromap.map import VoxelMap
    from entromap.sensor_model import SensorModel

EXTRA_HINT = "OctoMap files need the octomap extra: pip install 'entromap[octomap]'"
TREE_DEPTH = 16
KEY_CENTRE = 1 << (TREE_DEPTH - 1)          # OctoMap's key of the voxel at index 0 on each axis
COVERAGE_TOLERANCE = 0.005
OCCUPANCY_THRESHOLD = 0.5                   # OctoMap's default, which readers of the file apply
_CLAMP = 1e-6                               # export clamping, so no E[C] of the map is clipped
_MAGIC = {b"# Octomap OcTree binary file": ".bt", b"# Octomap OcTree file": ".ot"}
_RECORD_BYTES = {"OcTree": 5, "ColorOcTree": 8}   # .ot node: float32 log-odds [+ RGB] + children byte
_HEADER_LIMIT = 1 << 16


def _binding():
    try:
        import octomap
    except ImportError as exc:
        raise ValueError(f"{EXTRA_HINT} ({exc})") from None
    return octomap


# -- export ---------------------------------------------------------------------------
def write_octomap(m: VoxelMap, path: str | os.PathLike, threshold: float | None = None, color_by: str | None = None) -> None:
    """Write map ``m`` as an OctoMap ``.bt`` (occupied / free) or ``.ot`` (probabilities), atomically."""
    path = Path(path)
    ext = path.suffix.lower()
    if ext not in (".bt", ".ot"):
        raise ValueError(f"cannot write {path} as OctoMap: the extension must be .bt or .ot")
    occupied = m.occupied(threshold)
    colors = voxel_colors(m, color_by) if ext == ".ot" and color_by is not None else None
    octomap = _binding()
    idx = m.observed_indices()
    if len(idx) and (idx.min() < -KEY_CENTRE or idx.max() >= KEY_CENTRE):
        raise ValueError(f"cannot write {path}: the map reaches beyond OctoMap's 16-bit keys "
                         f"(±{KEY_CENTRE} voxels, ±{KEY_CENTRE * m.voxel_size:g} m at this voxel size)")
    centres = m.grid.centre(idx)
    coverage = m.observed_coverage()
    tree = (octomap.OcTree if colors is None else octomap.ColorOcTree)(m.voxel_size)
    tree.setClampingThresMin(_CLAMP)
    tree.setClampingThresMax(1.0 - _CLAMP)
    if ext == ".bt":   # writeBinary keeps only the class of each voxel: a hit or a miss sets it
        groups = [(centres[occupied], True), (centres[~occupied], False)]
    else:              # updateNodes applies one log-odds value per call: group the voxels by value
        values, inverse = np.unique(np.log(coverage / (1.0 - coverage)).astype(np.float32), return_inverse=True)
        order = np.argsort(inverse, kind="stable")
        cuts = np.searchsorted(inverse[order], np.arange(len(values) + 1))
        groups = [(centres[order[a:b]], float(v)) for v, a, b in zip(values, cuts[:-1], cuts[1:])]
    for pts, update in groups:
        if len(pts):
            tree.updateNodes(pts, update, True)
    if colors is not None:
        for p, c in zip(centres, np.round(colors * 255).astype(int)):
            tree.setNodeColor(p, int(c[0]), int(c[1]), int(c[2]))
    tree.updateInnerOccupancy()
    with atomic_path(path, suffix=ext, verify=_check_written) as tmp:
        ok = tree.writeBinary(str(tmp).encode()) if ext == ".bt" else tree.write(str(tmp).encode())
        if not ok:
            raise ValueError(f"the OctoMap binding could not write {path}")


def _check_written(tmp: Path, path) -> None:
    """Raise WriteError unless ``tmp`` (to become ``path``) holds the whole tree its header declares
    (the binding reports success although its writes failed)."""
    try:
        _check_file(tmp)
    except ValueError as exc:
        raise WriteError(path, f"the OctoMap file was not written whole ({str(exc).replace(f'{tmp}: ', '')})") from None


# -- import ---------------------------------------------------------------------------
def read_octomap(path: str | os.PathLike, bins: int = 128, model: SensorModel | None = None,
                 bounds: ArrayLike | None = None) -> VoxelMap:
    """A :class:`~entromap.map.VoxelMap` from an OctoMap ``.bt`` or ``.ot`` file (see the module
    docstring for the pdfs); voxels outside ``bounds`` are dropped."""
    from entromap.map import VoxelMap

    path = Path(path)
    kind, tree_id, size, res = _check_file(path)
    octomap = _binding()
    if kind == ".bt":
        tree = octomap.OcTree(res)
        ok = tree.readBinary(str(path).encode())
    else:
        tree = (octomap.ColorOcTree if tree_id == "ColorOcTree" else octomap.OcTree).read(str(path).encode())
        ok = tree is not None
    if not ok or tree.size() != size:
        raise ValueError(f"{path}: the OctoMap reader did not read the {size} nodes the file declares")
    idx, prob = _leaf_voxels(tree, res)
    m = VoxelMap(res, bins, bounds, model)
    keep = m.grid.inside(idx)
    idx, prob = idx[keep], prob[keep]
    keys = pack_keys(idx)
    order = np.argsort(keys)
    return VoxelMap.from_arrays(keys[order], counts_for_coverage(m.model, bins, prob[order]), res, bins,
                                m.bounds, m.model)


def _leaf_voxels(tree, res: float):
    """Indices (K, 3) and occupancy probabilities (K,) of the voxels of every leaf, pruned ones expanded."""
    lo, side, prob = [], [], []
    for leaf in tree.begin_leafs():
        n = int(round(leaf.getSize() / res))
        lo.append(np.round((leaf.getCoordinate() - 0.5 * n * res) / res))
        side.append(n)
        prob.append(leaf.getOccupancy())
    if not lo:
        return np.empty((0, 3), dtype=np.int64), np.empty(0)
    lo = np.array(lo, dtype=np.int64)
    side = np.array(side, dtype=np.int64)
    prob = np.array(prob, dtype=np.float64)
    parts, probs = [lo[side == 1]], [prob[side == 1]]
    for n in np.unique(side[side > 1]):
        sel = side == n
        offs = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), axis=-1).reshape(-1, 3)
        parts.append((lo[sel][:, None, :] + offs[None]).reshape(-1, 3))
        probs.append(np.repeat(prob[sel], len(offs)))
    return np.concatenate(parts), np.concatenate(probs)


def counts_for_coverage(model, bins: int, p) -> np.ndarray:
    """Count pairs ``(n_hit, n_free)`` (K, 2) for occupancy probabilities ``p`` (K,).

    The pair with the fewest observations whose E[C] is within ``COVERAGE_TOLERANCE``
    of p on the same side of 0.5, else the nearest pair on that side.
    """
    p = np.asarray(p, dtype=np.float64)
    values, inverse = np.unique(p, return_inverse=True)
    coverage = model.tables(bins)[1]
    cap = model.count_cap
    h_all, f_all = np.meshgrid(np.arange(cap + 1), np.arange(cap + 1), indexing="ij")
    side = values > OCCUPANCY_THRESHOLD
    best = np.full((len(values), 2), -1, dtype=np.int64)
    todo = np.arange(len(values))
    for n in range(1, 2 * cap + 1):       # along n_hit + n_free = n, E[C] rises with n_hit
        if not len(todo):
            break
        h = np.arange(max(0, n - cap), min(n, cap) + 1)
        e = coverage[h, n - h]
        for cand in (np.clip(np.searchsorted(e, values[todo]), 0, len(e) - 1),
                     np.clip(np.searchsorted(e, values[todo]) - 1, 0, len(e) - 1)):
            ok = (np.abs(e[cand] - values[todo]) <= COVERAGE_TOLERANCE) & ((e[cand] > OCCUPANCY_THRESHOLD) == side[todo])
            ok &= best[todo, 0] < 0
            best[todo[ok], 0], best[todo[ok], 1] = h[cand[ok]], n - h[cand[ok]]
        todo = todo[best[todo, 0] < 0]
    if len(todo):                         # beyond the tolerance: the nearest pair on the same side
        e_flat, h_flat, f_flat = coverage.ravel(), h_all.ravel(), f_all.ravel()
        real = (h_flat + f_flat) > 0
        for s in (False, True):
            pick = todo[side[todo] == s]
            pool = np.flatnonzero(real & ((e_flat > OCCUPANCY_THRESHOLD) == s))
            if len(pick) and len(pool):
                best[pick, 0], best[pick, 1] = _nearest_pair(pool, e_flat, values[pick], h_flat, f_flat)
    return best[inverse].astype(COUNT_DTYPE)


def _nearest_pair(pool, e_flat, values, h_flat, f_flat):
    """(n_hit, n_free) of the pair of ``pool`` whose E[C] is nearest each value, the first in ``pool``'s
    order among equals: a sorted search, not a values x pool matrix (the pool has (cap + 1)² pairs)."""
    order = pool[np.lexsort((pool, e_flat[pool]))]      # by E[C], then in the pool's order
    e = e_flat[order]
    right = np.clip(np.searchsorted(e, values), 0, len(e) - 1)
    left = np.maximum(right - 1, 0)
    near = np.where(np.abs(e[left] - values) <= np.abs(e[right] - values), left, right)
    chosen = order[np.searchsorted(e, e[near], side="left")]
    return h_flat[chosen], f_flat[chosen]


# -- checks before the C++ reader ------------------------------------------------------
def _check_file(path: Path):
    """(kind '.bt' or '.ot', tree id, declared node count, resolution) of a well-formed OctoMap file."""
    if path.is_dir():
        raise ValueError(f"{path} is a folder, not an OctoMap file")
    if not path.is_file():
        raise ValueError(f"OctoMap file {path} does not exist")
    data = path.read_bytes()
    first = data.split(b"\n", 1)[0].rstrip(b"\r")
    kind = _MAGIC.get(first)
    if kind is None:
        raise ValueError(f"{path} is not an OctoMap file (its first line is not '# Octomap OcTree [binary] file')")
    end = data.find(b"\ndata\n", 0, _HEADER_LIMIT)
    if end < 0:
        raise ValueError(f"{path}: OctoMap header has no 'data' line (truncated or corrupt)")
    fields = {}
    for lineno, line in enumerate(data[:end].split(b"\n")[1:], start=2):
        text = line.decode("ascii", "replace").strip()
        if not text or text.startswith("#"):
            continue
        parts = text.split()
        if len(parts) != 2 or parts[0] not in ("id", "size", "res"):
            raise ValueError(f"{path}:{lineno}: unexpected OctoMap header line {text[:60]!r}")
        fields[parts[0]] = parts[1]
    try:
        tree_id, size, res = fields["id"], int(fields["size"]), float(fields["res"])
    except (KeyError, ValueError) as exc:
        raise ValueError(f"{path}: OctoMap header needs 'id', 'size' and 'res' lines ({exc})") from None
    if tree_id not in _RECORD_BYTES:
        raise ValueError(f"{path}: tree type {tree_id!r} is not supported (OcTree, ColorOcTree)")
    if not (np.isfinite(res) and res > 0) or size < 0:
        raise ValueError(f"{path}: bad OctoMap header (size {size}, res {res})")
    body = data[end + len(b"\ndata\n"):]
    if size:
        nodes = _binary_nodes(path, body) if kind == ".bt" else _full_nodes(path, body, _RECORD_BYTES[tree_id])
        if nodes != size:
            raise ValueError(f"{path}: the header declares {size} nodes but the data holds a tree of {nodes}")
    return kind, tree_id, size, res


def _records_needed(children: np.ndarray) -> int | None:
    """Records a depth-first tree takes when record k announces ``children[k]`` more (None: runs out)."""
    need = 1 + np.cumsum(children)
    done = np.flatnonzero(np.arange(1, len(children) + 1) >= need)
    return int(done[0]) + 1 if len(done) else None


def _binary_nodes(path: Path, body: bytes) -> int:
    """Nodes of a .bt body: each inner node is 2 bytes of eight 2-bit child codes (11: inner child)."""
    units = np.frombuffer(body[: len(body) // 2 * 2], dtype=np.uint8).reshape(-1, 2)
    codes = (units[:, :, None] >> np.array([0, 2, 4, 6], dtype=np.uint8)) & 3
    k = _records_needed((codes == 3).reshape(len(units), -1).sum(axis=1))
    if k is None:
        raise ValueError(f"{path}: OctoMap data is truncated ({len(body)} bytes do not hold the whole tree)")
    return 1 + int((codes[:k] != 0).sum())


def _full_nodes(path: Path, body: bytes, record: int) -> int:
    """Nodes of a .ot body: fixed-size records, each ending in a byte of child-exists bits."""
    recs = np.frombuffer(body[: len(body) // record * record], dtype=np.uint8).reshape(-1, record)
    k = _records_needed(np.unpackbits(recs[:, -1:], axis=1).sum(axis=1))
    if k is None:
        raise ValueError(f"{path}: OctoMap data is truncated ({len(body)} bytes do not hold the whole tree)")
    if not np.isfinite(recs[:k, :4].copy().view("<f4")).all():
        raise ValueError(f"{path}: OctoMap data holds non-finite log-odds values")
    return k
