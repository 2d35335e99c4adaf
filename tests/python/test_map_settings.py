"""Maps carry their settings (issue 23, item 1): a map built with any
front-end, pipeline and descriptor flags stores them (map format 2, node
"settings"); `dpsym map locate` and `map evaluate --map` with no flags use
them and give exactly the rows of a locate with the build's flags; a flag
that contradicts the map is a usage error naming the flag, both values and
the map, unless --override-map-settings; a map of format 1 is located with
the flags given, as before."""

import pickle
import re
from pathlib import Path

import cv2
import pytest

import dpsym
from dpsym.data import sample_path
from dpsym.frontend import FrontEndSpec
from dpsym.simulate import routes
from cli_asserts import assert_usage, ok, run

FUZZ_CORPUS = Path(__file__).resolve().parents[2] / "fuzz" / "corpus" / "map"

# the simulated camera's mirror (routes.Route.front_end: a HyperbolicMirror at the image centre)
HYPERBOLIC = ["--hyperbolic", "30,40,600", "--centre", "320,240", "--width", "360", "--height", "48",
              "--min-elevation", "-30", "--max-elevation", "15"]
PIPELINE = ["--threshold", "60", "--band", "3", "--max-radius", "40", "--low", "4", "--high", "12"]
DESCRIPTOR = ["--descriptor", "symmetry", "--bands", "2"]


@pytest.fixture(scope="module")
def route(tmp_path_factory):
    d = tmp_path_factory.mktemp("route")
    r = routes.Route.generate(places=3, seed=4)
    r.write_run("map", d / "map")
    r.write_run("lamps", d / "lamps", seed=2)
    # the same runs as panoramas (the route's own front end), for --panorama maps
    fe = r.front_end(width=240, height=40)
    for run_name in ("map", "lamps"):
        (d / f"{run_name}_pano").mkdir()
        for f in sorted((d / run_name).glob("frame_*.png")):
            cv2.imwrite(str(d / f"{run_name}_pano" / f.name), fe(cv2.imread(str(f))))
        (d / f"{run_name}_pano" / "poses.csv").write_text((d / run_name / "poses.csv").read_text())
    return d


@pytest.fixture(scope="module")
def hyperbolic_map(route, tmp_path_factory):
    m = tmp_path_factory.mktemp("maps") / "hyp.yml"
    ok(run("map", "build", route / "map", "--poses", route / "map" / "poses.csv", *HYPERBOLIC, *PIPELINE,
           *DESCRIPTOR, "-o", m, "-q"))
    return m


def locate(route, m, out, *flags, queries="lamps"):
    return run("map", "locate", route / queries, "--map", m, "-o", out, "--truth", route / queries / "poses.csv",
               "-q", *flags)


# --------------------------------------------------------------- the library

def test_the_map_stores_the_settings_it_was_built_with(hyperbolic_map):
    m = dpsym.PlaceMap.load(hyperbolic_map)
    s = m.settings
    assert s is not None
    fe = s.front_end
    assert fe.kind == "hyperbolic"
    assert (fe.width, fe.height, fe.min_elevation, fe.max_elevation) == (360, 48, -30.0, 15.0)
    assert (fe.hyperbolic.a, fe.hyperbolic.b, fe.hyperbolic.f, fe.hyperbolic.centre) == (30.0, 40.0, 600.0,
                                                                                       (320.0, 240.0))
    p = s.pipeline
    assert (p.symmetry.threshold, p.symmetry.band, p.symmetry.max_radius) == (60.0, 3, 40)
    assert (p.hysteresis.low, p.hysteresis.high) == (4.0, 12.0)
    assert (m.params.descriptor, m.params.bands) == ("symmetry", 2)
    assert "dpsym_map_format: 2\n" in hyperbolic_map.read_text()


@pytest.mark.parametrize("ext", [".yml", ".xml", ".json"])
def test_settings_round_trip_in_every_format(tmp_path, ext):
    s = dpsym.MapSettings()
    s.front_end.kind = "annulus"
    s.front_end.annulus = dpsym.PolarUnwrap(centre=(101.5, 99.0), inner_radius=12.0, outer_radius=88.0)
    s.front_end.width, s.front_end.height = 180, 0
    s.pipeline.symmetry.threshold = 33.25
    s.pipeline.axes.radius = 2
    m = dpsym.PlaceMap(bands=1, settings=s)
    m.add([1.0, 2.0, 0.5, 4.0], "a")
    m.save(tmp_path / f"m{ext}")
    back = dpsym.PlaceMap.load(tmp_path / f"m{ext}").settings
    assert back == s
    assert back.front_end.annulus.centre == (101.5, 99.0) and back.pipeline.symmetry.threshold == 33.25
    m.settings = None
    m.save(tmp_path / f"m{ext}")
    assert dpsym.PlaceMap.load(tmp_path / f"m{ext}").settings is None


