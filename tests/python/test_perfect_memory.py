"""The perfect-memory rotational image difference, the localisation
evaluation's baseline (dpsym.evaluate.localisation): against a brute-force
reference written from its definition (every snapshot, every np.roll), the
heading convention of dpsym.PlaceMap.locate on an exact roll, and its
column in the evaluation and the report."""

import numpy as np
import pytest

import dpsym
from dpsym.evaluate import localisation as loc_eval


def brute_force(q, snapshots):
    """Per snapshot the least RMS difference over the column rolls, and the first roll that gives it."""
    rms, shift = [], []
    for s in snapshots:
        d = [np.sqrt(np.mean((q.astype(np.float64) - np.roll(s.astype(np.float64), k, axis=1)) ** 2))
             for k in range(q.shape[1])]
        rms.append(min(d))
        shift.append(int(np.argmin(d)))
    return np.array(rms), np.array(shift)


@pytest.mark.parametrize("seed,shape", [(0, (5, 16)), (1, (3, 17)), (2, (8, 40))])
def test_equals_the_brute_force_definition(seed, shape):
    rng = np.random.default_rng(seed)
    snaps = rng.integers(0, 256, (6, *shape)).astype(np.uint8)
    q = np.clip(np.roll(snaps[3], 5, axis=1) + rng.normal(0, 20, shape), 0, 255).astype(np.uint8)
    rms, shift = loc_eval.rotational_image_difference(q, snaps)
    want_rms, want_shift = brute_force(q, snaps)
    np.testing.assert_allclose(rms, want_rms, rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(shift, want_shift)
    assert int(np.argmin(rms)) == 3 and shift[3] == 5


def test_an_exact_roll_has_rms_0_and_the_heading_placemap_gives():
    rng = np.random.default_rng(7)
    W, k = 72, 10
    snaps = rng.integers(0, 256, (4, 9, W)).astype(np.uint8)
    q = np.roll(snaps[2], k, axis=1)
    rms, shift = loc_eval.rotational_image_difference(q, snaps)
    assert rms[2] == pytest.approx(0, abs=1e-6) and shift[2] == k and rms.min() == rms[2]
    # the heading -k * 360 / W is PlaceMap's for the same roll (column means of the same images)
    m = dpsym.PlaceMap(dpsym.LocalisationParams(descriptor="column_means", bands=1))
    for i, s in enumerate(snaps):
        m.add(dpsym.place_descriptor(s, m.params), f"p{i}")
    got = m.locate(dpsym.place_descriptor(q, m.params), 1)[0]
    assert got.index == 2 and got.heading == pytest.approx(-k * 360 / W, abs=1e-6) == -50.0


def test_one_comparer_serves_many_queries_as_the_definition():
    rng = np.random.default_rng(11)
    snaps = rng.integers(0, 256, (5, 4, 24)).astype(np.uint8)
    memory = loc_eval.RotationalImageDifference(snaps)
    for i in range(4):  # the snapshots' spectra are reused: every query still equals the brute force
        q = np.clip(np.roll(snaps[i], 3 * i, axis=1) + rng.normal(0, 15, (4, 24)), 0, 255)
        rms, shift = memory(q)
        want_rms, want_shift = brute_force(q, snaps)
        np.testing.assert_allclose(rms, want_rms, rtol=1e-9, atol=1e-9)
        np.testing.assert_array_equal(shift, want_shift)
    with pytest.raises(ValueError, match="same H, W"):
        memory(np.zeros(24))


def test_bad_shapes_are_refused():
    with pytest.raises(ValueError, match="same H, W"):
        loc_eval.rotational_image_difference(np.zeros((4, 8)), np.zeros((2, 4, 9)))
    with pytest.raises(ValueError, match="N >= 1"):
        loc_eval.rotational_image_difference(np.zeros((4, 8)), np.zeros((0, 4, 8)))


def test_the_evaluation_and_its_report_have_the_baseline():
    res = loc_eval.evaluate(places=3, seed=5, conditions=["same", "dimmed"], jobs=1)
    m = res["metrics"][("same", loc_eval.PERFECT_MEMORY)]
    # the same light, another heading and sensor noise: every place found, its heading within a column
    assert m["recall1"] == 1 and m["recall5"] == 1 and m["heading_median"] <= 360 / res["width"]
    text = loc_eval.report(res, loc_eval.time_queries(sizes=(20,), queries=5), 1.0, "test")
    assert loc_eval.PERFECT_MEMORY in text.split("## Recall@1")[1].splitlines()[2]  # a column of the table
    assert "ahead of every peer (column means, Fourier, perfect memory)" in text
