"""dpsym.OmniFrontEnd: a callable frame -> panorama (pre-processing then the
panorama remap) for the signature pipeline's ``front_end=``; the derived
region, parameter files, threads and bad input."""

import threading

import cv2
import numpy as np
import pytest

import dpsym
from probes import probes_raise, ticks_during


def make_front_end(**kw):
    h = dpsym.HyperbolicMirror(30, 40, 320, (161, 118))
    args = dict(panorama=dpsym.PanoramaParams(width=360, height=60, min_elevation=-45, max_elevation=15),
                preprocess=dpsym.PreprocessParams(median_ksize=3),
                region=dpsym.MirrorRegion((161, 118), 20, 105))
    args.update(kw)
    return dpsym.OmniFrontEnd(h, (320, 240), **args)


def frame(seed=0, shape=(240, 320, 3)):
    rng = np.random.default_rng(seed)
    return cv2.GaussianBlur(rng.integers(0, 256, shape, np.uint8), (7, 7), 2)


def test_is_preprocessing_then_remap():
    fe = make_front_end()
    f = frame()
    pano = fe(f)
    assert pano.shape == (60, 360) and pano.dtype == np.uint8
    pre = dpsym.preprocess(f, fe.region, fe.preprocess_params)
    np.testing.assert_array_equal(fe.preprocess(f), pre)
    r = dpsym.PanoramaRemapper(fe.model, (320, 240), fe.panorama, region=fe.region)
    np.testing.assert_array_equal(pano, r.remap(pre))
    np.testing.assert_array_equal(fe.apply(f), pano)
    np.testing.assert_array_equal(fe.remapper.remap(pre), pano)
    # colour stays colour without grayscale; grey frames work too
    colour = make_front_end(preprocess=dpsym.PreprocessParams(grayscale=False))
    assert colour(f).shape == (60, 360, 3)
    assert fe(f[..., 0]).shape == (60, 360)


def test_derived_region():
    fe = make_front_end(region=None)
    assert fe.region == fe.remapper.footprint
    assert fe.remapper.region is None
    polar = dpsym.OmniFrontEnd(dpsym.PolarUnwrap((150, 120), 25, 100), (320, 240))
    assert polar.region == dpsym.MirrorRegion((150, 120), 25, 100)


def test_save_load_round_trip(tmp_path):
    fe = make_front_end()
    path = str(tmp_path / "frontend.yml")
    fe.save(path)
    text = open(path).read()
    assert "frontend:" in text and "type: hyperbolic" in text
    back = dpsym.OmniFrontEnd.load(path)
    assert back.model == fe.model and back.panorama == fe.panorama
    assert back.preprocess_params == fe.preprocess_params and back.region == fe.region
    assert back.image_size == (320, 240)
    np.testing.assert_array_equal(back(frame(1)), fe(frame(1)))


def test_callable_from_threads():
    fe = make_front_end()
    frames = [frame(i) for i in range(4)]
    serial = [fe(f) for f in frames]
    out = [None] * 4
    errors = []

    def work(i):
        try:
            for _ in range(5):
                out[i] = fe(frames[i])
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for s, o in zip(serial, out):
        np.testing.assert_array_equal(s, o)


def test_apply_with_plain_is_the_panorama_and_the_unequalised_one():
    f = frame(3)
    for pre in (dpsym.PreprocessParams(median_ksize=3), dpsym.PreprocessParams(equalization="clahe"),
                dpsym.PreprocessParams(grayscale=False)):
        fe = make_front_end(preprocess=pre)
        pano, plain = fe.apply_with_plain(f)
        np.testing.assert_array_equal(pano, fe(f))
        # the reference: pre-processing with equalisation off, then the remap
        unequalised = pre.copy()
        unequalised.equalize = False
        off = dpsym.preprocess(f, fe.region, unequalised)
        r = dpsym.PanoramaRemapper(fe.model, (320, 240), fe.panorama, region=fe.region)
        np.testing.assert_array_equal(plain, r.remap(off))
        assert plain.shape == pano.shape and plain.dtype == pano.dtype
        assert not np.array_equal(plain, pano)  # equalisation changed the panorama
    grey = make_front_end()
    np.testing.assert_array_equal(grey.apply_with_plain(f[:, :, 1])[0], grey(f[:, :, 1]))
    with pytest.raises(TypeError, match="frame is 321x240 but the front end was built for 320x240"):
        grey.apply_with_plain(np.zeros((240, 321, 3), np.uint8))


