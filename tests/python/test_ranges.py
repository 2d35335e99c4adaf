"""Issue 25, classes 5 and 6, from Python: each parameter's range is
enforced with the usual ValueError naming the key and the range; finite
inputs give finite results (descriptors of any scale, tracks that stay
numbers); the normalized cost under wrap with a Gaussian wider than the
image is its definition (reference_costs.normalized_image, float64)."""

import math

import numpy as np
import pytest

import dpsym
from reference_costs import normalized_image


@pytest.mark.parametrize("field", ["sector", "normalize_sigma"])
@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_a_field_unused_in_this_mode_is_still_a_number(field, value):
    # mask band and cost absolute: neither field is used, but NaN was kept (and saved)
    with pytest.raises(ValueError, match=f"{field} must be a finite number"):
        dpsym.SymmetryParams(**{field: value}).validate()


@pytest.mark.parametrize("key, value, words", [
    ("log_scale", 1e10, r"log_scale must be in \[1, 1000\]"),
    ("log_scale", 0.5, r"log_scale must be in \[1, 1000\]"),
    ("log_epsilon", 1e-300, r"log_epsilon must be in \[1e-06, 1e\+06\]"),
    ("normalize_sigma", 0.2, r"normalize_sigma must be in \[0.5, 1000\]"),
])
def test_cost_numbers_out_of_their_range_are_refused(key, value, words):
    img = np.random.default_rng(1).integers(0, 256, (20, 40)).astype(np.uint8)
    with pytest.raises(ValueError, match=words):
        dpsym.cost_image(img, cost="normalized", **{key: value})
    with pytest.raises(ValueError, match=words):
        dpsym.symmetry(img, cost="normalized", **{key: value})


def test_a_parameter_file_out_of_range_names_the_key(tmp_path):
    f = tmp_path / "p.yml"
    dpsym.SymmetryParams(cost="normalized").save(str(f))
    f.write_text(f.read_text().replace("log_scale: 32.", "log_scale: 1.0e+10"))
    with pytest.raises(ValueError, match=r"log_scale must be in \[1, 1000\]"):
        dpsym.SymmetryParams.load(str(f))


def test_a_clahe_clip_beyond_no_clipping_is_refused():
    with pytest.raises(ValueError, match=r"clahe_clip must be in \(0, 256\]"):
        dpsym.PreprocessParams(equalization="clahe", clahe_clip=1e4).validate()
    dpsym.PreprocessParams(equalization="clahe", clahe_clip=256).validate()


@pytest.mark.parametrize("descriptor", ["axes", "column_means"])
@pytest.mark.parametrize("scale", [1e300, 1e-300, 2.0 ** 900])
def test_a_descriptor_of_any_scale_scores_as_itself(descriptor, scale):
    d = np.random.default_rng(3).uniform(0, 50, (1, 32))
    m = dpsym.PlaceMap(descriptor=descriptor)
    m.add(d * scale, "scaled")
    best = m.locate(d * scale)[0]
    assert best.score == pytest.approx(1.0, abs=1e-12)  # was 0 (the squares overflowed or underflowed)
    assert best.shift == 0.0


@pytest.mark.parametrize("scale", [1e306, 1e300])
def test_a_fourier_descriptor_beyond_its_range_is_refused(scale):
    d = np.random.default_rng(4).uniform(0, 50, (1, 32))
    m = dpsym.PlaceMap(descriptor="fourier")
    with pytest.raises(ValueError, match=r"fourier descriptor's values must be in \[-1e\+150, 1e\+150\]"):
        m.add(d * scale, "huge")  # 1e306: the DFT overflowed, it scored NaN against itself
    assert len(m) == 0


@pytest.mark.parametrize("key, value", [("process_noise", 1e200), ("initial_velocity_std", 1e200),
                                        ("measurement_noise", 1e200), ("measurement_noise", 1e-200)])
