"""dpsym.PipelineParams, SignaturePipeline and MotionDetector: the pipeline
against the chain of pure-Python references (reference.py for DPS,
reference_signature.py for the rest), front ends, the motion detector's
reference bookkeeping, parameter files, errors and the GIL."""

import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dpsym
import reference_signature as ref
from reference import dps_image
from probes import probes_raise, run_in_threads, ticks_during


def small_params(border="wrap", binary=False, axes_border="follow_symmetry"):
    return dpsym.PipelineParams(
        symmetry=dpsym.SymmetryParams(threshold=6, mask="band", band=1, max_radius=6, border=border),
        axes=dpsym.AxesParams(radius=1, border=axes_border),
        hysteresis=dpsym.HysteresisParams(low=3, high=6, binary=binary))


def reference_chain(pano, p):
    """S, N, H and the signature from the references only."""
    s = p.symmetry
    S = dps_image(pano, s.threshold, s.weights, s.mask, s.band, s.sector, s.custom_mask,
                  s.max_radius, s.border, s.orientation)[0]
    follow = lambda b: s.border if b == "follow_symmetry" else b  # noqa: E731
    N = ref.row_maxima(S, p.axes.radius, follow(p.axes.border))
    H = ref.hysteresis(N, p.hysteresis.low, p.hysteresis.high, follow(p.hysteresis.border),
                       p.hysteresis.binary)
    return S, N, H, ref.signature(H)


def random_frame(seed, shape=(5, 24), levels=4):
    return np.random.default_rng(seed).integers(0, levels, shape).astype(np.uint8)


# --------------------------------------------------------------- parameters

def test_pipeline_params_defaults():
    p = dpsym.PipelineParams()
    assert p.symmetry == dpsym.SymmetryParams(border="wrap")
    assert p.axes == dpsym.AxesParams() and p.axes.border == "follow_symmetry"
    assert p.hysteresis == dpsym.HysteresisParams() and p.hysteresis.border == "follow_symmetry"
    p.validate()
    assert "PipelineParams(" in repr(p)
    assert pickle.loads(pickle.dumps(p)) == p


def test_pipeline_params_errors():
    with pytest.raises(TypeError, match="symmetry"):
        dpsym.PipelineParams(symmetry={"threshold": 3})
    with pytest.raises(TypeError, match="axes"):
        dpsym.PipelineParams(axes=dpsym.HysteresisParams())
    with pytest.raises(TypeError, match="hysteresis"):
        dpsym.PipelineParams(hysteresis=None).hysteresis = 3
    p = dpsym.PipelineParams(symmetry=dpsym.SymmetryParams(orientation="horizontal"))
    with pytest.raises(ValueError, match="vertical"):
        p.validate()
    with pytest.raises(ValueError, match="vertical"):
        dpsym.SignaturePipeline(p)
    p = dpsym.PipelineParams()
    p.hysteresis.low = 50
    with pytest.raises(ValueError, match="low must be <= high"):
        p.validate()


@pytest.mark.parametrize("ext", ["yml", "json", "xml"])
def test_one_parameter_file(tmp_path, ext):
    mask = (np.add.outer(np.arange(8), np.arange(8)) % 3 != 0).astype(np.uint8)
    p = dpsym.PipelineParams(
        symmetry=dpsym.SymmetryParams(threshold=12.5, weights=(0.5, 2.0, 1.25), mask="custom",
                                      custom_mask=mask, max_radius=7, border="clip"),
        axes=dpsym.AxesParams(radius=3, border="wrap"),
        hysteresis=dpsym.HysteresisParams(low=2.5, high=7.75, border="clip", binary=True))
    m = dpsym.MotionParams(reference_frames=4, update="running", update_rate=0.125, smoothing=2,
                           roi_width=21, error="signature_difference", variance_floor=6.25, peaks=3,
                           peak_separation=9)
    path = tmp_path / f"params.{ext}"
    p.save(path, motion=m)
    assert dpsym.PipelineParams.load(path) == p
    assert dpsym.MotionParams.load(path) == m
    det = dpsym.MotionDetector.load(str(path))
    assert det.params == p and det.motion == m
    # a pipeline file without a motion node: the motion defaults
    p.save(path)
    assert dpsym.MotionParams.load(path) == dpsym.MotionParams()
    m.save(tmp_path / f"motion.{ext}")
    assert dpsym.MotionParams.load(tmp_path / f"motion.{ext}") == m


