"""dpsym.PanoramaRemapper against the geometry written out in numpy: bearings
per spec section 5, rows, azimuth offset, handedness flip (docs/omnidirectional.md),
image points from the spec's radius and the Mei model, a render -> unwarp
round trip, cv2.remap with the returned tables, the point inverse, bad input."""

import math
import threading

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dpsym


# --------------------------------------------------------------------------
# the conventions, written out
# --------------------------------------------------------------------------

def ref_azimuth(u, W, offset, flip):
    """Image azimuth (radians) of column u: bearing (u + 0.5) * 360 / W - 180,
    image azimuth = offset - bearing (flip) or offset + bearing."""
    bearing = (np.asarray(u, float) + 0.5) * 360.0 / W - 180.0
    return np.radians(offset - bearing if flip else offset + bearing)


def ref_elevation(v, H, lo, hi, rows):
    """Elevation (radians) of row v: top edge hi, bottom edge lo."""
    t = (np.asarray(v, float) + 0.5) / H
    if rows == "equiangular":
        return np.radians(hi + t * (lo - hi))
    th, tl = math.tan(math.radians(hi)), math.tan(math.radians(lo))
    return np.arctan(th + t * (tl - th))


def hyper_constants(a, b, f):
    c = math.sqrt(a * a + b * b)
    return 2 * b * c / (b * b + c * c), f * a * a / (b * b + c * c)


def ref_hyperbolic_point(a, b, f, u0, v0, theta, phi):
    """Spec section 6: rho = gamma cos(phi) / (xi - sin(phi))."""
    xi, gamma = hyper_constants(a, b, f)
    rho = gamma * np.cos(phi) / (xi - np.sin(phi))
    return u0 + rho * np.cos(theta), v0 + rho * np.sin(theta)


def ref_hyperbolic_elevation(a, b, f, rho):
    """The root of rho = gamma cos(phi) / (xi - sin(phi)) with xi > sin(phi)."""
    xi, gamma = hyper_constants(a, b, f)
    r = rho / gamma
    return np.arcsin((r * r * xi - np.sqrt(1 + r * r * (1 - xi * xi))) / (1 + r * r))


def ref_mei_point(K, D, xi, theta, phi):
    X = np.stack([np.cos(phi) * np.cos(theta), np.cos(phi) * np.sin(theta), -np.sin(phi)], -1)
    mx, my = X[..., 0] / (X[..., 2] + xi), X[..., 1] / (X[..., 2] + xi)
    k1, k2, p1, p2 = D
    r2 = mx * mx + my * my
    radial = 1 + k1 * r2 + k2 * r2 * r2
    dx = mx * radial + 2 * p1 * mx * my + p2 * (r2 + 2 * mx * mx)
    dy = my * radial + p1 * (r2 + 2 * my * my) + 2 * p2 * mx * my
    return K[0][0] * dx + K[0][1] * dy + K[0][2], K[1][1] * dy + K[1][2]


def in_image(x, y, size):
    w, h = size
    return (x >= -0.5) & (x < w - 0.5) & (y >= -0.5) & (y < h - 0.5)


def near_image_edge(x, y, size, eps=1e-6):
    """Points so close to the edge of the image that the last bits of libm
    (which differ between platforms) decide on which side they fall."""
    w, h = size
    return ((np.abs(x + 0.5) < eps) | (np.abs(x - (w - 0.5)) < eps)
            | (np.abs(y + 0.5) < eps) | (np.abs(y - (h - 0.5)) < eps))


def assert_valid_mask(remapper, x, y, size):
    """The remapper's valid mask is the reference's in-image test, except
    where a point lies within rounding of the edge."""
    ok = in_image(x, y, size)
    decided = ~near_image_edge(x, y, size)
    np.testing.assert_array_equal((remapper.valid_mask() != 0)[decided], ok[decided])
    return ok & decided


# --------------------------------------------------------------------------
# tables
# --------------------------------------------------------------------------