def test_tracker_noises_have_ranges(key, value):
    with pytest.raises(ValueError, match=f"{key} must be in"):
        dpsym.TrackerParams(**{key: value})
    with pytest.raises(ValueError, match=f"{key} must be in"):
        dpsym.BearingTracker(**{key: value})


def test_a_time_step_that_overflows_is_refused_and_the_tracks_kept():
    t = dpsym.BearingTracker()
    for i in range(4):
        t.update([10.0 + i], 0.1)
    before = t.tracks
    assert len(before) == 1 and before[0].confirmed
    with pytest.raises(ValueError, match=r"dt must be in \(0, 1e\+06\]"):
        t.update([14.0], 1e100)  # gave tracks of NaN
    assert t.tracks == before
    for tr in t.update([14.0], 1e6):
        assert all(math.isfinite(v) for v in (tr.bearing, tr.velocity, tr.bearing_std, tr.velocity_std))


@pytest.mark.parametrize("shape", [(1, 1), (6, 1), (5, 2), (4, 3), (1, 5), (3, 7)])
@pytest.mark.parametrize("sigma", [2.5, 40.0, 300.0])
def test_a_narrow_wrapped_image_with_a_wide_gaussian_is_the_definition(shape, sigma):
    img = np.random.default_rng(shape[0] * 10 + shape[1]).integers(0, 256, shape).astype(np.uint8)
    p = dict(cost="normalized", normalize_sigma=sigma, log_scale=200.0, border="wrap")
    q = dpsym.cost_image(img, **p).astype(np.int64)
    want = normalized_image(img, **p)
    assert np.abs(q - want).max() <= 1  # float32 against float64 (docs/costs.md)


@pytest.mark.parametrize("cls", ["FusedMotionParams", "IntensityMotionParams"])
def test_the_motion_detectors_blur_and_offset_have_the_same_ranges(cls):
    with pytest.raises(ValueError, match=r"blur_sigma must be in \[0.5, 1000\]"):
        getattr(dpsym, cls)(blur_sigma=1e9)  # failed in OpenCV with its bare assertion
    with pytest.raises(ValueError, match=r"log_offset must be in \[1e-06, 1e\+06\]"):
        getattr(dpsym, cls)(log_offset=1e-300)


def test_a_frame_rate_is_at_least_what_the_tracker_takes():
    with pytest.raises(ValueError, match=r"frame_rate must be at least 1e-06"):
        dpsym.MotionParams(tracker=True, frame_rate=1e-7)  # each compared frame failed in the tracker


# The decisions' floors (docs/decision.md, "Ranges"): 1e300 was accepted,
# after which no frame could ever be detected (zscore: the errors underflowed).
@pytest.mark.parametrize("cls, key", [
    (dpsym.FusedMotionParams, "sigma_floor"), (dpsym.FusedMotionParams, "structure_sigma_floor"),
    (dpsym.IntensityMotionParams, "sigma_floor"), (dpsym.MotionParams, "sigma_floor")])
@pytest.mark.parametrize("value", [5.000001, 1e300, math.inf])
def test_a_decision_floor_past_5_log_units_is_refused(cls, key, value):
    with pytest.raises(ValueError, match=rf"{key} must be in \(0, 5\], got"):
        cls(**{key: value}).validate()
    cls(**{key: 5.0}).validate()


@pytest.mark.parametrize("value", [1.01e100, 1e300])
def test_a_variance_floor_past_1e100_is_refused(value, tmp_path):
    with pytest.raises(ValueError, match=r"variance_floor must be in \(0, 1e\+100\], got"):
        dpsym.MotionParams(variance_floor=value).validate()
    dpsym.MotionParams(variance_floor=1e100).validate()
    # in a parameter file too, named by its key
    f = tmp_path / "m.yml"
    f.write_text("%YAML:1.0\n---\nmotion:\n   variance_floor: 1e300\n")
    with pytest.raises(ValueError, match="variance_floor"):
        dpsym.MotionParams.load(str(f))
