"""Low-resolution panoramas (issue 23, item 6): the width-dependent
defaults (max_radius, hysteresis) resolved from the panorama width where it
is known (map build, map evaluate), stored in the map's settings so that
locate reproduces them; a hysteresis threshold no panorama of the width can
reach is an error naming the parameters and the size (docs/signatures.md,
"Low-resolution panoramas")."""


import cv2
import numpy as np
import pytest

import dpsym
from dpsym import localisation
from dpsym.evaluate import localisation as loc_eval
from dpsym.frontend import FrontEndSpec
from dpsym.simulate import routes
from cli_asserts import assert_usage, ok, run


# --------------------------------------------------------------- the rule

@pytest.mark.parametrize("width, radius", [
    (720, 64), (1440, 64), (5000, 64),  # at 720 columns and wider: the default, unchanged
    (360, 32), (240, 21),               # 21.33
    (120, 11),                          # 10.67: the user's 120 x 25 route
    (90, 8), (60, 5),                   # 5.33
    (50, 4), (45, 4), (12, 4), (1, 4),  # the floor
])
def test_default_max_radius_by_hand(width, radius):
    assert localisation.default_max_radius(width) == radius


@pytest.mark.parametrize("width", [0, -3, 2.5, True, "120"])
def test_default_max_radius_refuses_a_bad_width(width):
    with pytest.raises(ValueError, match="width must be an integer >= 1"):
        localisation.default_max_radius(width)


def fields(p):
    return (p.symmetry.max_radius, p.hysteresis.low, p.hysteresis.high, p.symmetry.threshold, p.symmetry.band,
            p.axes.radius, p.symmetry.border)


def test_pipeline_for_width_keeps_the_defaults_at_720_columns_and_wider():
    for w in (720, 1000):
        assert fields(localisation.pipeline_for_width(w)) == fields(dpsym.PipelineParams()) \
            == (64, 8.0, 16.0, 100.0, 2, 1, "wrap")


def test_pipeline_for_width_at_low_resolution():
    assert fields(localisation.pipeline_for_width(120)) == (11, 1.375, 2.75, 100.0, 2, 1, "wrap")
    assert fields(localisation.pipeline_for_width(60)) == (5, 0.625, 1.25, 100.0, 2, 1, "wrap")
    assert fields(localisation.pipeline_for_width(30)) == (4, 0.5, 1.0, 100.0, 2, 1, "wrap")


def test_pipeline_for_width_keeps_what_is_given():
    base = dpsym.PipelineParams()
    base.symmetry.max_radius, base.hysteresis.low, base.hysteresis.high = 20, 3.0, 6.0
    # a max_radius given: nothing resolved (the hysteresis stays as given or defaulted)
    got = localisation.pipeline_for_width(120, base, ["symmetry.max_radius"])
    assert fields(got)[:3] == (20, 3.0, 6.0)
    # only high given: max_radius and low resolved
    got = localisation.pipeline_for_width(120, base, ["hysteresis.high"])
    assert fields(got)[:3] == (11, 1.375, 6.0)
    assert base.symmetry.max_radius == 20  # the base is not changed
    with pytest.raises(ValueError, match="low 3 > high 2.75"):
        localisation.pipeline_for_width(120, base, ["hysteresis.low"])
    with pytest.raises(ValueError, match="unknown field"):
        localisation.pipeline_for_width(120, base, ["symmetry.band"])


@pytest.mark.parametrize("kind, kw, width", [
    (None, dict(panorama=True), 120), ("polar", dict(polar=True), 720), ("polar", dict(polar=True, width=96), 96),
    ("hyperbolic", dict(hyperbolic=(30, 40, 600), centre=(320, 240), width=150, height=20), 150)])
def test_the_panorama_width_of_a_front_end_spec(kind, kw, width):
    frame = np.zeros((25, 120), np.uint8)
    assert FrontEndSpec(**kw).panorama_width(frame) == width
    if kind is None:
        with pytest.raises(ValueError, match="needs a frame"):
            FrontEndSpec(**kw).panorama_width()


# --------------------------------------------------------------- defined behaviour

def test_a_hysteresis_beyond_the_reach_is_an_error_naming_it():
    pano = np.random.default_rng(1).integers(0, 256, (25, 120)).astype(np.uint8)
    p = dpsym.PipelineParams()
    p.symmetry.max_radius = 4  # S <= 8 < high 16: H would be zero on every panorama
    with pytest.raises(ValueError, match=r"hysteresis.high 16 exceeds 2 \* 4 = 8, the largest S of a 120x25 "
                                         r"panorama \(max_radius 4, border wrap"):
        dpsym.SignaturePipeline(p).compute(pano)
    # the default max_radius on a 12-column panorama: every radius is at most 6
    with pytest.raises(ValueError, match=r"2 \* 6 = 12, the largest S of a 12x25 panorama \(max_radius 64"):
        dpsym.SignaturePipeline().compute(np.ascontiguousarray(pano[:, :12]))
    # a soft signature does not use H: it runs, but an axes descriptor of it is refused
    p.signature.kind = "symmetry"
    res = dpsym.SignaturePipeline(p).compute(pano)
    assert res.hysteresis.max() == 0
    with pytest.raises(ValueError, match=r"descriptor axes: hysteresis.high 16 exceeds 8.*120x25"):
        localisation.describe_panorama(dpsym.SignaturePipeline(p), pano, [dpsym.LocalisationParams()])
    got = localisation.describe_panorama(dpsym.SignaturePipeline(p), pano,
                                         [dpsym.LocalisationParams(descriptor="symmetry")])
    assert got[0].shape == (1, 120)
    # at the reach it runs
    p.signature.kind = "axes"
    p.hysteresis.low, p.hysteresis.high = 4.0, 8.0
    assert dpsym.SignaturePipeline(p).compute(pano).signature.shape == (120,)


