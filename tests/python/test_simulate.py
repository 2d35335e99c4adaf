"""dpsym.simulate: people drawn where the ground truth says (located in the
unwarped panorama), lighting events where they are listed, determinism from
the seed, the ground truth files, the video and image-folder writers."""

import math
from dataclasses import replace

import cv2
import numpy as np
import pytest

import dpsym
from dpsym import simulate

FRAMES = 60


@pytest.fixture(scope="module")
def cam():
    return simulate.Camera()


@pytest.fixture(scope="module")
def remapper(cam):
    return cam.front_end().remapper


def wrap(b):
    return (b + 180.0) % 360.0 - 180.0


def pano(remapper, img):
    return remapper.remap(img).astype(np.float32)


def locate(remapper, frame, background, person):
    """Bearing of `person` in the panorama: the centroid of the columns that
    differ from the empty room, in a window around the truth (circular)."""
    W = remapper.params.width
    d = np.abs(pano(remapper, frame.image) - pano(remapper, background.image)).sum(-1)
    prof = (d > 30).sum(0).astype(np.float64)
    u = (person.bearing + 180) * W / 360 - 0.5
    half = person.width * W / 360 / 2
    cols = np.arange(int(math.floor(u - half - 6)), int(math.ceil(u + half + 6)) + 1)
    p = prof[cols % W]
    assert p.sum() > 0, f"nothing drawn near bearing {person.bearing}"
    c = (cols * p).sum() / p.sum()
    occupied = cols[p > 0.25 * p.max()]
    width = (occupied.max() - occupied.min() + 1) * 360 / W
    return wrap((c + 0.5) * 360 / W - 180), width


def empty_like(sim):
    return simulate.Simulation(camera=sim.camera, people=[], lighting=sim.lighting, frames=len(sim), fps=sim.fps,
                               seed=sim.seed, props=sim.props)


# ----------------------------------------------------------------------------- camera

def test_camera_front_end_matches(cam):
    fe = cam.front_end(width=720, height=128)
    assert isinstance(fe, dpsym.OmniFrontEnd)
    assert fe.panorama.width == 720 and fe.panorama.height == 128
    assert fe.panorama.min_elevation == cam.min_elevation and fe.panorama.max_elevation == cam.max_elevation
    assert fe.panorama.flip == cam.flip and fe.panorama.azimuth_offset == cam.azimuth_offset
    assert tuple(fe.image_size) == tuple(cam.image_size)
    assert fe.region.outer_radius == cam.region.outer_radius
    np.testing.assert_allclose(cam.model().K, cam.mirror.to_unified().K)
    assert cam.front_end(rows="cylindrical").panorama.rows == "cylindrical"
    f = simulate.Simulation(camera=cam, frames=1).render(0)
    assert f.image.shape == (480, 640, 3) and f.image.dtype == np.uint8
    assert fe(f.image).shape == (128, 720)


# ----------------------------------------------------------------------------- determinism

def test_deterministic_from_seed():
    a = simulate.scenario("lamp_flicker", seed=5, frames=20)
    b = simulate.scenario("lamp_flicker", seed=5, frames=20)
    fa = [a.render(i).image for i in (0, 7, 19)]
    fb = [b.render(i).image for i in (19, 7, 0)][::-1]      # other order, other object
    for x, y in zip(fa, fb):
        assert x.tobytes() == y.tobytes()
    assert a.render(7).image.tobytes() == fa[1].tobytes()   # again, same object
    assert a.truth_rows() == b.truth_rows()
    c = simulate.scenario("lamp_flicker", seed=6, frames=20)
    assert c.render(7).image.tobytes() != fa[1].tobytes()
    # consecutive frames differ (noise, motion), the noise is not a fixed pattern
    n0 = a.render(0).image.astype(int) - empty_like(a).render(0).image.astype(int)
    assert not n0.any()                                     # nobody there yet: same room, same noise
    d = a.render(1).image.astype(int) - a.render(0).image.astype(int)
    assert 1.5 < d.std() < 6


def test_room_independent_of_people_and_lighting():
    a = simulate.Simulation(seed=3, frames=2)
    b = simulate.Simulation(seed=3, frames=2, people=[simulate.Person.standing(0, 2.0, enter=100.0)])
    assert a.render(1).image.tobytes() == b.render(1).image.tobytes()
    c = simulate.Simulation(seed=4, frames=2)
    assert a.render(1).image.tobytes() != c.render(1).image.tobytes()


# ----------------------------------------------------------------------------- people

@pytest.mark.parametrize("name", ["walk", "two_people", "three_people", "stop_and_go", "far_person", "crowd5"])
def test_people_where_the_truth_says(name, remapper):
    sim = simulate.scenario(name, seed=2, frames=FRAMES)
    bg = empty_like(sim)
    checked = 0
    for i in range(0, FRAMES, 4):
        f, e = sim.render(i), bg.render(i)
        for p in f.people:
            if not p.visible or p.occlusion > 0:
                continue
            # skip people overlapping another present one (their columns mix)
            others = [q for q in f.people if q.id != p.id and q.present]
            if any(abs(wrap(q.bearing - p.bearing)) < (q.width + p.width) / 2 + 4 for q in others):
                continue
            b, width = locate(remapper, f, e, p)
            assert abs(wrap(b - p.bearing)) < 1.5, (name, i, p)
            assert abs(width - p.width) < 0.35 * p.width + 2, (name, i, p, width)
            checked += 1
    assert checked >= 10


