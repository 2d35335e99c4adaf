"""The fused detector (dpsym.FusedMotionDetector, docs/decision.md) against
the plain numpy reference written from the document (reference_decision.py),
on simulated sequences; the Student-t bound; quiet on still scenes; errors."""

import math

import cv2
import numpy as np
import pytest

import dpsym
from dpsym import simulate
from dpsym.track import bearing_overlaps

from reference_decision import Reference, bound, t_quantile


@pytest.mark.parametrize("n, pfa", [(7, 0.01), (12, 0.01), (60, 0.01), (7, 0.05), (30, 0.001)])
def test_the_prediction_bound_is_the_t_quantile_widened(n, pfa):
    assert dpsym.prediction_bound(n, pfa) == pytest.approx(bound(n, pfa), rel=1e-7)


def test_the_reference_t_quantile_matches_printed_tables():
    # the reference itself, against t tables (so the comparison above is not of two wrong numbers)
    assert t_quantile(0.99, 6) == pytest.approx(3.142668, abs=2e-6)
    assert t_quantile(0.975, 30) == pytest.approx(2.042272, abs=2e-6)


def test_bad_bounds_are_errors():
    with pytest.raises(ValueError, match="at least 2 values"):
        dpsym.prediction_bound(1, 0.01)
    with pytest.raises(ValueError, match="false_alarm_rate"):
        dpsym.prediction_bound(5, 1.5)


def _sequence(name, frames, seed):
    sim = simulate.scenario(name, seed=seed, frames=frames)
    fe = sim.camera.front_end()
    plain_fe = dpsym.OmniFrontEnd(fe.model, fe.image_size, panorama=fe.panorama, region=fe.region,
                                  preprocess=dpsym.PreprocessParams(equalize=False))
    out = []
    for f in sim:
        pano, plain = (x if x.ndim == 2 else cv2.cvtColor(x, cv2.COLOR_BGR2GRAY)
                       for x in (fe(f.image), plain_fe(f.image)))
        out.append((pano, plain))
    return sim, out


@pytest.mark.parametrize("name, seed, lag", [("walk", 0, 3), ("lamp", 1, 3), ("real_walk", 2, 3), ("walk", 1, 1),
                                             ("real_far_person", 0, 5)])
def test_decisions_and_levels_match_the_reference(name, seed, lag):
    sim, frames = _sequence(name, 30, seed)
    fused = dpsym.FusedMotionParams(lag=lag)
    det = dpsym.FusedMotionDetector(fused=fused)
    ref = Reference(dpsym.SignaturePipeline(), fused)
    compared = detected = 0
    for i, (pano, plain) in enumerate(frames):
        r, q = det.apply(pano, plain), ref.apply(pano, plain)
        if q is None:
            assert r.is_reference and r.detected is None and math.isnan(r.level)
            continue
        compared += 1
        assert not r.is_reference
        assert r.level == pytest.approx(q["level"], rel=1e-4, abs=1e-4), i
        assert r.roi.center == q["center"], i
        if q["margin"] > 1e-3:  # not on a threshold itself (the two OpenCV builds may differ in an ulp)
            assert r.detected == q["detected"], (i, q)
        detected += r.detected
    assert compared == 22
    assert detected > 0  # the person walks in these scenes


@pytest.mark.parametrize("name", ["empty", "real_symmetric_object", "real_still_lighting"])
def test_still_scenes_are_quiet(name):
    _, frames = _sequence(name, 60, 1)
    det = dpsym.FusedMotionDetector()
    fired = [det.apply(p, q).detected for p, q in frames]
    assert fired[:8] == [None] * 8
    assert sum(bool(x) for x in fired[8:]) == 0


def test_a_walker_is_detected_where_they_are():
    sim, frames = _sequence("walk", 60, 1)
    det = dpsym.FusedMotionDetector()
    truth = sim.truth_rows()
    W = frames[0][0].shape[1]
    hits = fired = moving = 0
    for i, (p, q) in enumerate(frames):
        r = det.apply(p, q)
        b = truth[i].get("person0_bearing")
        if r.is_reference or b is None or i < 12:
            continue
        moving += 1
        if r.detected:
            fired += 1
            hits += bearing_overlaps(r.roi.bearing, r.roi.width, W, b, truth[i]["person0_width"])
    assert fired >= 0.9 * moving and hits >= 0.95 * fired, (fired, moving, hits)


def test_bad_input_and_parameters():
    det = dpsym.FusedMotionDetector()
    with pytest.raises(TypeError):
        det.apply(np.zeros((64, 360), np.float64))
    det.apply(np.zeros((64, 360), np.uint8))
    with pytest.raises(TypeError, match="reset"):
        det.apply(np.zeros((64, 362), np.uint8))
    assert det.reference_count == 1
    det.reset()
    assert det.reference_count == 0
    with pytest.raises(ValueError, match="reference_frames"):
        dpsym.FusedMotionParams(reference_frames=2).validate()
    with pytest.raises(ValueError):
        dpsym.FusedMotionDetector(fused=dpsym.FusedMotionParams(false_alarm_rate=0.7))
