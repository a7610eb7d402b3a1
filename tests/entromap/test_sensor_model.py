"""The sensor model's evidence modes against explicit float-histogram Bayes updates."""
from collections import defaultdict

import numpy as np
import pytest

from entromap import VoxelMap
from entromap.explore import ExploreParams
from entromap.entropy import voxel_entropy
from entromap.raytrace import ray_voxels
from entromap.sensor_model import FREE, HIT, MAX_COUNT_CAP, SensorModel, bin_centres

EPS, BINS = 0.1, 128


def fan_scans(rng, n_scans=6, n_rays=300):
    """Scans of narrow ray fans from nearby origins, so many rays share voxels and the per-scan cap bites."""
    scans = []
    for _ in range(n_scans):
        origin = rng.uniform(-0.3, 0.3, 3)
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        dirs = direction + rng.normal(scale=0.08, size=(n_rays, 3))
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        scans.append((origin, origin + dirs * rng.uniform(0.3, 1.2, (n_rays, 1))))
    return scans


def explicit_posterior(model, scans):
    """Sequential Bayes, ray by ray, on a float histogram per voxel.

    Per ray: each voxel it crosses is multiplied by L_free, its end voxel by L_hit, while
    the scan has given that voxel fewer than ``max_rays_per_voxel`` of that class
    (per-ray); per scan: one L per voxel, L_hit where any ray ended (per-scan).
    """
    like = {HIT: model.likelihood(HIT, BINS), FREE: model.likelihood(FREE, BINS)}
    hist = defaultdict(lambda: np.full(BINS, 1.0 / BINS))
    for origin, ends in scans:
        seen = defaultdict(int)      # (voxel, class) -> observations in this scan
        for end in ends:
            path = [tuple(v) for v in ray_voxels(origin, end, EPS)]
            assert path[-1] == tuple(np.floor(end / EPS).astype(int))
            for voxel, cls in [(v, FREE) for v in path[:-1]] + [(path[-1], HIT)]:
                if model.evidence == "per-ray" and seen[voxel, cls] < model.max_rays_per_voxel:
                    hist[voxel] = hist[voxel] * like[cls]
                    hist[voxel] /= hist[voxel].sum()
                seen[voxel, cls] += 1
        if model.evidence == "per-scan":
            for voxel in {v for v, _ in seen}:
                hist[voxel] = hist[voxel] * like[HIT if seen[voxel, HIT] else FREE]
                hist[voxel] /= hist[voxel].sum()
    return hist


@pytest.mark.parametrize("model", [SensorModel(evidence="per-ray"), SensorModel(evidence="per-ray", max_rays_per_voxel=1),
                                   SensorModel(evidence="per-ray", max_rays_per_voxel=30), SensorModel(evidence="per-scan")])
def test_map_equals_explicit_bayes_update(model):
    rng = np.random.default_rng(11)
    scans = fan_scans(rng)
    m = VoxelMap(EPS, BINS, model=model)
    for origin, ends in scans:
        m.integrate(ends, origin)
    want = explicit_posterior(model, scans)
    assert len(m) == len(want)
    idx = m.observed_indices()
    assert {tuple(i) for i in idx} == set(want)
    ref = np.array([want[tuple(i)] for i in idx])
    centres = m.grid.centre(idx)
    np.testing.assert_allclose(m.histogram(centres), ref, atol=1e-10)
    np.testing.assert_allclose(m.voxel_entropy(centres), voxel_entropy(ref), atol=1e-9)
    np.testing.assert_allclose(m.expected_coverage(centres), ref @ bin_centres(BINS), atol=1e-12)
    assert m.observed_counts().max() < model.count_cap        # no clamp: the counts are exact
    # the cap bites: some voxel got more rays in one scan than it counted
    if model.evidence == "per-ray" and model.max_rays_per_voxel < 30:
        assert m.observed_counts().max() > model.max_rays_per_voxel


def test_per_ray_evidence_is_stronger_than_per_scan():
    rng = np.random.default_rng(5)
    scans = fan_scans(rng, n_scans=3)
    maps = {}
    for mode in ("per-ray", "per-scan"):
        maps[mode] = VoxelMap(EPS, BINS, model=SensorModel(evidence=mode))
        for origin, ends in scans:
            maps[mode].integrate(ends, origin)
    np.testing.assert_array_equal(maps["per-ray"]._keys, maps["per-scan"]._keys)
    assert maps["per-ray"].entropy() < maps["per-scan"].entropy() - 100
    # per-scan counts at most one per voxel per scan
    assert maps["per-scan"].observed_counts().sum(axis=1).max() <= 3


def test_rays_per_scan():
    assert SensorModel(evidence="per-scan", max_rays_per_voxel=9).rays_per_scan == 1
    assert SensorModel(evidence="per-ray", max_rays_per_voxel=9).rays_per_scan == 9