def test_hand_written_yaml(tmp_path):
    # the documented format (docs/signatures.md); absent nodes and keys keep the defaults
    path = tmp_path / "p.yml"
    path.write_text("%YAML:1.0\n---\n"
                    "symmetry:\n   threshold: 40\n   max_radius: 32\n"
                    "axes:\n   radius: 2\n"
                    "hysteresis:\n   low: 5\n   high: 12\n   binary: 1\n"
                    "motion:\n   reference_frames: 3\n   update: running\n   roi_width: 24\n")
    p = dpsym.PipelineParams.load(path)
    assert p.symmetry == dpsym.SymmetryParams(threshold=40, max_radius=32, border="wrap")
    assert p.axes == dpsym.AxesParams(radius=2)
    assert p.hysteresis == dpsym.HysteresisParams(low=5, high=12, binary=True)
    assert dpsym.MotionParams.load(path) == dpsym.MotionParams(reference_frames=3, update="running",
                                                               roi_width=24)
    path.write_text("%YAML:1.0\n---\nhysteresis:\n   low: 9\n   high: 3\n")
    with pytest.raises(ValueError, match="low must be <= high"):
        dpsym.PipelineParams.load(path)
    path.write_text("%YAML:1.0\n---\naxes:\n   border: sideways\n")
    with pytest.raises(ValueError, match="follow_symmetry"):
        dpsym.PipelineParams.load(path)
    with pytest.raises(RuntimeError, match="cannot open"):
        dpsym.PipelineParams.load(tmp_path / "missing.yml")


def test_pipeline_params_without_init_are_the_defaults(tmp_path):
    # __new__, or a subclass whose __init__ does not call the base: the defaults
    bare = dpsym.PipelineParams.__new__(dpsym.PipelineParams)
    assert bare == dpsym.PipelineParams()
    bare.validate()
    Partial = type("Partial", (dpsym.PipelineParams,),
                   {"__init__": lambda self: setattr(self, "symmetry", dpsym.SymmetryParams(border="clip"))})
    p = Partial()
    assert p.axes == dpsym.AxesParams() and p.hysteresis == dpsym.HysteresisParams()
    p.validate()
    p.save(tmp_path / "p.yml")
    assert dpsym.PipelineParams.load(tmp_path / "p.yml").symmetry.border == "clip"
    frame = random_frame(1)
    assert dpsym.SignaturePipeline(p).signature(frame).tolist() == \
        dpsym.SignaturePipeline(dpsym.PipelineParams(symmetry=p.symmetry)).signature(frame).tolist()
    # a SignaturePipeline without __init__ has the default parameters
    bare_pipe = dpsym.SignaturePipeline.__new__(dpsym.SignaturePipeline)
    assert bare_pipe.params == dpsym.PipelineParams()
    assert bare_pipe.signature(frame).tolist() == dpsym.SignaturePipeline().signature(frame).tolist()


UNINITIALISED_DETECTORS = {
    "__new__": "dpsym.MotionDetector.__new__(dpsym.MotionDetector)",
    "subclass": "type('D', (dpsym.MotionDetector,), {'__init__': lambda self: None})()",
}
DETECTOR_PROBES = ["obj.reference_count", "obj.reference", "obj.params", "obj.motion", "repr(obj)",
                   "obj.apply(np.zeros((4, 8), np.uint8))", "obj.add_reference(np.zeros((4, 8), np.uint8))",
                   "obj.add_reference_signature(np.zeros(8))", "obj.reset_reference()"]


@pytest.mark.parametrize("what", list(UNINITIALISED_DETECTORS))
def test_uninitialised_detector_raises_instead_of_crashing(what):
    probes_raise(UNINITIALISED_DETECTORS[what], DETECTOR_PROBES, "RuntimeError",
                 "dpsym.MotionDetector is not initialised")


def test_motion_params():
    m = dpsym.MotionParams()
    assert (m.reference_frames, m.update, m.smoothing) == (1, "fixed", 0)
    assert (m.error, m.variance_floor, m.peaks, m.peak_separation) == ("paper", 1.0, 1, 0)
    assert pickle.loads(pickle.dumps(m)) == m
    for kw, word in ((dict(reference_frames=-1), "reference_frames"), (dict(update="sliding"), "update"),
                     (dict(update_rate=0), "update_rate"), (dict(update_rate=2), "update_rate"),
                     (dict(smoothing=-1), "smoothing"), (dict(roi_width=0), "roi_width"),
                     (dict(error="squared"), "error"), (dict(variance_floor=0), "variance_floor"),
                     (dict(variance_floor=-2), "variance_floor"), (dict(variance_floor=float("nan")), "variance_floor"),
                     (dict(variance_floor=float("inf")), "variance_floor"), (dict(peaks=0), "peaks"),
                     (dict(peak_separation=-1), "peak_separation")):
        with pytest.raises(ValueError, match=word):
            dpsym.MotionParams(**kw)


# --------------------------------------------------------------- pipeline

@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), border=st.sampled_from(["clip", "wrap"]),
       binary=st.booleans(), channels=st.sampled_from([1, 3]),
       axes_border=st.sampled_from(["follow_symmetry", "clip", "wrap"]))