def test_walk_crosses_the_seam(remapper):
    sim = simulate.scenario("walk", seed=0, frames=FRAMES)
    bg = empty_like(sim)
    rows = sim.truth_rows()
    b = np.array([r["person0_bearing"] if r["person0_bearing"] is not None else np.nan for r in rows])
    jumps = np.nonzero(np.abs(np.diff(b)) > 180)[0]
    assert len(jumps) == 1                                  # crosses +-180 once
    for i in (jumps[0], jumps[0] + 1):                      # either side, the figure straddles the seam
        f = sim.render(int(i))
        p = f.people[0]
        assert abs(abs(p.bearing) - 180) < p.width / 2
        got, _ = locate(remapper, f, bg.render(int(i)), p)
        assert abs(wrap(got - p.bearing)) < 1.5


def test_people_before_entering_are_absent():
    sim = simulate.scenario("walk", seed=0, frames=FRAMES)
    rows = sim.truth_rows()
    assert rows[0]["people"] == 0 and rows[0]["person0_bearing"] is None
    assert sim.render(0).empty and not sim.render(FRAMES - 1).empty
    assert sim.render(0).image.tobytes() == empty_like(sim).render(0).image.tobytes()


def test_occlusion_order():
    near = simulate.Person(path=((0.0, 30.0, 1.8), (2.0, -30.0, 1.8)), look=11)
    far = simulate.Person(path=((0.0, -30.0, 3.0), (2.0, 30.0, 3.0)), look=12)
    sim = simulate.Simulation(people=[near, far], frames=31, fps=15.0, seed=1)
    only_near = simulate.Simulation(people=[near], frames=31, fps=15.0, seed=1)
    rows = sim.truth_rows()
    truths = [sim.truth(i)[0] for i in range(31)]
    mid = 15                                                # both at bearing 0
    t_near, t_far = truths[mid]
    assert abs(t_near.bearing) < 1e-6 and abs(t_far.bearing) < 1e-6
    assert t_near.visible and t_near.occlusion == 0
    assert not t_far.visible and t_far.occlusion == 1.0 and t_far.present
    assert rows[mid]["people"] == 1 and rows[mid]["person1_bearing"] is None
    assert rows[0]["people"] == 2
    # partly hidden on the way: occlusion grows then falls, visible while < 0.5
    occ = [t[1].occlusion for t in truths]
    assert occ[0] == 0 and max(occ) == 1.0 and occ[-1] == 0
    assert all(t[1].visible == (t[1].occlusion < 0.5) for t in truths)
    # the nearer person is drawn over the farther one: where both stand, the
    # frame equals the frame with the near person alone
    a, b = sim.render(mid).image, only_near.render(mid).image
    fe = sim.camera.front_end()
    pa, pb = fe.remapper.remap(a).astype(int), fe.remapper.remap(b).astype(int)
    bearings, elevations = fe.panorama.bearings(), fe.panorama.elevations()
    cols = np.abs(bearings) < 2.5                           # the near one's torso (+-0.08 m) ...
    rows = (elevations > 2) & (elevations < 12)             # ... between waist and chest
    assert np.abs(pa[rows][:, cols] - pb[rows][:, cols]).max() <= 1    # the far one is hidden behind it
    diff = np.abs(a.astype(int) - b.astype(int)).max(-1)
    assert (diff > 12).sum() > 10                           # but shows through the gaps (arms, neck)
    # angular widths from the physical width and the distance
    assert t_near.width == pytest.approx(2 * math.degrees(math.atan(0.25 / 1.8)), abs=1e-3)


def test_person_constructors():
    p = simulate.Person.walking(bearing=170, distance=2.0, speed=20.0, start=1.0, duration=2.0)
    assert p.state(0.0) == (170.0, 2.0)
    b, d = p.state(2.0)
    assert b == pytest.approx(-170.0) and d == pytest.approx(2.0)
    q = simulate.Person.line((2.0, -2.0), (2.0, 2.0), t0=0.0, t1=4.0)
    b0, d0 = q.state(0.0); b1, d1 = q.state(2.0)
    assert b0 == pytest.approx(-45.0) and d0 == pytest.approx(math.hypot(2, 2))
    assert b1 == pytest.approx(0.0, abs=1e-6) and d1 == pytest.approx(2.0, abs=1e-3)
    s = simulate.Person.standing(-90, 2.5, enter=1.0, leave=2.0)
    assert not s.present(0.5) and s.present(1.0) and not s.present(2.0)


# ----------------------------------------------------------------------------- lighting

def region_mean(sim, img):
    r = sim.camera.mirror_region()
    m = r.mask(img.shape[:2]) > 0
    return float(img[m].mean())


def event_frame(sim, prefix):
    rows = sim.truth_rows()
    hits = [r["frame"] for r in rows if any(e.startswith(prefix) for e in r["events"].split(";") if e)]
    assert len(hits) == 1, (prefix, hits)
    return hits[0]


def test_dimming_lowers_the_mean_by_its_gain():
    sim = simulate.Simulation(lighting=[simulate.Dimming(gain=0.5, start=1.0, duration=0.0)], frames=20, seed=2)
    k = event_frame(sim, "dim_start@0.50")
    assert k == 15 and event_frame(sim, "dim_end@0.50") == 15
    before, at, after = (sim.render(i) for i in (k - 1, k, k + 3))
    assert before.gain == 1.0 and at.gain == 0.5 and after.gain == 0.5
    assert region_mean(sim, at.image) / region_mean(sim, before.image) == pytest.approx(0.5, abs=0.03)
    assert region_mean(sim, sim.render(k - 3).image) == pytest.approx(region_mean(sim, before.image), rel=0.01)
    ramp = simulate.Simulation(lighting=[simulate.Dimming(gain=0.5, start=1.0, duration=1.0)], frames=40, seed=2)
    g = [f.gain for f in (ramp.render(i) for i in range(10, 35))]
    assert g[0] == 1.0 and g[-1] == 0.5 and all(x >= y for x, y in zip(g, g[1:]))
    assert event_frame(ramp, "dim_end") == 30