@pytest.mark.parametrize("kwargs, field", [
    (dict(evidence="per-voxel"), "evidence"), (dict(max_rays_per_voxel=0), "max_rays_per_voxel"),
    (dict(max_rays_per_voxel=256), "max_rays_per_voxel"), (dict(max_rays_per_voxel=2.5), "max_rays_per_voxel"),
    (dict(max_rays_per_voxel=True), "max_rays_per_voxel"), (dict(p_false_alarm=1.0), "p_false_alarm"),
    (dict(count_cap=0), "count_cap"), (dict(count_cap=MAX_COUNT_CAP + 1), "count_cap"),
])
def test_bad_parameters_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=f"SensorModel.{field}"):
        SensorModel(**kwargs)


@pytest.mark.parametrize("hashed", [False, True])
def test_a_ray_ending_on_a_far_face_is_a_hit_there_not_also_free(monkeypatch, hashed):
    import entromap.raytrace as rt

    if hashed:
        monkeypatch.setattr(rt, "DENSE_SCAN_LIMIT", 0)
    m = VoxelMap(0.125, 16, model=SensorModel(evidence="per-ray"))
    # from +x to x = 0: the ray crosses voxel 0 whole and ends on its face, inside it by floor()
    m.integrate(np.array([[0.0, 0.0625, 0.0625], [0.0, 0.0625, 0.0625]]), [0.3, 0.0625, 0.0625])
    counts = dict(zip(map(tuple, m.observed_indices()), m.observed_counts().tolist()))
    assert counts == {(0, 0, 0): [2, 0], (1, 0, 0): [0, 2], (2, 0, 0): [0, 2]}


def test_one_scan_is_worth_what_the_explore_defaults_assume():
    """ExploreParams.kappa and DEFAULT_THRESHOLD_BITS are derived from these figures."""
    entropy, _ = SensorModel().tables(BINS)
    assert SensorModel().rays_per_scan == 4 and SensorModel(evidence="per-scan").rays_per_scan == 1
    assert entropy[0, 4] == pytest.approx(5.906, abs=1e-3)           # one per-ray scan of an unexplored voxel
    assert entropy[0, 1] == pytest.approx(6.781, abs=1e-3)           # one per-scan observation
    drops = [entropy[0, n] - entropy[0, n + 1] for n in (0, 1, 2, 4, 8)]
    np.testing.assert_allclose(drops, [0.219, 0.331, 0.294, 0.215, 0.136], atol=1e-3)
    # κ: travelling the range r costs under half the utility of a frontier seen in one scan (ρ = 0.5)
    gradient = (7 - entropy[0, SensorModel().rays_per_scan]) / (np.sqrt(2) * 7)
    assert gradient == pytest.approx(0.110, abs=1e-3)
    assert 0.4 * 0.5 * gradient < ExploreParams().kappa < 0.5 * 0.5 * gradient


def test_per_ray_map_keeps_twelve_bytes_a_voxel_and_its_scans_stay_with_their_model():
    rng = np.random.default_rng(4)
    (origin, ends), = fan_scans(rng, n_scans=1)
    per_ray = VoxelMap(EPS, BINS, model=SensorModel(evidence="per-ray"))
    scan = per_ray.scan(ends, origin)
    assert scan.counts.dtype == np.uint8 and scan.counts.shape == (len(scan.keys), 2)
    per_ray.integrate_scan(scan)
    assert per_ray.nbytes == 12 * len(per_ray)
    with pytest.raises(ValueError, match="another grid or sensor model"):
        VoxelMap(EPS, BINS, model=SensorModel(evidence="per-scan")).integrate_scan(scan)


def test_default_counts_pass_a_byte_and_the_pdf_keeps_sharpening():
    m = VoxelMap(EPS, BINS)
    origin = np.array([0.05, 0.05, 0.05])
    ends = np.repeat([[0.55, 0.05, 0.05]], 4, axis=0)
    free_voxel = np.array([[0.25, 0.05, 0.05]])
    entropies = []
    for _ in range(100):                                  # 400 free counts, past the 255 a byte holds
        m.integrate(ends, origin)
        entropies.append(m.voxel_entropy(free_voxel)[0])
    assert m.observed_counts()[:, 1].max() == 400
    assert np.all(np.diff(entropies) < 0)                 # every scan sharpens it: no halving yet


def test_per_ray_counts_clamp_by_halving_and_keep_the_estimate():
    m = VoxelMap(EPS, BINS, model=SensorModel(evidence="per-ray", count_cap=20))
    origin = np.array([0.05, 0.05, 0.05])
    ends = np.repeat([[0.55, 0.05, 0.05]], 4, axis=0)       # four rays a scan: 4 counts a voxel
    for _ in range(30):
        m.integrate(ends, origin)
        assert m.observed_counts().max() <= 20
    assert m.expected_coverage(ends[:1])[0] > 0.9 and m.expected_coverage(np.array([[0.25, 0.05, 0.05]]))[0] < 0.1