def test_pipeline_matches_reference_chain(seed, border, binary, channels, axes_border):
    rng = np.random.default_rng(seed)
    shape = (int(rng.integers(2, 6)), int(rng.integers(8, 30))) + ((3,) if channels == 3 else ())
    pano = rng.integers(0, 4, shape).astype(np.uint8)
    p = small_params(border, binary, axes_border)
    S, N, H, s = reference_chain(pano, p)
    r = dpsym.SignaturePipeline(p).compute(pano)
    assert r.symmetry.dtype == np.uint16 and np.array_equal(r.symmetry, S)
    assert r.axes.dtype == np.uint16 and np.array_equal(r.axes, N)
    assert r.hysteresis.dtype == (np.uint8 if binary else np.uint16)
    assert np.array_equal(r.hysteresis, H)
    assert r.signature.dtype == np.float64 and r.signature.tolist() == s
    assert r.panorama is pano


def test_pipeline_calls_and_copies():
    pano = random_frame(1, (6, 30))
    p = small_params()
    pipe = dpsym.SignaturePipeline(p)
    expected = reference_chain(pano, p)[3]
    assert pipe.signature(pano).tolist() == expected
    assert pipe(pano).tolist() == expected
    assert pipe.params == p
    q = pipe.params
    q.axes.radius = 5  # a copy: the pipeline keeps its parameters
    assert pipe.params.axes.radius == 1
    p.hysteresis.low = 0  # so is the one given at construction
    assert pipe.signature(pano).tolist() == expected
    assert "SignaturePipeline(" in repr(pipe)
    assert "PipelineResult(" in repr(pipe.compute(pano))


def test_front_end_is_applied_first():
    frame = random_frame(2, (7, 26))
    calls = []

    def flip(f):
        calls.append(f.shape)
        return np.ascontiguousarray(f[1:, ::-1])

    p = small_params()
    pipe = dpsym.SignaturePipeline(p, front_end=flip)
    assert pipe.front_end is flip
    r = pipe.compute(frame)
    assert calls == [(7, 26)]
    assert np.array_equal(r.panorama, frame[1:, ::-1])
    assert r.signature.tolist() == reference_chain(frame[1:, ::-1], p)[3]
    with pytest.raises(TypeError, match="front_end"):
        dpsym.SignaturePipeline(p, front_end="flip")
    with pytest.raises(TypeError, match="panorama"):
        dpsym.SignaturePipeline(p, front_end=lambda f: f.astype(np.float64)).signature(frame)
    with pytest.raises(TypeError, match="panorama"):
        dpsym.SignaturePipeline(p, front_end=lambda f: None).signature(frame)


@pytest.mark.parametrize("bad,exc,match", [
    (np.zeros((0, 8), np.uint8), ValueError, "empty"),
    (np.zeros((4, 8, 2), np.uint8), TypeError, "channels"),
    (np.zeros((4, 8), np.float64), TypeError, "depth"),
    (np.zeros(8, np.uint8), TypeError, "shape"),
])
def test_pipeline_bad_frames(bad, exc, match):
    with pytest.raises(exc, match=match):
        dpsym.SignaturePipeline().signature(bad)
    with pytest.raises(exc, match=match):
        dpsym.MotionDetector().apply(bad)


# --------------------------------------------------------------- motion detector

def test_first_frames_form_the_reference():
    p = small_params()
    det = dpsym.MotionDetector(p, dpsym.MotionParams(reference_frames=3, roi_width=5))
    assert det.reference is None and det.reference_count == 0
    sigs = []
    for i in range(3):
        f = random_frame(10 + i)
        r = det.apply(f)
        sigs.append(reference_chain(f, p)[3])
        assert r.is_reference and r.error is None and r.roi is None and r.score is None and r.rois is None
        assert r.signature.tolist() == sigs[-1]
        assert det.reference.tolist() == ref.mean(sigs)
    mean = ref.mean(sigs)
    for i in range(3):
        f = random_frame(20 + i)
        r = det.apply(f)
        s = reference_chain(f, p)[3]
        e = ref.error(mean, s)
        assert not r.is_reference
        assert r.error.tolist() == e and r.score.tolist() == e
        c, w, start, bearing, err = ref.roi(e, 5)
        assert r.roi == dpsym.MotionROI(c, w, start, bearing, err, *ref.extent(e, c))
        assert r.rois == [r.roi]
        assert det.reference.tolist() == mean and det.reference_count == 3
    det.reset_reference()
    assert det.reference is None
    assert det.apply(random_frame(30)).is_reference