def test_settings_are_validated_when_set():
    s = dpsym.MapSettings()
    s.front_end.height = 0
    s.front_end.kind = "omnidir"  # a model's panorama has rows
    with pytest.raises(ValueError, match="height"):
        dpsym.PlaceMap(settings=s)
    with pytest.raises(TypeError, match="MapSettings"):
        dpsym.PlaceMap().settings = dpsym.PipelineParams()


def test_a_map_file_of_format_1_loads_without_settings(tmp_path):
    # maps written before the settings: the fuzzing seeds (their first byte picks the harness's mode)
    for name in ("one_place.yml", "one_place.xml", "one_place.json", "map.yml"):
        text = (FUZZ_CORPUS / name).read_bytes()[1:].decode()
        assert re.search(r"dpsym_map_format\W{0,4}1\b", text)
        (tmp_path / name).write_text(text)
        m = dpsym.PlaceMap.load(tmp_path / name)
        assert m.settings is None and len(m) >= 1


@pytest.mark.parametrize("spec", [
    dict(panorama=True),
    dict(),  # polar by default
    dict(polar=True, width=360, height=50, inner=0.3),
    dict(annulus=(320.0, 240.0, 40.0, 230.0), width=400),
    dict(hyperbolic=(30.0, 40.0, 600.0), centre=(320.0, 240.0), height=64, max_elevation=10.0),
    dict(omnidir=dpsym.UnifiedModel(K=[[150.0, 0, 161.0], [0, 151.0, 119.0], [0, 0, 1]], xi=0.8), width=200),
])
def test_a_front_end_spec_comes_back_from_the_map(spec):
    s = FrontEndSpec(**spec)
    m = s.map_front_end()
    back = FrontEndSpec.from_map(m)
    assert back.kind == s.kind
    assert back.map_front_end() == m
    assert pickle.loads(pickle.dumps(back)).map_front_end() == m
    raw = cv2.imread(sample_path()) if s.kind == "polar" else None
    if raw is not None:  # the same front end: the rim found, the same geometry
        a, b = s.build(raw), back.build(raw)
        assert (a.panorama.width, a.panorama.height) == (b.panorama.width, b.panorama.height)
        assert (a(raw) == b(raw)).all()


def test_a_front_end_file_is_given_again():
    m = dpsym.MapFrontEndParams(kind="file")
    with pytest.raises(ValueError, match="--front-end FILE again"):
        FrontEndSpec.from_map(m)


# --------------------------------------------------------------- map locate

def test_locate_without_flags_gives_the_rows_of_the_build_flags(route, hyperbolic_map, tmp_path):
    plain, flagged = tmp_path / "plain.csv", tmp_path / "flagged.csv"
    ok(locate(route, hyperbolic_map, plain))
    ok(locate(route, hyperbolic_map, flagged, *HYPERBOLIC, *PIPELINE, *DESCRIPTOR))
    assert plain.read_text() == flagged.read_text()
    assert len(plain.read_text().splitlines()) == 1 + 3
    # some of the flags, equal to the map's, are fine too
    some = tmp_path / "some.csv"
    ok(locate(route, hyperbolic_map, some, "--threshold", "60", "--width", "360", "--bands", "2"))
    assert some.read_text() == plain.read_text()


def test_a_contradicting_flag_is_an_error_naming_both_values(route, hyperbolic_map, tmp_path):
    out = tmp_path / "o.csv"
    assert_usage(locate(route, hyperbolic_map, out, "--threshold", "61"),
                 "--threshold 61", "60", str(hyperbolic_map), "--override-map-settings")
    assert_usage(locate(route, hyperbolic_map, out, "--band", "2"), "--band 2", "band 3", str(hyperbolic_map))
    assert_usage(locate(route, hyperbolic_map, out, "--width", "720"), "--width 720", "360", str(hyperbolic_map))
    assert_usage(locate(route, hyperbolic_map, out, "--centre", "321,240"), "--centre 321,240", "320,240")
    assert_usage(locate(route, hyperbolic_map, out, "--panorama"), "--panorama", "hyperbolic", str(hyperbolic_map))
    assert_usage(locate(route, hyperbolic_map, out, "--annulus", "320,240,40,230"), "--annulus", "hyperbolic")
    assert_usage(locate(route, hyperbolic_map, out, "--bands", "1"), "--bands 1", "2", str(hyperbolic_map))
    params = tmp_path / "p.yml"
    dpsym.PipelineParams().save(params)
    assert_usage(locate(route, hyperbolic_map, out, "--params", params), "--params", "threshold", "100", "60",
                 str(hyperbolic_map))
    assert not out.exists()


