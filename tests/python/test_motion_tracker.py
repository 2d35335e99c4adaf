"""The bearing tracker as an option of the motion detector (issue 11):
MotionParams.tracker and frame_rate, MotionDetector(..., tracker=TrackerParams)
and MotionResult.tracks, against a dpsym.BearingTracker driven by hand with
the same ROIs and dt (docs/signatures.md, docs/tracking.md)."""

import math

import numpy as np
import pytest

import dpsym


def small_params():
    return dpsym.PipelineParams(
        symmetry=dpsym.SymmetryParams(threshold=6, mask="band", band=1, max_radius=6, border="wrap"),
        axes=dpsym.AxesParams(radius=1),
        hysteresis=dpsym.HysteresisParams(low=3, high=6))


def frames(seed, n, shape=(6, 30), levels=5):
    rng = np.random.default_rng(seed)
    return [rng.integers(0, levels, shape).astype(np.uint8) for _ in range(n)]


def scene(bar, seed=1):
    """A 60 x 360 panorama (one column per degree): a blurred-noise wall, still
    bars at columns 60, 150, 240 and a moving one at `bar` (wrapping), equalised."""
    import cv2
    rng = np.random.default_rng(seed)
    img = cv2.GaussianBlur(rng.normal(0, 25, (60, 360)).astype(np.float32), (0, 0), 1.0) * 2 + 128
    for i, c in enumerate((60, 150, 240, bar)):
        cols = (np.arange(c - 7, c + 8)) % 360
        img[4:56, cols] = (20, 245, 40, 220)[i]
    return cv2.equalizeHist(np.clip(img, 0, 255).astype(np.uint8))


def measurements(r):
    return [(roi.bearing, roi.error) for roi in r.rois]


def test_fields_and_defaults():
    m = dpsym.MotionParams()
    assert m.tracker is False and m.frame_rate == 15.0
    # appended after tracks (issue 12), then the decision (issue 21)
    assert dpsym.MotionResult._fields[6:] == ("tracks", "noise", "threshold", "detected", "level")
    assert dpsym.MotionResult._fields[:6] == ("is_reference", "signature", "error", "score", "roi", "rois")
    det = dpsym.MotionDetector()
    assert det.tracker == dpsym.TrackerParams()
    t = dpsym.TrackerParams(gate=4.0, birth_hits=2)
    det = dpsym.MotionDetector(None, dpsym.MotionParams(tracker=True), t)
    assert det.tracker == t and det.motion.tracker is True
    got = det.tracker
    got.gate = 9.0  # a copy
    assert det.tracker.gate == 4.0
    assert "tracker=TrackerParams(" in repr(det)


@pytest.mark.parametrize("bad", [0, -1.0, math.nan, math.inf, 1e-320])
def test_bad_frame_rate_names_the_field(bad):
    with pytest.raises(ValueError, match="frame_rate"):
        dpsym.MotionParams(frame_rate=bad).validate()
    with pytest.raises(ValueError, match="frame_rate"):
        dpsym.MotionDetector(None, dpsym.MotionParams(tracker=True, frame_rate=bad))


def test_bad_tracker_arguments():
    with pytest.raises(TypeError, match="tracker"):
        dpsym.MotionDetector(None, None, dpsym.MotionParams())
    with pytest.raises(ValueError, match="birth_hits"):
        dpsym.MotionDetector(None, None, dpsym.TrackerParams(birth_hits=6, birth_window=5))
    with pytest.raises(TypeError, match="bool"):
        dpsym.MotionParams(tracker="yes")


def test_tracks_are_those_of_a_separate_tracker_over_a_moving_bar():
    tp = dpsym.TrackerParams(birth_hits=2, birth_window=3)
    motion = dict(reference_frames=2, error="signature_difference", peaks=2, peak_separation=20)
    on = dpsym.MotionDetector(None, dpsym.MotionParams(tracker=True, frame_rate=10, **motion), tp)
    off = dpsym.MotionDetector(None, dpsym.MotionParams(**motion), tp)
    separate = dpsym.BearingTracker(tp)
    followed = False
    for t in range(16):
        col = (330 + 4 * t) % 360  # 4 degrees a frame, across the seam at t = 8
        frame = scene(col)
        a, b = on.apply(frame), off.apply(frame)
        # everything but the tracks is the same, bit for bit
        assert a.signature.tolist() == b.signature.tolist()
        assert a.is_reference == b.is_reference
        if t < 2:
            assert a.is_reference and a.tracks is None and b.tracks is None and a.rois is None
            continue
        assert a.error.tolist() == b.error.tolist() and a.score.tolist() == b.score.tolist()
        assert a.rois == b.rois and a.roi == b.roi
        assert b.tracks == []
        want = separate.update(measurements(b), 0.1)
        assert a.tracks == want  # the same filter fed the same: equal floats
        assert all(isinstance(tr, dpsym.BearingTrack) for tr in a.tracks)
        bar = dpsym.column_bearing(col, 360)
        if t >= 6:
            followed = followed or any(tr.confirmed and abs(dpsym.wrap_bearing(tr.bearing - bar)) <= 6
                                       for tr in a.tracks)
    assert followed


