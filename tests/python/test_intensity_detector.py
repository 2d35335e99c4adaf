"""The intensity detectors (dpsym.IntensityMotionDetector, docs/decision.md,
"Single-evidence detectors") against the plain numpy reference written from
the document (reference_decision.IntensityReference), on simulated
sequences; quiet on still scenes, a walker found where they are; the
parameters and errors."""

import math

import numpy as np
import pytest

import dpsym

from reference_decision import IntensityReference
from test_decision import _sequence

DECISION_FIELDS = ["reference_frames", "false_alarm_rate", "sigma_floor", "noise_floor", "window", "adapt_rate",
                   "holdoff", "confirm", "confirm_radius", "smoothing", "roi_width", "peaks", "peak_separation"]


def _frames(kind, frames):
    """What the kind is given: the plain panorama for lognorm, the equalised one otherwise."""
    return [plain if kind == "lognorm" else pano for pano, plain in frames]


@pytest.mark.parametrize("kind", ["lognorm", "diff"])
@pytest.mark.parametrize("name, seed", [("walk", 0), ("lamp", 1), ("real_walk", 2)])
def test_decisions_and_levels_match_the_reference(kind, name, seed):
    _, frames = _sequence(name, 30, seed)
    p = dpsym.IntensityMotionParams(kind=kind)
    det, ref = dpsym.IntensityMotionDetector(p), IntensityReference(p)
    compared = detected = 0
    for i, img in enumerate(_frames(kind, frames)):
        r, q = det.apply(img), ref.apply(img)
        if q is None:
            assert r.is_reference and r.detected is None and math.isnan(r.level) and r.score is None
            continue
        compared += 1
        assert not r.is_reference
        assert r.level == pytest.approx(q["level"], rel=1e-9, abs=1e-9), i
        np.testing.assert_allclose(r.score, q["z"], rtol=1e-9, atol=1e-12)
        assert r.roi.center == q["center"], i
        assert r.error is r.score and r.rois[0] == r.roi
        if abs(q["level"] - q["bound"]) > 1e-6:
            assert r.detected == q["detected"], (i, q["level"], q["bound"])
        detected += r.detected
    assert compared == 22
    if name != "lamp":
        assert detected > 0  # the person walks in these scenes


@pytest.mark.parametrize("name, seed", [("walk", 0), ("real_walk", 2)])
def test_mog2_follows_the_reference_given_cv2s_mog2(name, seed):
    # opencv-python's MOG2 is another build's: levels agree to a tolerance,
    # decisions wherever the level is not near the bound
    _, frames = _sequence(name, 30, seed)
    p = dpsym.IntensityMotionParams(kind="mog2")
    det, ref = dpsym.IntensityMotionDetector(p), IntensityReference(p)
    compared = agree = 0
    for i, img in enumerate(_frames("mog2", frames)):
        r, q = det.apply(img), ref.apply(img)
        if q is None:
            assert r.is_reference
            continue
        compared += 1
        assert r.level == pytest.approx(q["level"], rel=1e-3, abs=1e-2), i
        if abs(q["level"] - q["bound"]) > 0.1:
            assert r.detected == q["detected"], i
        agree += r.detected == q["detected"]
    assert compared == 22 and agree >= compared - 1


@pytest.mark.parametrize("kind", ["lognorm", "diff", "mog2"])
def test_an_empty_room_is_quiet(kind):
    _, frames = _sequence("empty", 60, 1)
    det = dpsym.IntensityMotionDetector(dpsym.IntensityMotionParams(kind=kind))
    fired = [det.apply(f).detected for f in _frames(kind, frames)]
    assert fired[:8] == [None] * 8
    assert sum(bool(x) for x in fired[8:]) == 0


@pytest.mark.parametrize("kind", ["lognorm", "mog2"])
def test_a_walker_is_detected_where_they_are(kind):
    from dpsym.track import bearing_overlaps
    sim, frames = _sequence("walk", 60, 1)
    det = dpsym.IntensityMotionDetector(dpsym.IntensityMotionParams(kind=kind))
    results = [det.apply(f) for f in _frames(kind, frames)]
    truth = sim.truth_rows()
    moving = [i for i in range(12, len(frames)) if truth[i].get("person0_bearing") is not None]
    fired = [i for i in moving if results[i].detected]
    on = [i for i in fired if bearing_overlaps(results[i].roi.bearing, results[i].roi.width, frames[0][0].shape[1],
                                               truth[i]["person0_bearing"], truth[i]["person0_width"])]
    assert len(fired) >= 0.9 * len(moving) and len(on) >= 0.95 * len(fired), (len(fired), len(moving), len(on))


def test_the_parameters_share_the_fused_detectors_decision_fields(tmp_path):
    p, f = dpsym.IntensityMotionParams(), dpsym.FusedMotionParams()
    assert p.kind == "lognorm" and (p.history, p.var_threshold, p.count_offset) == (500, 16.0, 1.0)
    for name in DECISION_FIELDS + ["blur_sigma", "log_offset"]:
        assert getattr(p, name) == getattr(f, name), name
        assert getattr(type(p), name).__doc__, name
    with pytest.raises(ValueError, match="kind must be one of 'lognorm', 'diff', 'mog2'"):
        dpsym.IntensityMotionParams(kind="knn")
    q = dpsym.IntensityMotionParams(kind="mog2", window=30, confirm=False)
    q.save(tmp_path / "p.yml")
    assert "intensity_motion:" in (tmp_path / "p.yml").read_text()
    assert dpsym.IntensityMotionParams.load(tmp_path / "p.yml") == q
    assert dpsym.IntensityMotionDetector(q).params == q


def test_bad_input_and_parameters():
    det = dpsym.IntensityMotionDetector()
    for bad in (np.zeros((64, 360), np.float64), np.zeros((64, 360, 3), np.uint8), np.zeros(360, np.uint8)):
        with pytest.raises(TypeError):
            det.apply(bad)
    assert det.reference_count == 0
    narrow, wide = np.zeros((64, 360), np.uint8), np.zeros((64, 362), np.uint8)
    det.apply(narrow)
    with pytest.raises(TypeError, match="reset"):  # a refused frame changes nothing
        det.apply(wide)
    assert det.reference_count == 1
    det.reset()
    det.apply(wide)  # a new stream may have another size
    assert det.reference_count == 1
    with pytest.raises(ValueError, match="reference_frames"):
        dpsym.IntensityMotionDetector(dpsym.IntensityMotionParams(reference_frames=2))
    with pytest.raises(ValueError, match="roi_width"):
        dpsym.IntensityMotionDetector(dpsym.IntensityMotionParams(roi_width=400)).apply(np.zeros((8, 360), np.uint8))
    with pytest.raises(TypeError):
        dpsym.IntensityMotionDetector(dpsym.FusedMotionParams())
    assert repr(det).startswith("IntensityMotionDetector(params=IntensityMotionParams(")