def test_bad_input():
    fe = make_front_end()
    with pytest.raises(TypeError, match="frame is 321x240 but the front end was built for 320x240"):
        fe(np.zeros((240, 321, 3), np.uint8))
    with pytest.raises(TypeError, match="frame has type"):
        fe(np.zeros((240, 320), np.float32))
    with pytest.raises(ValueError, match="region centre"):
        make_front_end(region=dpsym.MirrorRegion((400, 100), 0, 50))
    with pytest.raises(ValueError, match="no elevation of"):
        make_front_end(panorama=dpsym.PanoramaParams(min_elevation=80, max_elevation=85))
    with pytest.raises(TypeError, match="panorama must be"):
        make_front_end(panorama={"width": 3})
    with pytest.raises(TypeError, match="model must be"):
        dpsym.OmniFrontEnd(None, (320, 240))


# --------------------------------------------------------------------------
# objects whose __init__ did not run; the GIL during table builds
# --------------------------------------------------------------------------

UNINITIALISED_PROBES = {
    "PanoramaRemapper": ("dpsym.PanoramaRemapper.__new__(dpsym.PanoramaRemapper)", [
        "obj.shape", "obj.model", "obj.params", "obj.image_size", "obj.region", "obj.footprint",
        "obj.remap(np.zeros((480, 640), np.uint8))", "obj(np.zeros((480, 640), np.uint8))",
        "obj.maps()", "obj.fixed_maps()", "obj.valid_mask()", "obj.to_image([[1.0, 2.0]])",
        "obj.to_panorama([[1.0, 2.0]])", "repr(obj)"]),
    "OmniFrontEnd": ("dpsym.OmniFrontEnd.__new__(dpsym.OmniFrontEnd)", [
        "obj.region", "obj.model", "obj.image_size", "obj.panorama", "obj.preprocess_params",
        "obj.remapper", "obj(np.zeros((480, 640), np.uint8))", "obj.apply(np.zeros((480, 640), np.uint8))",
        "obj.preprocess(np.zeros((480, 640), np.uint8))", "obj.save(os.devnull)", "repr(obj)"]),
    "PanoramaRemapper subclass": (
        "type('R', (dpsym.PanoramaRemapper,), {'__init__': lambda self: None})()",
        ["obj.shape", "obj.region", "obj.remap(np.zeros((480, 640), np.uint8))", "obj.maps()"]),
    "OmniFrontEnd subclass": (
        "type('F', (dpsym.OmniFrontEnd,), {'__init__': lambda self: None})()",
        ["obj.region", "obj(np.zeros((480, 640), np.uint8))", "obj.remapper"]),
}


@pytest.mark.parametrize("what", list(UNINITIALISED_PROBES))
def test_uninitialised_objects_raise_instead_of_crashing(what):
    make, probes = UNINITIALISED_PROBES[what]
    name = what.split()[0]
    probes_raise(make, probes, "RuntimeError", f"dpsym.{name} is not initialised: its __init__ did not run")


def test_gil_is_released_while_tables_are_built():
    # The reviewer's case: 2560x1920 frames, 2880x480 panorama (about 130 ms
    # to build); with the GIL held the ticker ran once.
    big = dpsym.HyperbolicMirror(30, 40, 1200, (1280, 960))
    during, elapsed, _ = ticks_during(lambda: dpsym.OmniFrontEnd(
        big, (2560, 1920), panorama=dpsym.PanoramaParams(width=2880, height=480)))
    assert during > 5, f"{during} ticks in {elapsed * 1000:.0f} ms of OmniFrontEnd(...)"
    during, elapsed, r = ticks_during(lambda: dpsym.PanoramaRemapper(big, (2560, 1920), width=2880,
                                                                     height=960))
    assert during > 5, f"{during} ticks in {elapsed * 1000:.0f} ms of PanoramaRemapper(...)"
    for name in ("maps", "fixed_maps"):
        during, elapsed, _ = ticks_during(lambda: [getattr(r, name)() for _ in range(10)])
        # held: a tick or two per call (between the calls)
        assert during > 25, f"{during} ticks in {elapsed * 1000:.0f} ms of 10 x {name}()"
    during, elapsed, _ = ticks_during(lambda: dpsym.MirrorRegion((1280, 960), 0, 900).mask((1920, 2560)))
    assert during > 5, f"{during} ticks in {elapsed * 1000:.0f} ms of MirrorRegion.mask"