@settings(max_examples=40, deadline=None)
@given(st.floats(10, 50), st.floats(10, 50), st.floats(300, 900), st.floats(250, 390), st.floats(200, 280),
       st.sampled_from(["equiangular", "cylindrical"]), st.booleans(), st.floats(-400, 400),
       st.integers(90, 400), st.integers(10, 80))
def test_hyperbolic_maps_are_the_spec_radius(a, b, f, u0, v0, rows, flip, offset, W, H):
    h = dpsym.HyperbolicMirror(a, b, f, (u0, v0))
    r = dpsym.PanoramaRemapper(h, (640, 480), width=W, height=H, min_elevation=-60, max_elevation=10,
                               rows=rows, azimuth_offset=offset, flip=flip)
    mx, my = r.maps()
    assert mx.dtype == np.float32 and mx.shape == (H, W) and r.shape == (H, W)
    vv, uu = np.mgrid[0:H, 0:W]
    x, y = ref_hyperbolic_point(a, b, f, u0, v0, ref_azimuth(uu, W, offset, flip),
                                ref_elevation(vv, H, -60, 10, rows))
    ok = assert_valid_mask(r, x, y, (640, 480))
    np.testing.assert_allclose(mx[ok], x[ok], atol=2e-4 * (1 + np.abs(x[ok]).max()) / 100)
    np.testing.assert_allclose(my[ok], y[ok], atol=2e-4 * (1 + np.abs(y[ok]).max()) / 100)
    off = r.valid_mask() == 0
    assert (mx[off] == dpsym._omni.OUTSIDE_MAP).all() and (my[off] == -1).all()


def test_unified_maps_are_the_mei_model():
    K = [[210.0, 0.8, 322.0], [0, 205.0, 236.0], [0, 0, 1]]
    D = (-0.08, 0.01, 0.002, -0.001)
    u = dpsym.UnifiedModel(K, D, 0.92)
    for rows in ("equiangular", "cylindrical"):
        p = dpsym.PanoramaParams(width=500, height=80, min_elevation=-45, max_elevation=15, rows=rows,
                                 azimuth_offset=140, flip=False)
        r = dpsym.PanoramaRemapper(u, (640, 480), p)
        mx, my = r.maps()
        vv, uu = np.mgrid[0:80, 0:500]
        x, y = ref_mei_point(K, D, 0.92, ref_azimuth(uu, 500, 140, False), ref_elevation(vv, 80, -45, 15, rows))
        ok = assert_valid_mask(r, x, y, (640, 480))
        assert ok.mean() > 0.5
        np.testing.assert_allclose(mx[ok], x[ok], atol=1e-3)
        np.testing.assert_allclose(my[ok], y[ok], atol=1e-3)


def test_polar_maps_are_linear_in_radius():
    pu = dpsym.PolarUnwrap((200.5, 150.25), 30, 140)
    for flip in (True, False):
        r = dpsym.PanoramaRemapper(pu, (400, 300), width=400, height=55, azimuth_offset=-12.5, flip=flip)
        mx, my = r.maps()
        vv, uu = np.mgrid[0:55, 0:400]
        rho = 140 - (vv + 0.5) / 55 * 110
        th = ref_azimuth(uu, 400, -12.5, flip)
        np.testing.assert_allclose(mx, 200.5 + rho * np.cos(th), atol=1e-4)
        np.testing.assert_allclose(my, 150.25 + rho * np.sin(th), atol=1e-4)


def test_params_bearings_and_elevations():
    p = dpsym.PanoramaParams(width=720, height=90, min_elevation=-60, max_elevation=30, rows="cylindrical")
    np.testing.assert_allclose(p.bearings(), (np.arange(720) + 0.5) * 0.5 - 180)
    np.testing.assert_allclose(np.radians(p.elevations()), ref_elevation(np.arange(90), 90, -60, 30,
                                                                         "cylindrical"), atol=1e-12)