# --------------------------------------------------------------- map build and locate at 120 x 25

@pytest.fixture(scope="module")
def route(tmp_path_factory):
    d = tmp_path_factory.mktemp("lowres")
    r = routes.Route.generate(places=4, seed=3)
    fe = r.front_end(width=120, height=25)
    for name, seed in (("map", 0), ("lamps", 2)):
        raw = d / name
        r.write_run(name, raw, seed=seed)
        out = d / f"{name}_pano"
        out.mkdir()
        for f in sorted(raw.glob("frame_*.png")):
            cv2.imwrite(str(out / f.name), fe(cv2.imread(str(f))))
        (out / "poses.csv").write_text((raw / "poses.csv").read_text())
    return d


def test_a_120_column_map_builds_and_locates_with_no_flags(route, tmp_path):
    m, explicit = tmp_path / "m.yml", tmp_path / "explicit.yml"
    ok(run("map", "build", route / "map_pano", "--panorama", "--poses", route / "map_pano" / "poses.csv",
           "-o", m, "-q"))
    s = dpsym.PlaceMap.load(m).settings
    assert s.front_end.kind == "panorama"
    assert (s.pipeline.symmetry.max_radius, s.pipeline.hysteresis.low, s.pipeline.hysteresis.high) == \
        (11, 1.375, 2.75)
    # the same map as the values given as flags
    ok(run("map", "build", route / "map_pano", "--panorama", "--poses", route / "map_pano" / "poses.csv",
           "--max-radius", "11", "--low", "1.375", "--high", "2.75", "-o", explicit, "-q"))
    a, b = dpsym.PlaceMap.load(m), dpsym.PlaceMap.load(explicit)
    assert len(a) == len(b) == 4
    assert all(np.array_equal(a.descriptor(i), b.descriptor(i)) for i in range(len(a)))
    # locate with no flags uses the map's settings: the rows of a locate with the values given
    x, y = tmp_path / "x.csv", tmp_path / "y.csv"
    truth = route / "lamps_pano" / "poses.csv"
    ok(run("map", "locate", route / "lamps_pano", "--map", m, "-o", x, "--truth", truth, "-q"))
    ok(run("map", "locate", route / "lamps_pano", "--map", m, "-o", y, "--truth", truth, "-q", "--panorama",
           "--max-radius", "11", "--low", "1.375", "--high", "2.75"))
    assert x.read_text() == y.read_text()
    # and the old defaults contradict the map
    assert_usage(run("map", "locate", route / "lamps_pano", "--map", m, "-o", y, "-q", "--max-radius", "64"),
                 "--max-radius", "64", "11", str(m))


def test_a_given_max_radius_is_kept_and_an_unreachable_high_is_a_usage_error(route, tmp_path):
    m = tmp_path / "m.yml"
    ok(run("map", "build", route / "map_pano", "--panorama", "--max-radius", "30", "-o", m, "-q"))
    p = dpsym.PlaceMap.load(m).settings.pipeline
    assert (p.symmetry.max_radius, p.hysteresis.low, p.hysteresis.high) == (30, 8.0, 16.0)
    assert_usage(run("map", "build", route / "map_pano", "--panorama", "--max-radius", "4", "-o", m, "-q"),
                 "--max-radius 4", "hysteresis high 16 exceeds 8", "120 columns", "--high <= 8")
    assert_usage(run("map", "build", route / "map_pano", "--panorama", "--high", "30", "-o", m, "-q"),
                 "--high 30", "exceeds 22", "120 columns")
    assert_usage(run("map", "build", route / "map_pano", "--panorama", "--low", "3", "-o", m, "-q"),
                 "--low", "low 3 > high 2.75", "120 columns")


def test_a_720_column_map_keeps_the_defaults(route, tmp_path):
    m = tmp_path / "m.yml"
    ok(run("map", "build", route / "map", "--hyperbolic", "30,40,600", "--centre", "320,240", "--width", "720",
           "--height", "32", "--min-elevation", "-30", "--max-elevation", "15", "-o", m, "-q"))
    p = dpsym.PlaceMap.load(m).settings.pipeline
    assert fields(p) == fields(dpsym.PipelineParams())


# --------------------------------------------------------------- the evaluation

def test_the_route_evaluation_at_low_resolution():
    res = loc_eval.evaluate(places=3, seed=5, conditions=["dimmed"], jobs=1, width=120, height=25)
    assert (res["width"], res["height"], res["max_radius"], res["hysteresis"]) == (120, 25, 11, (1.375, 2.75))
    text = loc_eval.report(res, loc_eval.time_queries(sizes=(10,), width=120, queries=3), 0.0, "here")
    assert "120 columns wide" in text and "25 rows" in text and "max_radius 11, hysteresis low 1.375, high 2.75" \
        in text


def test_map_evaluate_takes_the_size_of_the_simulated_panoramas(tmp_path):
    out = tmp_path / "r.md"
    ok(run("map", "evaluate", "--places", "2", "--conditions", "same", "--timing-places", "10", "-j", "1",
           "--width", "60", "--height", "16", "-o", out, "-q"))
    assert "60 columns wide" in out.read_text() and "max_radius 5" in out.read_text()
    # the 16-band descriptors need 16 rows
    assert_usage(run("map", "evaluate", "--places", "2", "--conditions", "same", "--width", "60", "--height", "12",
                     "-o", out, "-q"), "--height 12", "height >= 16")
    assert_usage(run("map", "evaluate", "--places", "2", "--polar", "-q"), "--polar", "simulated route")