def test_the_override_flag_locates_with_the_flags(route, hyperbolic_map, tmp_path):
    # the map without its settings, located with every flag: what the override must give
    old = tmp_path / "old.yml"
    m = dpsym.PlaceMap.load(hyperbolic_map)
    m.settings = None
    m.save(old)
    changed = ["--threshold", "90", "--band", "2"]
    want, got = tmp_path / "want.csv", tmp_path / "got.csv"
    p = ok(run("map", "locate", route / "lamps", "--map", old, "-o", want, *HYPERBOLIC, *PIPELINE, *DESCRIPTOR,
               *changed))
    assert "does not store its settings" in p.stderr
    ok(locate(route, hyperbolic_map, got, *changed, "--override-map-settings"))
    ok(locate(route, old, want, *HYPERBOLIC, *PIPELINE, *DESCRIPTOR, *changed))  # with --truth, as got
    assert got.read_text() == want.read_text()
    unchanged = tmp_path / "unchanged.csv"
    ok(locate(route, hyperbolic_map, unchanged))
    assert unchanged.read_text() != got.read_text()  # the flags did change something
    # the descriptor is what the map holds: no override changes it
    assert_usage(locate(route, hyperbolic_map, got, "--bands", "1", "--override-map-settings"), "--bands 1")


def test_a_map_of_format_1_is_located_with_the_flags_given(route, hyperbolic_map, tmp_path):
    text = hyperbolic_map.read_text()
    start, end = text.index("settings:\n"), text.index("places:\n")
    old = tmp_path / "format1.yml"
    old.write_text(text[:start].replace("dpsym_map_format: 2", "dpsym_map_format: 1") + text[end:])
    assert dpsym.PlaceMap.load(old).settings is None
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    ok(locate(route, old, a, *HYPERBOLIC, *PIPELINE, *DESCRIPTOR))
    ok(locate(route, hyperbolic_map, b))
    assert a.read_text() == b.read_text()
    # without the pipeline flags: the defaults, as before (threshold 100, band 2, ...)
    c = tmp_path / "c.csv"
    ok(locate(route, old, c, *HYPERBOLIC, *DESCRIPTOR))
    assert c.read_text() != a.read_text()
    # and without the front-end flags the default polar unwrap, whose panoramas are not the map's width
    p = locate(route, old, c, *DESCRIPTOR)
    assert p.returncode == 1 and "width 720: this map's places have width 360" in p.stderr, p.stderr


def test_panorama_maps(route, tmp_path):
    m = tmp_path / "pano.yml"
    ok(run("map", "build", route / "map_pano", "--panorama", "--threshold", "50", "--descriptor", "symmetry",
           "-o", m, "-q"))
    assert dpsym.PlaceMap.load(m).settings.front_end.kind == "panorama"
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    ok(locate(route, m, a, queries="lamps_pano"))
    ok(locate(route, m, b, "--panorama", "--threshold", "50", queries="lamps_pano"))
    assert a.read_text() == b.read_text()
    # a mirror front end for a map of panoramas contradicts it
    assert_usage(locate(route, m, a, "--polar", queries="lamps_pano"), "--polar", "panorama", str(m))
    assert_usage(locate(route, m, a, "--width", "240", queries="lamps_pano"), "--width", "panorama")


def test_a_mirror_map_is_not_located_as_panoramas(route, tmp_path):
    m = tmp_path / "annulus.yml"
    ok(run("map", "build", route / "map", "--annulus", "320,240,40,230", "--width", "240", "-o", m, "-q"))
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    ok(locate(route, m, a))
    ok(locate(route, m, b, "--annulus", "320,240,40,230", "--width", "240"))
    assert a.read_text() == b.read_text()
    assert_usage(locate(route, m, a, "--panorama", queries="lamps_pano"), "--panorama", "annulus", str(m))
    assert_usage(locate(route, m, a, "--annulus", "320,240,40,220"), "--annulus 320,240,40,220",
                 "320,240,40,230", str(m))


def test_evaluate_a_recorded_route_with_the_map_settings(route, hyperbolic_map, tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    base = ["map", "evaluate", "--map", hyperbolic_map, "--queries", route / "lamps", "--truth",
            route / "lamps" / "poses.csv", "-q"]
    ok(run(*base, "--csv", a))
    ok(run(*base, "--csv", b, *HYPERBOLIC, *PIPELINE, *DESCRIPTOR))
    assert a.read_text() == b.read_text()
    assert_usage(run(*base, "--csv", a, "--threshold", "61"), "--threshold 61", "60", str(hyperbolic_map))