# --------------------------------------------------------------------------
# remap
# --------------------------------------------------------------------------

@pytest.mark.parametrize("interpolation, flag", [("nearest", cv2.INTER_NEAREST), ("linear", cv2.INTER_LINEAR),
                                                 ("cubic", cv2.INTER_CUBIC)])
@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.float32])
def test_remap_equals_cv2_remap_with_the_maps(interpolation, flag, dtype):
    rng = np.random.default_rng(7)
    frame = cv2.GaussianBlur(rng.uniform(0, 250, (480, 640, 3)).astype(np.float32), (5, 5), 1.5).astype(dtype)
    r = dpsym.PanoramaRemapper(dpsym.HyperbolicMirror(28, 35, 550, (300.3, 244.9)), (640, 480),
                               interpolation=interpolation, fill=9)
    pano = r.remap(frame)
    assert pano.dtype == dtype and pano.shape == (120, 720, 3)
    # the library remaps on the 1/32-pixel fixed-point tables: a float frame may
    # differ from cv2's float-coordinate remap by up to gradient / 64 * sqrt(2)
    want = cv2.remap(frame, *r.maps(), flag, borderMode=cv2.BORDER_CONSTANT, borderValue=(9, 9, 9))
    assert np.abs(pano.astype(float) - want.astype(float)).max() <= 1.0
    tol = 1 if dtype != np.float32 else 0.01
    m1, m2 = r.fixed_maps()
    assert m1.dtype == np.int16 and m1.shape == (120, 720, 2)
    if interpolation == "nearest":
        assert m2 is None
    else:
        assert m2.dtype == np.uint16
        again = cv2.remap(frame, m1, m2, flag, borderMode=cv2.BORDER_CONSTANT, borderValue=(9, 9, 9))
        # cv2 (the wheel) and the library (Debian's OpenCV) may round a level apart
        assert np.abs(again.astype(float) - pano.astype(float)).max() <= tol
    # outside the mirror: fill
    assert (pano[r.valid_mask() == 0] == 9).all()


def test_render_unwarp_round_trip():
    """Render a raw image from a known panorama with the forward model, unwarp
    it, get the panorama back (away from the mirror rim)."""
    a, b, f, u0, v0 = 30.0, 40.0, 620.0, 318.7, 241.2
    lo, hi, rim, offset = -50.0, 18.0, 12.0, 23.0
    xi, gamma = hyper_constants(a, b, f)
    rim_rho = gamma * math.cos(math.radians(rim)) / (xi - math.sin(math.radians(rim)))

    def g(bearing, phi):  # the known panorama, a smooth function (radians)
        return 128 + 60 * np.sin(3 * bearing) + 40 * np.cos(4 * phi)

    yy, xx = np.mgrid[0:480, 0:640].astype(float)
    rho = np.hypot(xx - u0, yy - v0)
    theta = np.degrees(np.arctan2(yy - v0, xx - u0))
    for flip in (True, False):
        bearing = np.radians(offset - theta if flip else theta - offset)
        raw = np.where(rho <= rim_rho, g(bearing, ref_hyperbolic_elevation(a, b, f, rho)), 0).astype(np.float32)
        r = dpsym.PanoramaRemapper(dpsym.HyperbolicMirror(a, b, f, (u0, v0)), (640, 480), width=720,
                                   height=100, min_elevation=lo, max_elevation=hi, azimuth_offset=offset,
                                   flip=flip, fill=-1, region=dpsym.MirrorRegion((u0, v0), 0, rim_rho))
        pano = r.remap(raw)
        phi = ref_elevation(np.arange(100), 100, lo, hi, "equiangular")
        row_rho = gamma * np.cos(phi) / (xi - np.sin(phi))
        want = g(np.radians((np.arange(720) + 0.5) * 0.5 - 180)[None, :], phi[:, None])
        away = row_rho < rim_rho - 2
        assert away.sum() > 80
        assert np.abs(pano[away] - want[away]).max() < 0.25
        above = phi > math.radians(rim)
        assert above.sum() >= 5 and (pano[above] == -1).all()


