"""The symmetry detector's decision (dpsym.MotionDetector, docs/decision.md,
"The symmetry detector's decision") against the plain numpy reference
written from the document (reference_decision.SymmetryReference), on
simulated sequences and every error option; no decision with fewer than 3
reference signatures; the tracker gets detected frames only."""

import functools
import math

import cv2
import numpy as np
import pytest

import dpsym
from dpsym import simulate

from reference_decision import SymmetryReference

ERRORS = ["paper", "zscore", "signature_difference", "symmetry_difference"]


@functools.lru_cache(maxsize=None)
def _panoramas(name, frames, seed):
    sim = simulate.scenario(name, seed=seed, frames=frames)
    fe = sim.camera.front_end()
    out = []
    for f in sim:
        p = fe(f.image)
        out.append(p if p.ndim == 2 else cv2.cvtColor(p, cv2.COLOR_BGR2GRAY))
    return tuple(out)


@pytest.mark.parametrize("error", ERRORS)
@pytest.mark.parametrize("name, seed", [("walk", 0), ("lamp", 1), ("empty", 1)])
def test_decisions_and_levels_match_the_reference(error, name, seed):
    frames = _panoramas(name, 30, seed)
    motion = dpsym.MotionParams(reference_frames=8, error=error, smoothing=4, roi_width=32)
    det = dpsym.MotionDetector(motion=motion)
    ref = SymmetryReference(dpsym.SignaturePipeline(), motion)
    compared = 0
    for i, pano in enumerate(frames):
        r, q = det.apply(pano), ref.apply(pano)
        if q is None:
            assert r.is_reference and r.detected is None and math.isnan(r.level), i
            continue
        compared += 1
        assert not r.is_reference and r.detected is not None, i
        assert r.roi.center == q["center"], i
        assert r.level == pytest.approx(q["level"], rel=1e-6, abs=1e-6), (i, r.level, q)
        if abs(q["level"] - q["bound"]) > 1e-3:  # not on the threshold itself
            assert r.detected == q["detected"], (i, q)
    assert compared == 22


def test_a_walker_is_detected_and_an_empty_room_is_not():
    # the reference: a decision, not only agreement with the reference implementation
    for name, expect in (("walk", True), ("empty", False)):
        frames = _panoramas(name, 30, 0 if name == "walk" else 1)
        det = dpsym.MotionDetector(motion=dpsym.MotionParams(reference_frames=8, error="symmetry_difference",
                                                             smoothing=4))
        fired = [det.apply(p).detected for p in frames]
        assert fired[:8] == [None] * 8
        assert (sum(fired[8:]) > 0) == expect, (name, fired)


@pytest.mark.parametrize("error", ERRORS)
@pytest.mark.parametrize("n", [1, 2])
def test_fewer_than_three_reference_signatures_give_no_decision(error, n):
    frames = _panoramas("walk", 30, 0)[:12]
    det = dpsym.MotionDetector(motion=dpsym.MotionParams(reference_frames=n, error=error))
    ref = SymmetryReference(dpsym.SignaturePipeline(), dpsym.MotionParams(reference_frames=n, error=error))
    for i, pano in enumerate(frames):
        r, q = det.apply(pano), ref.apply(pano)
        assert r.is_reference == (i < n)
        assert r.detected is None and math.isnan(r.level), i
        if q is not None:
            assert q["detected"] is None
            assert r.error is not None  # the score as without a decision


def test_signatures_added_as_reference_calibrate_it():
    frames = _panoramas("empty", 30, 1)
    pipe = dpsym.SignaturePipeline()
    det = dpsym.MotionDetector(motion=dpsym.MotionParams(reference_frames=0))
    for p in frames[:2]:
        det.add_reference_signature(pipe.signature(p))
    assert det.apply(frames[2]).detected is None
    det.add_reference(frames[3])
    r = det.apply(frames[4])
    assert r.detected is False and math.isfinite(r.level)
    det.reset_reference()
    det.add_reference(frames[5])
    assert det.apply(frames[6]).detected is None


def test_the_tracker_gets_detected_frames_only():
    frames = _panoramas("empty", 30, 1)
    det = dpsym.MotionDetector(motion=dpsym.MotionParams(reference_frames=8, tracker=True, smoothing=4))
    for p in frames:
        r = det.apply(p)
        if not r.is_reference:
            assert r.detected is False and r.tracks == []
    # without a decision every compared frame's ROI is a measurement
    det = dpsym.MotionDetector(motion=dpsym.MotionParams(reference_frames=1, tracker=True, smoothing=4))
    tracks = [det.apply(p).tracks for p in frames]
    assert any(tracks[1:])


def test_the_decision_parameters_round_trip(tmp_path):
    mp = dpsym.MotionParams(false_alarm_rate=0.05, confirm=False, confirm_radius=10, window=30)
    dpsym.PipelineParams().save(str(tmp_path / "p.yml"), motion=mp)
    assert dpsym.MotionParams.load(str(tmp_path / "p.yml")) == mp
    d = dpsym.MotionParams()
    assert (d.false_alarm_rate, d.sigma_floor, d.noise_floor, d.window, d.adapt_rate, d.holdoff, d.confirm,
            d.confirm_radius) == (0.01, 0.3, 0.25, 60, 0.05, 5, True, 64)
    with pytest.raises(ValueError, match="false_alarm_rate"):
        dpsym.MotionParams(false_alarm_rate=0.9)
    assert np.isfinite(d.sigma_floor)