@pytest.mark.parametrize("error", ["paper", "zscore", "signature_difference", "symmetry_difference"])
def test_off_changes_nothing_and_on_matches_by_hand(error):
    fs = frames(5, 8)
    m = dict(reference_frames=2, error=error, peaks=3, smoothing=1, update="running", roi_width=5)
    on = dpsym.MotionDetector(small_params(), dpsym.MotionParams(tracker=True, frame_rate=25, **m))
    off = dpsym.MotionDetector(small_params(), dpsym.MotionParams(**m))
    by_hand = dpsym.BearingTracker()
    for f in fs:
        a, b = on.apply(f), off.apply(f)
        assert a.is_reference == b.is_reference
        assert a.signature.tolist() == b.signature.tolist()
        if a.is_reference:
            assert a.tracks is None
            continue
        assert a.error.tolist() == b.error.tolist() and a.score.tolist() == b.score.tolist()
        assert a.roi == b.roi and a.rois == b.rois
        assert b.tracks == []
        assert a.tracks == by_hand.update(measurements(b), 1 / 25)
        assert on.reference.tolist() == off.reference.tolist()


def test_reset_reference_deletes_the_tracks():
    fs = frames(6, 5)
    motion = dpsym.MotionParams(tracker=True, peaks=2, roi_width=5)
    det = dpsym.MotionDetector(small_params(), motion)
    det.apply(fs[0])
    for f in fs[1:]:
        last = det.apply(f).tracks
    assert last and last[-1].id > 2
    det.reset_reference()
    assert det.apply(fs[0]).tracks is None
    by_hand = dpsym.BearingTracker()
    for i, f in enumerate(fs[1:]):
        r = det.apply(f)
        assert r.tracks == by_hand.update(measurements(r), 1 / 15)
        if i == 0:
            assert [tr.id for tr in r.tracks] == [1, 2]  # the ids start again


def test_params_file_round_trip(tmp_path):
    p = small_params()
    m = dpsym.MotionParams(tracker=True, frame_rate=12.5, peaks=2)
    t = dpsym.TrackerParams(process_noise=40.0, gate=4.5, birth_hits=2, birth_window=4, max_tracks=7)
    for ext in ("yml", "json", "xml"):
        path = tmp_path / f"d.{ext}"
        p.save(path, motion=m, tracker=t)
        assert dpsym.PipelineParams.load(path) == p
        assert dpsym.MotionParams.load(path) == m
        assert dpsym.TrackerParams.load(path) == t
        det = dpsym.MotionDetector.load(path)
        assert det.params == p and det.motion == m and det.tracker == t
    text = (tmp_path / "d.yml").read_text()
    assert "tracker: 1" in text and "frame_rate:" in text and "\ntracker:" in text
    # no tracker given: the defaults are written
    p.save(tmp_path / "plain.yml")
    assert dpsym.TrackerParams.load(tmp_path / "plain.yml") == dpsym.TrackerParams()
    assert dpsym.MotionDetector.load(tmp_path / "plain.yml").tracker == dpsym.TrackerParams()
    # a hand-written file without a tracker node: the tracker defaults
    (tmp_path / "h.yml").write_text("%YAML:1.0\n---\nmotion:\n   tracker: 1\n   frame_rate: 30\n")
    det = dpsym.MotionDetector.load(tmp_path / "h.yml")
    assert det.motion == dpsym.MotionParams(tracker=True, frame_rate=30)
    assert det.tracker == dpsym.TrackerParams()
    (tmp_path / "h.yml").write_text("%YAML:1.0\n---\nmotion:\n   tracker: 1\ntracker:\n   gate: 2.5\n")
    assert dpsym.MotionDetector.load(tmp_path / "h.yml").tracker == dpsym.TrackerParams(gate=2.5)
    # bad values name the field
    (tmp_path / "bad.yml").write_text("%YAML:1.0\n---\nmotion:\n   frame_rate: 0\n")
    with pytest.raises(ValueError, match="frame_rate"):
        dpsym.MotionDetector.load(tmp_path / "bad.yml")
    (tmp_path / "bad.yml").write_text("%YAML:1.0\n---\nmotion:\n   peaks: 1\ntracker:\n   gate: -1\n")
    with pytest.raises(ValueError, match="gate"):
        dpsym.MotionDetector.load(tmp_path / "bad.yml")
    with pytest.raises(TypeError, match="tracker"):
        p.save(tmp_path / "x.yml", tracker=m)
    with pytest.raises(ValueError, match="birth_hits"):
        p.save(tmp_path / "x.yml", tracker=dpsym.TrackerParams(birth_hits=9))