def test_lamp_brightens_its_sector_only(remapper):
    sim = simulate.scenario("lamp", seed=4, frames=FRAMES)
    lamp = sim.lighting[0]
    k = event_frame(sim, f"lamp_on@{lamp.bearing:g}")
    bg = empty_like(sim)                                    # no person in the way
    W = remapper.params.width
    bearings = (np.arange(W) + 0.5) * 360 / W - 180

    def sector(img, b, half=20):
        p = pano(remapper, img)
        cols = np.abs(wrap(bearings - b)) < half
        return float(p[:, cols].mean())

    pre, prev, on = bg.render(k - 2).image, bg.render(k - 1).image, bg.render(k).image
    assert sector(on, lamp.bearing) / sector(prev, lamp.bearing) > 1.3
    assert sector(on, lamp.bearing + 180) / sector(prev, lamp.bearing + 180) == pytest.approx(1.0, abs=0.02)
    assert sector(prev, lamp.bearing) / sector(pre, lamp.bearing) == pytest.approx(1.0, abs=0.01)
    assert sim.render(k).gain == 1.0                        # a lamp is not a global gain change


def test_exposure_jump_at_its_frame():
    sim = simulate.Simulation(lighting=[simulate.ExposureJump(time=0.8, gain=1.3)], frames=20, seed=3)
    k = event_frame(sim, "exposure@1.30")
    assert k == 12
    a, b, c = (sim.render(i) for i in (k - 2, k - 1, k))
    assert (a.gain, b.gain, c.gain) == (1.0, 1.0, 1.3)
    m = sim.camera.mirror_region().mask(b.image.shape[:2]) > 0
    mid = m & (b.image.max(-1) < 150) & (b.image.min(-1) > 40)   # away from clipping
    assert np.median(c.image[mid].astype(float) / b.image[mid]) == pytest.approx(1.3, abs=0.04)
    assert np.median(b.image[mid].astype(float) / a.image[mid]) == pytest.approx(1.0, abs=0.02)


def test_flicker_follows_the_listed_gain():
    sim = simulate.Simulation(lighting=[simulate.Flicker(depth=0.3, start=1.0, end=2.0)], frames=40, seed=1)
    assert event_frame(sim, "flicker_start") == 15 and event_frame(sim, "flicker_end") == 30
    frames = [sim.render(i) for i in range(40)]
    g = np.array([f.gain for f in frames])
    assert np.all(g[:15] == 1.0) and np.all(g[30:] == 1.0)
    assert g[15:30].min() < 0.85 and g[15:30].max() <= 1.0
    ref = region_mean(sim, frames[0].image)
    means = np.array([region_mean(sim, f.image) for f in frames]) / ref
    np.testing.assert_allclose(means, g, atol=0.02)


def test_sector_flicker_and_patches(remapper):
    W = remapper.params.width
    bearings = (np.arange(W) + 0.5) * 360 / W - 180
    sim = simulate.Simulation(lighting=[simulate.Flicker(depth=0.5, start=0.0, bearing=45.0, spread=20.0)],
                              frames=12, seed=1)
    means = np.array([[pano(remapper, sim.render(i).image)[:, np.abs(wrap(bearings - b)) < 10].mean()
                       for b in (45.0, -135.0)] for i in range(12)])
    assert (means[:, 0].max() - means[:, 0].min()) / means[:, 0].max() > 0.2
    assert (means[:, 1].max() - means[:, 1].min()) / means[:, 1].max() < 0.02
    assert all(f.gain == 1.0 for f in (sim.render(i) for i in range(3)))
    shadow = simulate.Patch(bearing=100.0, speed=0.0, gain=-0.5, elevation=0.0, size=(10.0, 30.0), start=0.5)
    sim = simulate.Simulation(lighting=[shadow], frames=12, seed=1)
    k = event_frame(sim, "shadow_on@100")
    before, after = pano(remapper, sim.render(k - 1).image), pano(remapper, sim.render(k).image)
    cols = np.abs(wrap(bearings - 100.0)) < 3
    far = np.abs(wrap(bearings + 80.0)) < 3
    assert after[:, cols].mean() / before[:, cols].mean() < 0.65
    assert after[:, far].mean() / before[:, far].mean() == pytest.approx(1.0, abs=0.02)


def test_drift_and_events_listed():
    sim = simulate.scenario("drift", seed=0, frames=30)
    rows = sim.truth_rows()
    g = [r["gain"] for r in rows]
    assert g[0] == 1.0 and g[-1] == pytest.approx(0.6) and all(x >= y for x, y in zip(g, g[1:]))
    assert "drift_start" in rows[0]["events"] and "drift_end" in rows[-1]["events"]
    first, last = sim.render(0).image, sim.render(29).image
    m = sim.camera.mirror_region().mask(first.shape[:2]) > 0
    ratio = last[m].reshape(-1, 3).mean(0) / first[m].reshape(-1, 3).mean(0)
    assert ratio[2] > ratio[0]                              # warmer (B, G, R)


# ----------------------------------------------------------------------------- scenarios and files