def test_explicit_reference_and_running_mean():
    p = small_params()
    det = dpsym.MotionDetector(p, dpsym.MotionParams(reference_frames=0, roi_width=3))
    with pytest.raises(RuntimeError, match="reference is empty"):
        det.apply(random_frame(1))
    f0, f1 = random_frame(2), random_frame(3)
    det.add_reference(f0)
    det.add_reference_signature(reference_chain(f1, p)[3])
    mean = ref.mean([reference_chain(f0, p)[3], reference_chain(f1, p)[3]])
    assert det.reference.tolist() == mean and det.reference_count == 2
    r = det.apply(f1)
    assert r.error.tolist() == ref.error(mean, reference_chain(f1, p)[3])

    run = dpsym.MotionDetector(p, dpsym.MotionParams(update="running", update_rate=0.5, smoothing=1,
                                                     roi_width=3))
    run.apply(f0)
    expected = reference_chain(f0, p)[3]
    for seed in (4, 5, 6):
        f = random_frame(seed)
        s = reference_chain(f, p)[3]
        r = run.apply(f)
        e = ref.error(expected, s)
        np.testing.assert_allclose(r.error, e, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(r.score, ref.smooth(e, 1), rtol=1e-12, atol=1e-9)
        expected = [0.5 * a + 0.5 * b for a, b in zip(expected, s)]
        np.testing.assert_allclose(run.reference, expected, rtol=1e-12)


def test_detector_errors_and_front_end():
    det = dpsym.MotionDetector(small_params(), dpsym.MotionParams(roi_width=5))
    det.apply(random_frame(1, (5, 24)))
    # one stream: frames of another width or height are refused (issue 14), naming both
    with pytest.raises(TypeError, match="frame is 25x5 CV_8UC1 but the detector has taken 24x5 CV_8UC1"):
        det.apply(random_frame(2, (5, 25)))
    with pytest.raises(TypeError, match="frame is 24x9"):
        det.apply(random_frame(3, (9, 24)))
    assert not det.apply(random_frame(3, (5, 24))).is_reference
    with pytest.raises(TypeError, match="length mismatch"):
        det.add_reference_signature(np.zeros(7))
    wide = dpsym.MotionDetector(small_params(), dpsym.MotionParams(roi_width=40))
    wide.apply(random_frame(1, (5, 24)))
    with pytest.raises(ValueError, match="roi_width"):
        wide.apply(random_frame(1, (5, 24)))
    with pytest.raises(TypeError, match="motion"):
        dpsym.MotionDetector(small_params(), motion=dpsym.AxesParams())
    with pytest.raises(TypeError, match="params"):
        dpsym.MotionDetector(dpsym.MotionParams())
    with pytest.raises(TypeError, match="front_end"):
        dpsym.MotionDetector(front_end=3)

    frames = []
    fe = dpsym.MotionDetector(small_params(), dpsym.MotionParams(roi_width=5),
                              front_end=lambda f: frames.append(f) or f[:, ::-1].copy())
    f = random_frame(4)
    assert fe.apply(f).signature.tolist() == reference_chain(f[:, ::-1], small_params())[3]
    fe.add_reference(f)
    assert len(frames) == 2 and fe.reference_count == 2
    assert "MotionDetector(" in repr(fe)


# --------------------------------------------------------------- GIL and threads

def big_panorama(seed, shape=(240, 720)):
    return np.random.default_rng(seed).integers(0, 256, shape).astype(np.uint8)


def test_gil_is_released(monkeypatch):
    # the reference kernel keeps one call long (the SIMD kernels take a few ms,
    # too short for a ticker that wakes every millisecond to tell)
    monkeypatch.setenv("DPSYM_KERNEL", "scalar")
    pano = big_panorama(1)
    p = dpsym.PipelineParams(symmetry=dpsym.SymmetryParams(threshold=400, mask="none",
                                                           max_radius=24, border="wrap"))
    for call in (lambda: dpsym.SignaturePipeline(p).compute(pano), lambda: det.apply(pano)):
        det = dpsym.MotionDetector(p)
        ticks, seconds, _ = ticks_during(call)
        assert seconds > 0.03, f"the call took only {seconds * 1e3:.1f} ms: too short to tell"
        assert ticks > 5, f"{ticks} ticks in {seconds * 1e3:.0f} ms"


def test_threads_share_a_detector_safely():
    p = dpsym.PipelineParams(symmetry=dpsym.SymmetryParams(max_radius=16, border="wrap"))
    frames = [big_panorama(10 + i, (40, 180)) for i in range(4)]
    pipe = dpsym.SignaturePipeline(p)
    sigs = [pipe.signature(f) for f in frames]
    det = dpsym.MotionDetector(p, dpsym.MotionParams(reference_frames=0))
    det.add_reference_signature(sigs[0])
    results = run_in_threads(lambda k: det.apply(frames[k % 4]), 12)
    for k, r in enumerate(results):
        assert np.array_equal(r.signature, sigs[k % 4])
        assert np.array_equal(r.error, dpsym.signature_error(sigs[0], sigs[k % 4]))
