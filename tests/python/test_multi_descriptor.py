"""The multi-cue descriptor (descriptor 'multi', docs/localisation.md "The
multi-cue descriptor") from Python: S's bands and the grey bands, each row
less its mean at the norm sqrt(w / B) or sqrt((1 - w) / B), against a numpy
reference written from the definition; scores the weighted mean of the band
correlations; what each cue alone cannot survive; errors; and `dpsym map
build --descriptor multi` located with no flags."""

import numpy as np
import pytest

import dpsym
from dpsym.localisation import describe_result

from test_localisation_cli import read_csv, route_dir, run  # noqa: F401  (route_dir: a fixture)


def reference_cues(cues, B):
    """Each cue (image, share, whether its bands are means) as B rows: the
    band sums (or means), less their mean, at the norm sqrt(share / B)."""
    rows = []
    for img, share, mean in cues:
        R = img.shape[0]
        for b in range(B):
            band = img[b * R // B:(b + 1) * R // B].astype(np.float64)
            v = band.mean(axis=0) if mean else band.sum(axis=0)
            v = v - v.mean()
            n = np.sqrt((v * v).sum())
            rows.append(v / n * np.sqrt(share / B) if n > 0 else np.zeros_like(v))
    return np.array(rows)


def reference(S, G, B, w):
    return reference_cues(((S, w, False), (G, 1 - w, True)), B)


def correlation(a, b, s):
    a, b = a - a.mean(), np.roll(b, s) - b.mean()
    return float((a * b).sum() / np.sqrt((a * a).sum() * (b * b).sum()))


@pytest.mark.parametrize("w", [0.0, 0.25, 0.5, 1.0])
@pytest.mark.parametrize("B", [1, 3])
def test_multi_is_both_cues_at_their_weights(w, B):
    rng = np.random.default_rng(int(w * 100) + B)
    S = rng.uniform(0, 40, (12, 50)).astype(np.float32)
    G = rng.integers(0, 256, (12, 50)).astype(np.uint8)
    d = dpsym.place_descriptor(S, dpsym.LocalisationParams(descriptor="multi", bands=B, symmetry_weight=w), grey=G)
    assert d.shape == (2 * B, 50) and d.dtype == np.float64
    np.testing.assert_allclose(d, reference(S, G, B, w), rtol=0, atol=1e-13)


def test_scores_are_the_weighted_mean_of_the_band_correlations():
    rng = np.random.default_rng(4)
    B, W, w = 2, 40, 0.7
    p = dpsym.LocalisationParams(descriptor="multi", bands=B, symmetry_weight=w, candidates=0)
    m = dpsym.PlaceMap(p)
    cues = []
    for i in range(3):
        S, G = rng.uniform(0, 30, (10, W)).astype(np.float32), rng.integers(0, 256, (10, W)).astype(np.uint8)
        m.add(dpsym.place_descriptor(S, p, grey=G), f"p{i}")
        cues.append((S, G))
    qS, qG = rng.uniform(0, 30, (10, W)).astype(np.float32), rng.integers(0, 256, (10, W)).astype(np.uint8)
    score, _ = m.scores(dpsym.place_descriptor(qS, p, grey=qG))
    for i, (S, G) in enumerate(cues):
        qS64, S64 = qS.astype(np.float64), S.astype(np.float64)
        best = max(sum(w / B * correlation(qS64[b * 5:(b + 1) * 5].sum(0), S64[b * 5:(b + 1) * 5].sum(0), s)
                       + (1 - w) / B * correlation(qG[b * 5:(b + 1) * 5].mean(0), G[b * 5:(b + 1) * 5].mean(0), s)
                       for b in range(B)) for s in range(W))
        assert score[i] == pytest.approx(best, abs=1e-12)


def test_a_cue_that_fails_alone_is_carried_by_the_other():
    # place 0 and 1 differ only in grey (S identical), places 0 and 2 only in S: the grey cue alone cannot
    # tell 0 from 2, the symmetry cue alone cannot tell 0 from 1; multi ranks place 0 first for a query of 0
    rng = np.random.default_rng(8)
    W = 60
    S0, S2 = rng.uniform(0, 30, (8, W)).astype(np.float32), rng.uniform(0, 30, (8, W)).astype(np.float32)
    G0, G1 = rng.integers(0, 256, (8, W)).astype(np.uint8), rng.integers(0, 256, (8, W)).astype(np.uint8)
    places = [(S0, G0), (S0, G1), (S2, G0)]
    ranks = {}
    for kind in ("symmetry", "column_means", "multi"):
        p = dpsym.LocalisationParams(descriptor=kind, candidates=0)
        m = dpsym.PlaceMap(p)
        for i, (S, G) in enumerate(places):
            img = G if kind == "column_means" else S
            m.add(dpsym.place_descriptor(img, p, grey=G if kind == "multi" else None), str(i))
        q = dpsym.place_descriptor(G0 if kind == "column_means" else S0, p, grey=G0 if kind == "multi" else None)
        score, _ = m.scores(q)
        ranks[kind] = score
    assert ranks["symmetry"][0] == ranks["symmetry"][1]          # a tie: S alone cannot tell 0 from 1
    assert ranks["column_means"][0] == ranks["column_means"][2]  # a tie: grey alone cannot tell 0 from 2
    assert ranks["multi"][0] == pytest.approx(1.0) and max(ranks["multi"][1:]) < 0.9


def test_errors_name_what_is_wrong():
    S, G = np.ones((8, 20), np.float32), np.ones((8, 20), np.uint8)
    with pytest.raises(ValueError, match="made of S and the grey panorama"):
        dpsym.place_descriptor(S, descriptor="multi")
    with pytest.raises(ValueError, match="makes the multi descriptor"):
        dpsym.place_descriptor(S, descriptor="symmetry", grey=G)
    with pytest.raises(TypeError, match="symmetry is 20x8 and grey 19x8"):
        dpsym.place_descriptor(S, descriptor="multi", grey=G[:, :19])
    with pytest.raises(ValueError, match=r"symmetry_weight must be in \[0, 1\]"):
        dpsym.LocalisationParams(descriptor="multi", symmetry_weight=-0.1)
    m = dpsym.PlaceMap(descriptor="multi", bands=2)
    with pytest.raises(TypeError, match=r"2 x bands \(multi\) = 4 rows"):
        m.add(np.zeros((2, 20)), "x")


def test_describe_result_gives_the_pipelines_multi_descriptor():
    rng = np.random.default_rng(2)
    pano = rng.integers(0, 256, (32, 90)).astype(np.uint8)
    res = dpsym.SignaturePipeline().compute(pano)
    p = dpsym.LocalisationParams(descriptor="multi", bands=2)
    np.testing.assert_array_equal(describe_result(res, p), dpsym.place_descriptor(res.symmetry, p, grey=res.panorama))
    # the axes cue: H's band sums beside the grey bands
    p.symmetry_cue = "axes"
    np.testing.assert_allclose(describe_result(res, p), reference(res.hysteresis, res.panorama, 2, 0.5), rtol=0, atol=1e-13)
    assert not np.array_equal(res.hysteresis, res.symmetry)
    with pytest.raises(ValueError, match="symmetry_cue"):
        dpsym.LocalisationParams(symmetry_cue="column_means")


def test_map_build_multi_locates_with_no_flags(route_dir, tmp_path):
    d, r = route_dir
    m = tmp_path / "m.yml"
    assert run("map", "build", d / "map", "--poses", d / "map" / "poses.csv", "--front-end", d / "fe.yml",
               "--descriptor", "multi", "--bands", 2, "-o", m, "-q").returncode == 0
    loaded = dpsym.PlaceMap.load(str(m))
    assert loaded.params.descriptor == "multi" and loaded.descriptor(0).shape[0] == 4
    out = tmp_path / "l.csv"
    p = run("map", "locate", d / "map", "--map", m, "--front-end", d / "fe.yml", "-o", out)
    assert p.returncode == 0, p.stderr
    assert [int(x["place"]) for x in read_csv(out)] == list(range(len(r.places)))


# ------------------------------------------------------------------ three cues (symmetry_cue 'both')

def reference3(H, S, G, B, w, a):
    """H's band sums, S's band sums, the grey band means at the shares w a, w (1 - a), 1 - w."""
    return reference_cues(((H, w * a, False), (S, w * (1 - a), False), (G, 1 - w, True)), B)


@pytest.mark.parametrize("w,a", [(0.9, 0.9), (0.5, 0.0), (1.0, 0.5), (0.0, 1.0), (0.3, 0.7)])
@pytest.mark.parametrize("B", [1, 4])
def test_both_cues_are_h_then_s_then_grey_at_their_shares(w, a, B):
    rng = np.random.default_rng(int(w * 10) * 7 + int(a * 10) + B)
    H = rng.uniform(0, 90, (16, 40)).astype(np.float32)
    S = rng.uniform(0, 40, (16, 40)).astype(np.float32)
    G = rng.integers(0, 256, (16, 40)).astype(np.uint8)
    p = dpsym.LocalisationParams(descriptor="multi", bands=B, symmetry_cue="both", symmetry_weight=w, axes_share=a)
    d = dpsym.place_descriptor(S, p, grey=G, axes=H)
    assert d.shape == (3 * B, 40) and d.dtype == np.float64
    np.testing.assert_allclose(d, reference3(H, S, G, B, w, a), rtol=0, atol=1e-13)


def test_both_cues_score_the_weighted_mean_of_the_three_band_correlations():
    rng = np.random.default_rng(8)
    B, W, w, a = 2, 36, 0.9, 0.8
    p = dpsym.LocalisationParams(descriptor="multi", bands=B, symmetry_cue="both", symmetry_weight=w, axes_share=a,
                                 candidates=0)
    m = dpsym.PlaceMap(p)

    def three():
        return (rng.uniform(0, 90, (8, W)).astype(np.float32), rng.uniform(0, 30, (8, W)).astype(np.float32),
                rng.integers(0, 256, (8, W)).astype(np.uint8))
    places = [three() for _ in range(3)]
    for i, (H, S, G) in enumerate(places):
        m.add(dpsym.place_descriptor(S, p, grey=G, axes=H), f"p{i}")
    q = three()
    score, _ = m.scores(dpsym.place_descriptor(q[1], p, grey=q[2], axes=q[0]))
    shares = (w * a, w * (1 - a), 1 - w)
    for i, place in enumerate(places):
        def band(img, b, k):
            x = img[b * 4:(b + 1) * 4].astype(np.float64)
            return x.mean(0) if k == 2 else x.sum(0)
        best = max(sum(shares[k] / B * correlation(band(q[k], b, k), band(place[k], b, k), s)
                       for k in range(3) for b in range(B)) for s in range(W))
        assert score[i] == pytest.approx(best, abs=1e-12)


def test_both_cues_errors_name_what_is_missing():
    S, G = np.ones((8, 20), np.float32), np.full((8, 20), 2, np.uint8)
    p = dpsym.LocalisationParams(descriptor="multi", bands=2, symmetry_cue="both")
    with pytest.raises(TypeError, match="symmetry_cue 'both' takes image \\(S\\), axes \\(H\\) and grey"):
        dpsym.place_descriptor(S, p, grey=G)
    with pytest.raises(TypeError, match="symmetry_cue 'both' takes"):
        dpsym.place_descriptor(S, p, axes=S)
    with pytest.raises(TypeError, match="axes \\(H\\) is for 'multi' with symmetry_cue 'both' only"):
        dpsym.place_descriptor(S, dpsym.LocalisationParams(descriptor="multi", bands=2), grey=G, axes=S)
    with pytest.raises(TypeError, match="axes is 19x8 and grey 20x8"):
        dpsym.place_descriptor(S, p, grey=G, axes=S[:, :19])
    with pytest.raises(ValueError, match=r"axes_share must be in \[0, 1\]"):
        dpsym.LocalisationParams(descriptor="multi", symmetry_cue="both", axes_share=1.5)
    m = dpsym.PlaceMap(p)
    with pytest.raises(TypeError, match=r"3 x bands \(multi, both cues\) = 6 rows"):
        m.add(np.zeros((4, 20)), "x")


def test_describe_result_gives_both_cues_of_the_pipeline():
    rng = np.random.default_rng(3)
    pano = rng.integers(0, 256, (32, 90)).astype(np.uint8)
    res = dpsym.SignaturePipeline().compute(pano)
    p = dpsym.LocalisationParams(descriptor="multi", bands=2, symmetry_cue="both", symmetry_weight=0.9, axes_share=0.9)
    np.testing.assert_allclose(describe_result(res, p),
                               reference3(res.hysteresis, res.symmetry, res.panorama, 2, 0.9, 0.9), rtol=0, atol=1e-13)


def test_map_build_with_both_cues_locates_with_no_flags_and_refuses_other_weights(route_dir, tmp_path):
    d, r = route_dir
    m = tmp_path / "m.yml"
    p = run("map", "build", d / "map", "--poses", d / "map" / "poses.csv", "--front-end", d / "fe.yml",
            "--descriptor", "multi", "--bands", 2, "--symmetry-cue", "both", "--symmetry-weight", 0.9,
            "--axes-share", 0.75, "-o", m, "-q")
    assert p.returncode == 0, p.stderr
    loaded = dpsym.PlaceMap.load(str(m))
    lp = loaded.params
    assert (lp.descriptor, lp.symmetry_cue, lp.symmetry_weight, lp.axes_share) == ("multi", "both", 0.9, 0.75)
    assert loaded.descriptor(0).shape[0] == 6
    out = tmp_path / "l.csv"
    p = run("map", "locate", d / "map", "--map", m, "--front-end", d / "fe.yml", "-o", out)
    assert p.returncode == 0, p.stderr
    assert [int(x["place"]) for x in read_csv(out)] == list(range(len(r.places)))
    # a descriptor flag that contradicts the map is an error naming both values
    p = run("map", "locate", d / "map", "--map", m, "--front-end", d / "fe.yml", "-o", out, "--axes-share", 0.5)
    assert p.returncode == 2 and "--axes-share 0.5 contradicts" in p.stderr and "axes_share is 0.75" in p.stderr
    p = run("map", "build", d / "map", "--front-end", d / "fe.yml", "--descriptor", "multi", "--symmetry-weight", 2,
            "-o", tmp_path / "bad.yml", "-q")
    assert p.returncode == 2 and "--symmetry-weight 2" in p.stderr and "[0, 1]" in p.stderr
    assert not (tmp_path / "bad.yml").exists()


def test_descriptor_rows_is_the_rows_place_descriptor_gives():
    H = S = np.arange(16 * 30, dtype=np.float32).reshape(16, 30) % 7
    G = (np.arange(16 * 30).reshape(16, 30) % 11).astype(np.uint8)
    for kw, want in ((dict(bands=3), 3), (dict(descriptor="column_means", bands=2), 2),
                     (dict(descriptor="multi", bands=4), 8), (dict(descriptor="multi", bands=4, symmetry_cue="axes"), 8),
                     (dict(descriptor="multi", bands=5, symmetry_cue="both"), 15)):
        p = dpsym.LocalisationParams(**kw)
        assert dpsym.descriptor_rows(p) == dpsym.descriptor_rows(**kw) == want
        if p.descriptor != "multi":
            d = dpsym.place_descriptor(S, p)
        elif p.symmetry_cue == "both":
            d = dpsym.place_descriptor(S, p, grey=G, axes=H)
        else:
            d = dpsym.place_descriptor(S, p, grey=G)
        assert d.shape[0] == want