def test_scenarios_all_build():
    needed = {"walk", "dimming", "lamp", "flicker", "lamp_flicker", "shadows", "drift", "exposure",
              "two_people", "three_people", "symmetric_object", "empty", "stop_and_go", "far_person", "crowd5",
              "exposure_hunting", "noise_only", "still_lighting"}
    assert needed <= set(simulate.SCENARIOS)
    counts = {}
    for name in simulate.SCENARIOS:
        sim = simulate.scenario(name, frames=30)
        assert len(sim) == 30 and sim.render(29).image.shape == (480, 640, 3)
        counts[name] = len(sim.people)
    assert counts["two_people"] == 2 and counts["three_people"] == 3 and counts["walk"] == 1
    assert counts["stop_and_go"] == counts["far_person"] == 1 and counts["crowd5"] == 5
    assert counts["exposure_hunting"] == counts["noise_only"] == counts["still_lighting"] == 0
    assert all(simulate.scenario(n).frames == 120 for n in ("stop_and_go", "crowd5", "noise_only", "still_lighting"))
    assert simulate.scenario("walk").frames == 120 and simulate.scenario("walk").fps == 15.0
    with pytest.raises(ValueError, match="unknown scenario"):
        simulate.scenario("nope")


def test_empty_and_symmetric_object_have_no_people():
    for name in ("empty", "symmetric_object"):
        sim = simulate.scenario(name, frames=10)
        rows = sim.truth_rows()
        assert all(r["people"] == 0 for r in rows)
        assert all(sim.render(i).empty for i in (0, 9))
    sym = simulate.scenario("symmetric_object", frames=3)
    assert sym.camera.noise > simulate.Camera().noise and len(sym.props) == 1
    # the object is there: the room differs from the plain room at its bearing only
    plain = simulate.Simulation(camera=sym.camera, frames=3, seed=sym.seed)
    fe = sym.camera.front_end()
    d = np.abs(pano(fe.remapper, sym.render(0).image) - pano(fe.remapper, plain.render(0).image)).sum(-1)
    W = fe.panorama.width
    prof = (d > 40).sum(0)
    u = int((sym.props[0].bearing + 180) * W / 360)
    assert prof[u - 5:u + 5].min() > 10 and prof[(u + W // 2) % W] == 0


# ----------------------------------------------------------------------------- the motion study's presets
# (stop and go, a far person, a crowd, exposure hunting, heavy noise, lighting
# events with nobody): the truth rows and the frames against what SCENARIOS
# says of them

def person_path(sim, k=0):
    """person k's (bearing unwrapped, distance) per frame from the truth (None before entering)."""
    out = [(p.bearing, p.distance) if p.present else None for p in (sim.truth(i)[0][k] for i in range(len(sim)))]
    first = next(i for i, x in enumerate(out) if x is not None)
    b = np.degrees(np.unwrap(np.radians([x[0] for x in out[first:]])))
    return first, b, np.array([x[1] for x in out[first:]])


def test_stop_and_go_stands_still_then_walks_on(remapper):
    for frames, stop, go in ((60, 30, 50), (120, 60, 100)):     # standing from 50 % to 83 % of the run
        sim = simulate.scenario("stop_and_go", seed=0, frames=frames)
        rows = sim.truth_rows()
        assert [r["people"] for r in rows] == [0] * 10 + [1] * (frames - 10)
        first, b, d = person_path(sim)
        assert first == 10 and b[0] == pytest.approx(110.0) and d[0] == pytest.approx(2.6)
        step = np.diff(b)                                       # step[i]: frame first + i -> first + i + 1
        assert np.all(step[:stop - first] > 0)                  # walking to 170
        assert np.all(b[stop - first:go - first + 1] == pytest.approx(170.0))   # standing, frames stop..go
        assert np.all(d[stop - first:go - first + 1] == pytest.approx(2.3))
        assert np.all(step[go - first:] > 0)                    # walking on
        # at 230, 2.0 m at the end of the run (one step after the last frame)
        assert b[-1] + step[-1] == pytest.approx(230.0) and 2 * d[-1] - d[-2] == pytest.approx(2.0)
        assert rows[-1]["person0_bearing"] == pytest.approx(wrap(b[-1]))
    # drawn there, and still: the same figure (gait phase) in two standing frames, but not while walking
    bg = empty_like(sim)
    f, g, h = sim.render(62), sim.render(98), sim.render(40)
    for fr in (f, g):
        got, _ = locate(remapper, fr, bg.render(fr.index), fr.people[0])
        assert abs(wrap(got - 170.0)) < 1.5
    person = np.abs(f.image.astype(np.float32) - bg.render(62).image).sum(-1) > 30
    assert np.abs(f.image.astype(np.float32) - g.image)[person].mean() < 4       # sensor noise only
    walking = np.abs(h.image.astype(np.float32) - bg.render(40).image).sum(-1) > 30
    assert np.abs(h.image.astype(np.float32) - sim.render(42).image)[walking].mean() > 10


def test_far_person_is_small_and_far(remapper):
    sim = simulate.scenario("far_person", seed=2, frames=FRAMES)
    first, b, d = person_path(sim)
    rows = sim.truth_rows()
    assert first == 10 and all(r["people"] == 1 for r in rows[10:])
    assert b[0] == pytest.approx(-40.0) and np.all(np.diff(b) > 0) and 2 * b[-1] - b[-2] == pytest.approx(40.0)
    assert np.all(d == pytest.approx(3.3))
    # 0.32 m wide at 3.3 m
    assert all(r["person0_width"] == pytest.approx(2 * math.degrees(math.atan(0.16 / 3.3)), abs=1e-3)
               for r in rows[10:])
    # smaller in the frame than the walker of the presets at the same bearing (1.75 m tall, 0.5 m wide, 2.6 m)
    walk = simulate.scenario("walk", seed=2, frames=FRAMES)
    far_bg, walk_bg = empty_like(sim), empty_like(walk)
    f, w = sim.render(10), walk.render(10)
    got, width = locate(remapper, f, far_bg.render(10), f.people[0])
    assert abs(wrap(got + 40.0)) < 1.5 and width < 0.6 * locate(remapper, w, walk_bg.render(10), w.people[0])[1]
    area = lambda fr, e: int((np.abs(pano(remapper, fr.image) - pano(remapper, e.image)).sum(-1) > 30).sum())
    assert area(f, far_bg.render(10)) < 0.4 * area(w, walk_bg.render(10))


def test_crowd5_five_walkers():
    sim = simulate.scenario("crowd5", seed=0, frames=FRAMES)
    assert len(sim.people) == 5
    rows = sim.truth_rows()
    n = [r["people"] for r in rows]
    assert n[:10] == [0] * 10 and max(n) == 5 and min(n[10:]) < 5     # all five, at times some hidden
    spec = [(120.0, 40.0, 2.0), (20.0, -30.0, 3.0), (-60.0, 25.0, 2.4), (-150.0, -15.0, 3.2), (70.0, 30.0, 1.6)]
    for run in (sim, simulate.scenario("crowd5", seed=0, frames=60, fps=30.0)):   # speeds in degrees per second
        for k, (b0, speed, dist) in enumerate(spec):
            first, b, d = person_path(run, k)
            assert first == 10 and b[0] == pytest.approx(b0) and np.all(d == pytest.approx(dist))
            np.testing.assert_allclose(np.diff(b) * run.fps, speed, atol=1e-2)
    # hidden people: behind a nearer one (the truth's occlusion), visible again later
    hidden = [(i, p) for i in range(FRAMES) for p in sim.truth(i)[0] if p.present and not p.visible]
    assert hidden and all(p.occlusion >= 0.5 for _, p in hidden)


def test_exposure_hunting_alternates_the_gain():
    sim = simulate.scenario("exposure_hunting", seed=1, frames=FRAMES)
    assert sim.people == []
    rows = sim.truth_rows()
    assert all(r["people"] == 0 for r in rows)
    # x1.35 and x1/1.35 alternately every 6 frames from frame 10
    want = [1.0] * 10 + [1.35 if ((i - 10) // 6) % 2 == 0 else 1.0 for i in range(10, FRAMES)]
    assert [r["gain"] for r in rows] == pytest.approx(want)
    events = {r["frame"]: r["events"] for r in rows if r["events"]}
    assert list(events) == list(range(10, FRAMES, 6))
    assert list(events.values()) == ["exposure@1.35", "exposure@0.74"] * 4 + ["exposure@1.35"]
    # the frames follow the gain
    ref = sim.render(9)
    m = sim.camera.mirror_region().mask(ref.image.shape[:2]) > 0
    mid = m & (ref.image.max(-1) < 150) & (ref.image.min(-1) > 40)
    for i in (10, 15, 16, 21, 22):
        f = sim.render(i)
        assert np.median(f.image[mid].astype(float) / ref.image[mid]) == pytest.approx(f.gain, abs=0.04), i
    # every 6 frames at another frame rate too: the times scale with fps
    fast = simulate.scenario("exposure_hunting", seed=1, frames=40, fps=30.0)
    got = [(r["frame"], r["time"]) for r in fast.truth_rows() if r["events"]]
    assert got == [(k, pytest.approx(k / 30.0)) for k in (10, 16, 22, 28, 34)]


def test_noise_only_is_the_empty_room_with_heavy_noise():
    for name in ("noise_only", "real_noise_only"):
        sim = simulate.scenario(name, seed=1, frames=10)
        rows = sim.truth_rows()
        assert sim.people == [] and all(r["people"] == 0 and r["gain"] == 1.0 and not r["events"] for r in rows)
        empty = simulate.scenario(name.replace("noise_only", "empty"), seed=1, frames=10)
        clean = simulate.Simulation(camera=replace(sim.camera, noise=0.0), frames=10, seed=1)
        for i in (3, 4):
            c = clean.render(i).image.astype(np.float32)
            mid = (sim.camera.mirror_region().mask(c.shape[:2]) > 0)[..., None] & (c > 50) & (c < 200)
            noisy = sim.render(i).image - c
            assert noisy[mid].std() == pytest.approx(12.0, rel=0.03) and abs(noisy[mid].mean()) < 0.1
            assert (empty.render(i).image - c)[mid].std() == pytest.approx(2.0, rel=0.05)


@pytest.mark.parametrize("name", ["still_lighting", "real_still_lighting"])
def test_still_lighting_has_its_events_and_nobody(name):
    sim = simulate.scenario(name, seed=3)                      # the default 120 frames at 15 fps
    rows = sim.truth_rows()
    assert len(rows) == 120 and sim.people == [] and all(r["people"] == 0 for r in rows)
    # dimming at 15 % (frame 18) over 1 s (15 frames), lamp at 35 %, sector flicker 50 % to 75 %, exposure at 85 %
    events = {r["frame"]: r["events"] for r in rows if r["events"]}
    assert events == {18: "dim_start@0.60", 33: "dim_end@0.60", 42: "lamp_on@-90", 60: "flicker_start@60",
                      90: "flicker_end@60", 102: "exposure@1.40"}
    g = np.array([r["gain"] for r in rows])
    assert np.all(g[:18] == 1.0) and np.all(np.diff(g[18:34]) < 0) and np.all(g[33:102] == pytest.approx(0.6))
    assert np.all(g[102:] == pytest.approx(0.84))              # a sector flicker is not a global gain
    frames = {i: sim.render(i) for i in (17, 34, 41, 42, 62, 63, 64, 65, 101, 102)}
    assert all(f.events == (events[i].split(";") if i in events else []) for i, f in frames.items())
    # the frames: dimmed, a lamp in its sector, flicker in its sector, the exposure jump on everything
    ref = frames[17].image
    mid = (sim.camera.mirror_region().mask(ref.shape[:2]) > 0) & (ref.max(-1) < 150) & (ref.min(-1) > 40)
    ratio = lambda a, b: float(np.median(frames[a].image[mid].astype(float) / frames[b].image[mid]))
    assert ratio(34, 17) == pytest.approx(0.6, abs=0.03) and ratio(102, 101) == pytest.approx(1.4, abs=0.04)
    remapper = sim.camera.front_end().remapper
    W = remapper.params.width
    bearings = (np.arange(W) + 0.5) * 360 / W - 180
    sector = lambda i, b: float(pano(remapper, frames[i].image)[:, np.abs(wrap(bearings - b)) < 20].mean())
    assert sector(42, -90) / sector(41, -90) > 1.3 and sector(42, 150) / sector(41, 150) == pytest.approx(1, abs=0.02)
    flick = [sector(i, 60) for i in (62, 63, 64, 65)]
    calm = [sector(i, -150) for i in (62, 63, 64, 65)]
    assert (max(flick) - min(flick)) / max(flick) > 0.15 and (max(calm) - min(calm)) / max(calm) < 0.02


def test_truth_csv_round_trip(tmp_path):
    sim = simulate.scenario("two_people", seed=1, frames=FRAMES)
    path = sim.write_truth(tmp_path / "truth.csv")
    header = path.read_text().splitlines()[0].split(",")
    assert header == ["frame", "time", "people", "person0_bearing", "person0_width", "person0_distance",
                      "person1_bearing", "person1_width", "person1_distance", "gain", "events"]
    back = simulate.read_truth(path)
    rows = sim.truth_rows()
    assert back == rows
    for i in (0, 20, 45):
        f = sim.render(i)
        r = back[i]
        assert r["frame"] == i and r["time"] == pytest.approx(f.time) and r["gain"] == f.gain
        assert r["people"] == sum(p.visible for p in f.people)
        for p in f.people:
            assert r[f"person{p.id}_bearing"] == (p.bearing if p.visible else None)
            assert r[f"person{p.id}_width"] == (p.width if p.visible else None)
    lamp = simulate.scenario("lamp", frames=FRAMES)
    back = simulate.read_truth(lamp.write_truth(tmp_path / "lamp.csv"))
    assert [r["events"] for r in back if r["events"]] == ["lamp_on@-90"]


def test_write_video_and_frames(tmp_path):
    sim = simulate.scenario("walk", seed=0, frames=5)
    for name in ("clip.avi", "clip.mp4"):
        calls: list = []
        path = sim.write_video(tmp_path / name, progress=lambda done, total: calls.append((done, total)))
        assert calls == [(k, 5) for k in range(1, 6)]                 # after every frame
        cap = cv2.VideoCapture(str(path))
        n = 0
        while True:
            ok, img = cap.read()
            if not ok:
                break
            assert img.shape == (480, 640, 3)
            n += 1
        cap.release()
        assert n == 5, name
        assert len(simulate.read_truth(path.with_suffix(".csv"))) == 5
    calls = []
    folder = sim.write_frames(tmp_path / "frames", progress=lambda done, total: calls.append((done, total)))
    assert calls == [(k, 5) for k in range(1, 6)]
    files = sorted(p.name for p in folder.iterdir())
    assert files == [f"frame_{i:05d}.png" for i in range(5)] + ["truth.csv"]
    img = cv2.imread(str(folder / "frame_00003.png"))
    assert img.tobytes() == sim.render(3).image.tobytes()          # lossless
    with pytest.raises(ValueError):
        sim.write_video(tmp_path / "clip.gif")
    with pytest.raises(OSError):
        sim.write_video(tmp_path / "missing" / "clip.avi")


def test_write_progress_is_a_callback_or_none(tmp_path, capsys):
    sim = simulate.scenario("walk", seed=0, frames=2)
    for progress in (None, False, True):            # bools: the former tqdm switch, no output either way
        sim.write_frames(tmp_path / f"f{progress}", progress=progress)
    sim.write_video(tmp_path / "clip.avi", progress=True)
    assert capsys.readouterr() == ("", "")         # the library prints nothing
    with pytest.raises(TypeError, match="progress"):
        sim.write_frames(tmp_path / "bad", progress=1)


# ----------------------------------------------------------------------------- a real still as the background

REAL_NEEDED = {"real_walk", "real_dimming", "real_lamp", "real_flicker", "real_exposure", "real_two_people",
               "real_empty", "real_stop_and_go", "real_still_lighting"}


@pytest.fixture(scope="module")
def still_cam():
    return simulate.StillCamera.sample()


@pytest.fixture(scope="module")
def polar(still_cam):
    return still_cam.front_end().remapper


def test_still_camera_is_the_polar_front_end(still_cam):
    from dpsym.frontend import polar_front_end
    from dpsym.data import sample_path
    img = cv2.imread(sample_path(), cv2.IMREAD_COLOR)
    assert still_cam.background.tobytes() == img.tobytes() and still_cam.image_size == (640, 480)
    fe, ref = still_cam.front_end(), polar_front_end(img)
    assert isinstance(fe, dpsym.OmniFrontEnd) and isinstance(fe.model, dpsym.PolarUnwrap)
    assert fe.model.centre == pytest.approx(ref.model.centre)
    assert fe.model.inner_radius == pytest.approx(ref.model.inner_radius)
    assert fe.model.outer_radius == pytest.approx(ref.model.outer_radius)
    assert (fe.panorama.width, fe.panorama.height) == (ref.panorama.width, ref.panorama.height) == (720, 165)
    assert fe.panorama.flip == ref.panorama.flip and fe.panorama.azimuth_offset == ref.panorama.azimuth_offset
    np.testing.assert_array_equal(fe(img), ref(img))
    # the region and the rim: the sample's documented estimate
    r = still_cam.mirror_region()
    assert r.centre == pytest.approx((314.6, 217.7), abs=0.1) and still_cam.rim.outer_radius == pytest.approx(264.5, abs=0.1)
    assert r.inner_radius == pytest.approx(0.2 * still_cam.rim.outer_radius) and r.outer_radius == pytest.approx(r.centre[1])
    # polar_front_end of a simulated frame (people, lighting, noise) finds the same annulus
    sim = simulate.scenario("real_two_people", frames=FRAMES)
    for i in (0, 30, 59):
        got = polar_front_end(sim.render(i).image).model
        assert np.hypot(*np.subtract(got.centre, fe.model.centre)) < 0.5
        assert abs(got.outer_radius - fe.model.outer_radius) < 0.5
    # other ways to make one; no mirror model
    assert simulate.Camera.from_still(sample_path())._key() == still_cam._key()
    grey = simulate.Camera.from_still(cv2.cvtColor(img, cv2.COLOR_BGR2GRAY))
    assert grey.background.shape == (480, 640, 3)
    with pytest.raises(TypeError, match="no mirror model"):
        still_cam.model()
    with pytest.raises(TypeError):
        simulate.Camera.from_still(img.astype(np.float32))
    with pytest.raises(ValueError):
        simulate.StillCamera()
    with pytest.raises(ValueError, match="StillCamera"):
        simulate.scenario("real_walk", camera=simulate.Camera())


def test_still_geometry_matches_the_panorama(still_cam, polar):
    """A raw point of panorama column u, row y looks along bearing
    (u + 0.5) * 360 / W - 180 and the row's elevation; to_image inverts it."""
    W, H = polar.params.width, polar.params.height
    rng = np.random.default_rng(0)
    u = rng.integers(0, W, 200)
    y = rng.integers(0, H, 200)
    pts = np.array([polar.to_image((float(a), float(b))) for a, b in zip(u, y)])
    bearing, elevation = still_cam.directions(pts)
    np.testing.assert_allclose(wrap(bearing - ((u + 0.5) * 360 / W - 180)), 0, atol=1e-6)
    np.testing.assert_allclose(elevation, still_cam.row_elevations()[y], atol=1e-6)
    np.testing.assert_allclose(still_cam.to_image(bearing, elevation), pts, atol=1e-6)
    e = still_cam.row_elevations()
    assert e[0] == pytest.approx(25 - 65 / H / 2) and e[-1] == pytest.approx(-40 + 65 / H / 2)
    assert still_cam.elevation_at(still_cam.mirror_region().inner_radius) == pytest.approx(-40)
    assert still_cam.radius_at(25.0) == pytest.approx(still_cam.mirror_region().outer_radius)


@pytest.mark.parametrize("name", ["real_walk", "real_two_people", "real_three_people", "real_stop_and_go",
                                  "real_far_person", "real_crowd5"])
def test_real_people_where_the_truth_says(name, polar):
    sim = simulate.scenario(name, seed=2, frames=FRAMES)
    cam = sim.camera
    assert isinstance(cam, simulate.StillCamera)
    bg = empty_like(sim)
    rows_e = cam.row_elevations()
    checked = 0
    for i in range(0, FRAMES, 4):
        f, e = sim.render(i), bg.render(i)
        for p in f.people:
            if not p.visible or p.occlusion > 0:
                continue
            others = [q for q in f.people if q.id != p.id and q.present]
            if any(abs(wrap(q.bearing - p.bearing)) < (q.width + p.width) / 2 + 4 for q in others):
                continue
            b, width = locate(polar, f, e, p)
            assert abs(wrap(b - p.bearing)) < 1.5, (name, i, p, b)
            assert abs(width - p.width) < 0.35 * p.width + 2, (name, i, p, width)
            # and at the elevations of its feet and head
            W = polar.params.width
            bearings = (np.arange(W) + 0.5) * 360 / W - 180
            cols = np.abs(wrap(bearings - p.bearing)) < 0.4 * p.width
            d = np.abs(pano(polar, f.image) - pano(polar, e.image)).sum(-1)[:, cols]
            hit = rows_e[(d > 30).any(1)]
            feet = math.degrees(math.atan2(-cam.height, p.distance))
            head = math.degrees(math.atan2(sim.people[p.id].height - cam.height, p.distance))
            assert hit.min() > feet - 2 and hit.max() < min(head, cam.max_elevation) + 2, (name, i, p)
            assert hit.min() < feet + 4 and hit.max() > min(head, cam.max_elevation) - 6, (name, i, p)
            checked += 1
    assert checked >= 10


def test_real_walk_crosses_the_seam(polar):
    sim = simulate.scenario("real_walk", seed=0, frames=FRAMES)
    bg = empty_like(sim)
    b = np.array([r["person0_bearing"] if r["person0_bearing"] is not None else np.nan for r in sim.truth_rows()])
    jumps = np.nonzero(np.abs(np.diff(b)) > 180)[0]
    assert len(jumps) == 1
    for i in (jumps[0], jumps[0] + 1):
        f = sim.render(int(i))
        got, _ = locate(polar, f, bg.render(int(i)), f.people[0])
        assert abs(wrap(got - f.people[0].bearing)) < 1.5


def test_real_still_stays_static(still_cam):
    sim = simulate.scenario("real_empty", seed=1, frames=FRAMES)
    assert all(r["people"] == 0 for r in sim.truth_rows()) and not sim.people
    assert all(sim.render(i).empty for i in (0, FRAMES - 1))
    bgr = still_cam.background.astype(int)
    for i in (0, 1, FRAMES - 1):                            # only sensor noise on the still
        d = sim.render(i).image.astype(int) - bgr
        assert abs(d.mean()) < 0.3 and 1.5 < d.std() < 2.5
    quiet = simulate.Simulation(camera=replace_noise(still_cam, 0.0), frames=3)
    assert quiet.render(2).image.tobytes() == still_cam.background.tobytes()
    # a person changes the still only where it stands, inside the mirror
    walk = simulate.Simulation(camera=replace_noise(still_cam, 0.0), frames=3,
                               people=[simulate.Person.standing(45.0, 2.5)])
    f = walk.render(1)
    diff = np.abs(f.image.astype(int) - bgr).max(-1) > 0
    ys, xs = np.nonzero(diff)
    bearing, elevation = still_cam.directions(np.stack([xs, ys], -1).astype(float))
    assert diff.sum() > 1000
    assert np.abs(wrap(bearing - 45.0)).max() < f.people[0].width / 2 + 1
    rho = np.hypot(xs - still_cam.mirror_region().centre[0], ys - still_cam.mirror_region().centre[1])
    assert rho.min() >= still_cam.mirror_region().inner_radius - 1 and rho.max() <= still_cam.rim.outer_radius


def replace_noise(cam, noise):
    import dataclasses
    return dataclasses.replace(cam, noise=noise)


def test_real_deterministic():
    a = simulate.scenario("real_two_people", seed=5, frames=30)
    b = simulate.scenario("real_two_people", seed=5, frames=30)
    fa = [a.render(i).image for i in (0, 15, 29)]
    fb = [b.render(i).image for i in (29, 15, 0)][::-1]
    for x, y in zip(fa, fb):
        assert x.tobytes() == y.tobytes()
    assert a.render(15).image.tobytes() == fa[1].tobytes()
    assert a.truth_rows() == b.truth_rows()
    assert simulate.scenario("real_two_people", seed=6, frames=30).render(15).image.tobytes() != fa[1].tobytes()
    # the same seed: the same noise on the same still, with or without people or lighting
    assert a.render(0).image.tobytes() == simulate.scenario("real_empty", seed=5, frames=30).render(0).image.tobytes()


@pytest.mark.parametrize("name,prefix,ratio", [("real_dimming", "dim_start", None), ("real_exposure", "exposure", 1.5),
                                               ("real_flicker", "flicker_start", None)])
def test_real_global_lighting_follows_the_gain(name, prefix, ratio):
    sim = simulate.scenario(name, seed=3, frames=FRAMES)
    bg = empty_like(sim)                                    # the still alone, lit the same way
    k = event_frame(sim, prefix)
    frames = [bg.render(i) for i in range(FRAMES)]
    gains = np.array([f.gain for f in frames])
    assert np.all(gains[:k] == 1.0) and np.abs(gains[k:] - 1.0).max() > 0.2
    if ratio is not None:
        assert gains[k] == pytest.approx(ratio)
    still = sim.camera.background.astype(np.float64)
    mid = (still.max(-1) < 150) & (still.min(-1) > 40)    # away from clipping and the noise floor
    for f in frames[k - 2:]:
        assert np.median(f.image[mid] / still[mid]) == pytest.approx(f.gain, abs=0.03), (name, f.index)
    # the people are lit the same way: they stay where the truth says
    f = sim.render(k + 3)
    p = f.people[0]
    assert p.visible
    b, _ = locate(sim.camera.front_end().remapper, f, frames[k + 3], p)
    assert abs(wrap(b - p.bearing)) < 1.5


def test_real_lamp_brightens_its_sector_only(polar):
    sim = simulate.scenario("real_lamp", seed=4, frames=FRAMES)
    lamp = sim.lighting[0]
    k = event_frame(sim, f"lamp_on@{lamp.bearing:g}")
    bg = empty_like(sim)
    W = polar.params.width
    bearings = (np.arange(W) + 0.5) * 360 / W - 180

    def sector(img, b, half=20):
        return float(pano(polar, img)[:, np.abs(wrap(bearings - b)) < half].mean())

    pre, prev, on = bg.render(k - 2).image, bg.render(k - 1).image, bg.render(k).image
    assert sector(on, lamp.bearing) / sector(prev, lamp.bearing) > 1.3
    assert sector(on, lamp.bearing + 180) / sector(prev, lamp.bearing + 180) == pytest.approx(1.0, abs=0.03)
    assert sector(prev, lamp.bearing) / sector(pre, lamp.bearing) == pytest.approx(1.0, abs=0.02)
    assert sim.render(k).gain == 1.0


def test_real_scenarios_build(still_cam):
    names = [n for n in simulate.SCENARIOS if n.startswith("real_")]
    assert REAL_NEEDED <= set(names)
    for name in names:
        sim = simulate.scenario(name, frames=20)
        assert isinstance(sim.camera, simulate.StillCamera) and sim.name == name
        assert sim.camera._key()[1:] == still_cam._key()[1:] or name == "real_symmetric_object"
        fe = sim.camera.front_end()
        assert isinstance(fe.model, dpsym.PolarUnwrap)
        f = sim.render(19)
        assert f.image.shape == (480, 640, 3) and fe(f.image).shape == (165, 720)
        base = simulate.scenario(name[len("real_"):], frames=20)
        assert sim.truth_rows() == base.truth_rows()        # the same people and lighting events
    sym = simulate.scenario("real_symmetric_object", frames=3)
    assert sym.camera.noise == 6.0 and sym.render(0).empty
    plain = simulate.Simulation(camera=sym.camera, frames=3, seed=sym.seed)
    fe = sym.camera.front_end()
    d = np.abs(pano(fe.remapper, sym.render(0).image) - pano(fe.remapper, plain.render(0).image)).sum(-1)
    W = fe.panorama.width
    prof = (d > 40).sum(0)
    u = int((sym.props[0].bearing + 180) * W / 360)
    assert prof[u - 3:u + 3].min() > 10 and prof[(u + W // 2) % W] == 0