def test_remap_is_thread_safe():
    r = dpsym.PanoramaRemapper(dpsym.HyperbolicMirror(), (640, 480))
    rng = np.random.default_rng(3)
    frames = [rng.integers(0, 256, (480, 640), np.uint8) for _ in range(4)]
    serial = [r.remap(f) for f in frames]
    out = [None] * 4

    def work(i):
        for _ in range(5):
            out[i] = r(frames[i])

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for s, o in zip(serial, out):
        np.testing.assert_array_equal(s, o)


# --------------------------------------------------------------------------
# points
# --------------------------------------------------------------------------

@pytest.mark.parametrize("model", [
    dpsym.HyperbolicMirror(30, 40, 600, (320, 240)),
    dpsym.UnifiedModel([[210, 0.8, 322], [0, 205, 236], [0, 0, 1]], (-0.08, 0.01, 0.002, -0.001), 0.92),
    dpsym.PolarUnwrap((320, 240), 30, 200),
], ids=["hyperbolic", "unified", "polar"])
def test_to_image_is_the_table_and_to_panorama_its_inverse(model):
    r = dpsym.PanoramaRemapper(model, (640, 480), width=500, height=80, min_elevation=-45,
                               max_elevation=15, rows="cylindrical", azimuth_offset=140)
    mx, my = r.maps()
    vv, uu = np.nonzero(r.valid_mask())
    img = r.to_image(np.stack([uu, vv], 1))
    np.testing.assert_allclose(img[:, 0], mx[vv, uu], atol=1e-3)
    np.testing.assert_allclose(img[:, 1], my[vv, uu], atol=1e-3)
    rng = np.random.default_rng(5)
    q = np.stack([rng.uniform(-0.5, 499.5, 1000), rng.uniform(-0.5, 79.5, 1000)], 1).reshape(10, 100, 2)
    back = r.to_panorama(r.to_image(q))
    assert back.shape == q.shape
    dx = np.abs(back[..., 0] - q[..., 0])
    assert np.minimum(dx, 500 - dx).max() < 1e-6
    np.testing.assert_allclose(back[..., 1], q[..., 1], atol=1e-6)
    assert ((back[..., 0] >= -0.5) & (back[..., 0] < 499.5)).all()
    assert r.to_image([10.0, 20.0]).shape == (2,)


def test_to_panorama_of_a_spec_point():
    a, b, f = 30, 40, 600
    r = dpsym.PanoramaRemapper(dpsym.HyperbolicMirror(a, b, f, (320, 240)), (640, 480), azimuth_offset=90)
    # image azimuth 90 degrees (down on screen) = bearing 0 = x 359.5; -10 degrees = y 59.5
    x, y = ref_hyperbolic_point(a, b, f, 320, 240, math.radians(90), math.radians(-10))
    np.testing.assert_allclose(r.to_panorama([x, y]), [359.5, 59.5], atol=1e-9)
    # flip: image azimuth 80 degrees is bearing +10, to the right
    x, y = ref_hyperbolic_point(a, b, f, 320, 240, math.radians(80), 0.0)
    np.testing.assert_allclose(r.to_panorama([x, y]), [379.5, 39.5], atol=1e-9)


# --------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------

H = dpsym.HyperbolicMirror(30, 40, 600, (320, 240))


