"""The track job's plain panoramas: a detector with a twin (the fused one,
framediff_lognorm) gets them from the front end's own call
(OmniFrontEnd.apply_with_plain) when the twin is that front end unequalised,
and from the twin otherwise; the results are those of the two front ends
run one after the other either way."""

import math

import cv2
import numpy as np

import dpsym
from dpsym import track
from dpsym.data import sample_path
from dpsym.frames import open_frames
from dpsym.frontend import FrontEndSpec
from dpsym.intensity import IntensityDetector, grey


def write_frames(folder, n=14):
    """The sample with noise and, from frame 9, a bright disc walking round the mirror."""
    raw = cv2.imread(sample_path())
    rim = dpsym.estimate_mirror_region(raw)
    (cx, cy), r = rim.centre, 0.6 * rim.outer_radius
    rng = np.random.default_rng(5)
    folder.mkdir()
    for i in range(n):
        f = np.clip(raw.astype(np.int16) + rng.integers(-4, 5, raw.shape), 0, 255).astype(np.uint8)
        if i >= 9:
            a = 0.25 * i
            cv2.circle(f, (int(cx + r * math.cos(a)), int(cy + r * math.sin(a))), 22, (245, 245, 245), -1)
        cv2.imwrite(str(folder / f"{i:03d}.png"), f)
    return folder


def reference(folder, spec, build_front_end, make):
    """(detected, level, roi centre, score) per frame: the panorama by the job's
    front end, the plain one by the spec's twin (build_plain), each on its own."""
    paths = sorted(folder.iterdir())
    first = cv2.imread(str(paths[0]))
    fe, twin = build_front_end(first), spec.build_plain(first)
    det = make()
    out = []
    for p in paths:
        f = cv2.imread(str(p))
        r = det(grey(fe(f)), grey(twin(f)))
        out.append(None if r.is_reference else (bool(r.detected), float(r.level), int(r.roi.center),
                                                np.asarray(r.score).copy()))
    return out


def job(folder, detector, build_front_end):
    got = []
    track.run_track(open_frames(str(folder)), detector, build_front_end,
                    on_frame=lambda i, frame, pano, res, img: got.append(
                        None if res.is_reference else (bool(res.detected), float(res.level), int(res.roi.center),
                                                       np.asarray(res.score).copy())))
    return got


def assert_same(got, want):
    assert len(got) == len(want)
    for g, w in zip(got, want):
        assert (g is None) == (w is None)
        if g is not None:
            assert g[:3] == w[:3]
            np.testing.assert_array_equal(g[3], w[3])


def test_the_fused_job_shares_the_preprocessing_and_gives_the_results_of_the_two_front_ends(tmp_path):
    folder = write_frames(tmp_path / "f")
    spec = FrontEndSpec(polar=True, width=360)
    pp, fp = dpsym.PipelineParams(), dpsym.FusedMotionParams()
    want = reference(folder, spec, spec.build, lambda: dpsym.FusedMotionDetector(pp, fp).apply)
    det = track.FusedDetector(pp, fp, spec)
    got = job(folder, det, spec.build)
    assert det.twin._shared is True  # the front end's call made the plain panoramas
    assert_same(got, want)
    assert any(g is not None and g[0] for g in got)  # the disc is detected: the comparison is not of quiet frames


def test_a_front_end_other_than_the_twins_unequalised_self_leaves_the_plain_panoramas_to_the_twin(tmp_path):
    folder = write_frames(tmp_path / "f")
    spec = FrontEndSpec(polar=True, width=360)

    def no_median(frame):  # the job's front end: the spec's without the median
        fe = spec.build(frame)
        return dpsym.OmniFrontEnd(fe.model, fe.image_size, panorama=fe.panorama, region=fe.region,
                                  preprocess=dpsym.PreprocessParams(median=False))

    pp, fp = dpsym.PipelineParams(), dpsym.FusedMotionParams()
    want = reference(folder, spec, no_median, lambda: dpsym.FusedMotionDetector(pp, fp).apply)
    det = track.FusedDetector(pp, fp, spec)
    got = job(folder, det, no_median)
    assert det.twin._shared is False
    assert_same(got, want)


def test_framediff_lognorm_shares_it_too_and_the_other_intensity_methods_have_no_twin(tmp_path):
    folder = write_frames(tmp_path / "f")
    spec = FrontEndSpec(polar=True, width=360)
    motion = dpsym.MotionParams(reference_frames=8)
    det = IntensityDetector("framediff_lognorm", motion, spec)
    ref = IntensityDetector("framediff_lognorm", motion, spec).detector
    want = reference(folder, spec, spec.build, lambda: (lambda pano, plain: ref.apply(plain)))
    got = job(folder, det, spec.build)
    assert det.twin._shared is True
    assert_same(got, want)
    assert IntensityDetector("framediff", motion, spec).twin is None
    assert IntensityDetector("mog2", motion, spec).twin is None


def test_the_kept_plain_panorama_serves_the_next_call_only():
    raw = cv2.imread(sample_path())
    spec = FrontEndSpec(polar=True, width=360)
    fe, twin = spec.build(raw), spec.build_plain(raw)
    plain = track.FusedDetector(dpsym.PipelineParams(), dpsym.FusedMotionParams(), spec).twin
    buf = raw.copy()
    other = cv2.GaussianBlur(raw, (5, 5), 2)
    pano = plain.panoramas(fe, buf)
    np.testing.assert_array_equal(pano, fe(buf))
    np.testing.assert_array_equal(plain(other, fe(other)), twin(other))  # another frame: the twin's
    buf[:] = 255 - buf  # the same array, new content (a source that decodes into one buffer)
    np.testing.assert_array_equal(plain(buf, fe(buf)), twin(buf))  # not the plain kept two calls ago
    plain.panoramas(fe, buf)
    np.testing.assert_array_equal(plain(buf, pano), twin(buf))  # the next call for that frame: the kept one