@pytest.mark.parametrize("make, exc, fragment", [
    (lambda: dpsym.PanoramaRemapper(dpsym.HyperbolicMirror(30, 40, 600, (640, 240)), (640, 480)),
     ValueError, "model centre"),
    (lambda: dpsym.PanoramaRemapper(dpsym.PolarUnwrap((-3, 240), 10, 100), (640, 480)),
     ValueError, "outside the 640x480 image"),
    (lambda: dpsym.PanoramaRemapper(H, (640, 480), region=dpsym.MirrorRegion((700, 240), 0, 100)),
     ValueError, "region centre"),
    (lambda: dpsym.PanoramaRemapper(H, (640, 480), min_elevation=78, max_elevation=89),
     ValueError, "no elevation of"),
    (lambda: dpsym.PanoramaRemapper(dpsym.UnifiedModel(np.eye(3) * [200, 200, 1] + [[0, 0, 320], [0, 0, 240],
                                                                                  [0, 0, 0]], xi=0.0),
                                    (640, 480), min_elevation=0, max_elevation=30),
     ValueError, r"sin\(elevation\) < xi"),
    (lambda: dpsym.PanoramaRemapper(H, (640, 480), width=0), ValueError, "width"),
    (lambda: dpsym.PanoramaRemapper(H, (640, 480), min_elevation=20, max_elevation=20), ValueError,
     "smaller than max_elevation"),
    (lambda: dpsym.PanoramaRemapper(H, (640, 480), rows="cylindrical", max_elevation=90), ValueError,
     r"\(-90, 90\)"),
    (lambda: dpsym.PanoramaRemapper(H, (640, 480), rows="spherical"), ValueError, "'equiangular'"),
    (lambda: dpsym.PanoramaRemapper(H, (640, 480), region=dpsym.MirrorRegion((320, 240), 0, 5)), ValueError,
     "no pixel of the 720x120 panorama"),
    (lambda: dpsym.PanoramaRemapper(H, (0, 480)), TypeError, "image size"),
    (lambda: dpsym.PanoramaRemapper("mirror", (640, 480)), TypeError, "model must be"),
    (lambda: dpsym.PanoramaRemapper(H, 640), TypeError, "image_size"),
    (lambda: dpsym.PanoramaRemapper(H, (640, 480), dpsym.PanoramaParams(), width=5), TypeError, "not both"),
    (lambda: dpsym.PanoramaRemapper(H, (640, 480), widht=5), TypeError, "unknown keyword"),
    (lambda: dpsym.PanoramaRemapper(H, (640, 480), region=(320, 240, 100)), TypeError, "region must be"),
])
def test_bad_construction_is_a_clear_error(make, exc, fragment):
    with pytest.raises(exc, match=fragment):
        make()


def test_bad_frames_are_type_errors():
    r = dpsym.PanoramaRemapper(H, (640, 480))
    with pytest.raises(TypeError, match="frame is 641x480 but the remapper was built for 640x480"):
        r.remap(np.zeros((480, 641), np.uint8))
    with pytest.raises(TypeError, match="frame has depth"):
        r.remap(np.zeros((480, 640), np.float64))
    with pytest.raises(TypeError, match="shape"):
        r.remap(np.zeros((2, 480, 640, 1), np.uint8))
    with pytest.raises(TypeError, match="points"):
        r.to_image(np.zeros((3, 3)))


@pytest.mark.parametrize("value", ["False", "True", 0, 1, None])
def test_flip_rejects_non_bools(value):
    with pytest.raises(TypeError, match="flip must be a bool"):
        dpsym.PanoramaParams(flip=value)
    with pytest.raises(TypeError, match="flip must be a bool"):
        dpsym.PanoramaRemapper(H, (640, 480), flip=value)


def test_properties_round_trip():
    reg = dpsym.MirrorRegion((320, 240), 20, 230)
    p = dpsym.PanoramaParams(width=360, height=60, rows="cylindrical", flip=False, fill=3,
                             interpolation="cubic")
    r = dpsym.PanoramaRemapper(H, (640, 480), p, region=reg)
    assert r.model == H and r.params == p and r.region == reg and r.image_size == (640, 480)
    f = r.footprint
    assert f.centre == (320, 240) and f.inner_radius < f.outer_radius <= 232
    assert "PanoramaRemapper(HyperbolicMirror(" in repr(r)
