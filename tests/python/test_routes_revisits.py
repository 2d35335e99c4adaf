"""The harder revisits of dpsym.simulate.routes (issue 23, simulated routes):
``night`` (lamps only, amplified noise), ``trees`` (moving foliage shadows),
``offpath`` (the camera 0.2 to 0.5 m off the mapped place), the look-alike
corridors route; and ``dpsym map evaluate --heldout-seed / --route`` with the
held-out targets. Brightness, motion, noise and look-alike measures are taken
here from the rendered panoramas (no equalisation), not read from the code."""

import csv
import subprocess
import sys
from dataclasses import replace

import cv2
import numpy as np
import pytest

import dpsym
from dpsym.simulate import Simulation, routes
from dpsym.simulate.lighting import Lamp

NEW = ("night", "trees", "offpath")


@pytest.fixture(scope="module")
def route():
    return routes.Route.generate(places=24, seed=0)


@pytest.fixture(scope="module")
def plain(route):
    """A front end without equalisation or median: the panorama's grey levels follow the light."""
    return route.camera.front_end(720, 128, preprocess=dpsym.PreprocessParams(equalize=False, median=False))


def grey(fe, frame):
    return fe(frame).astype(np.float64)


def test_new_conditions_are_listed_and_documented():
    doc = open("docs/simulator.md").read() + open("docs/localisation.md").read()
    for c in NEW:
        assert c in routes.CONDITIONS and routes.CONDITIONS[c]
        assert f"`{c}`" in doc, c
    assert set(routes.ROUTES) == {"rooms", "corridors"} and "`corridors`" in doc
    # the old conditions keep their place (their sensor noise frame depends on it)
    assert list(routes.CONDITIONS)[:8] == ["same", "dimmed", "lamps", "drift", "exposure", "shadows", "people", "all"]


@pytest.mark.parametrize("condition", NEW)
def test_new_conditions_render_deterministically_per_seed(condition):
    a = routes.Route.generate(places=6, seed=2).place_visits(4, [(condition, 3), (condition, 4)])
    b = routes.Route.generate(places=6, seed=2).place_visits(4, [(condition, 3)])
    assert a[0][0] == b[0][0] and np.array_equal(a[0][1], b[0][1])
    assert a[0][0] != a[1][0] and not np.array_equal(a[0][1], a[1][1])  # another run seed: another revisit


@pytest.mark.parametrize("index", [3, 15])
def test_night_is_dark_outside_the_lamps_and_noisier(route, plain, index):
    (vm, fm), = route.place_visits(index, [("map", 0)])
    v, lighting, people = route.visits("night", 2)[index]
    assert not people
    fn = route.render(v, 1, people, lighting)
    W = 720
    m = np.roll(grey(plain, fm).mean(0), int(round(-v.heading * W / 360)))  # the map seen at the night's heading
    ratio = grey(plain, fn).mean(0) / np.maximum(m, 1.0)
    bearing = (np.arange(W) + 0.5) * 360 / W - 180
    lamps = [L.bearing - v.heading for L in lighting if isinstance(L, Lamp)]   # world bearing b is at b - h
    assert 1 <= len(lamps) <= 2
    away = np.min([np.abs((bearing - b + 180) % 360 - 180) for b in lamps], axis=0)
    assert (away > 80).sum() > 100
    assert ratio[away > 80].max() < 0.3            # dark away from the lamps
    assert ratio[away < 10].mean() > 0.8           # lit near them
    # the sensor noise: two frames of the same visit differ by noise alone (no people, constant light)
    def noise(visit, lighting):
        a = route.render(visit, 1, (), lighting).astype(float)
        b = route.render(visit, 2, (), lighting).astype(float)
        ok = (np.minimum(a, b) > 15) & (np.maximum(a, b) < 240)
        return float(np.std((a - b)[ok]))
    same = routes.Visit(v.place, v.heading, "same")
    assert noise(v, lighting) > 1.7 * noise(same, [])


@pytest.mark.parametrize("index", [3, 15, 20])
def test_trees_are_several_shadows_that_move(route, plain, index):
    v, lighting, people = route.visits("trees", 7)[index]
    a = grey(plain, route.render(v, 0, people, lighting))
    b = grey(plain, route.render(v, 63, people, lighting))
    same = routes.Visit(v.place, v.heading, "same")
    s0, s63 = grey(plain, route.render(same, 0)), grey(plain, route.render(same, 63))
    # the light moves between the frames of the visit: far more than the sensor noise does
    assert np.abs(a - b).mean() > 3 * np.abs(s0 - s63).mean()
    # several separate shadows, not one patch: blobs where the light is below 0.8 of the constant light's
    ratio = cv2.GaussianBlur(a, (0, 0), 2) / np.maximum(cv2.GaussianBlur(s0, (0, 0), 2), 1.0)
    n, lab = cv2.connectedComponents((ratio < 0.8).astype(np.uint8))
    sizes = np.bincount(lab.ravel())[1:]
    assert (sizes >= 50).sum() >= 3, sorted(sizes)


def test_offpath_is_displaced_and_the_truth_stays(route, tmp_path):
    visits = [v for v, _, _ in route.visits("offpath", 5)]
    d = np.array([np.hypot(*v.offset) for v in visits])
    assert d.min() >= 0.2 and d.max() <= 0.5
    angles = np.degrees(np.arctan2([v.offset[1] for v in visits], [v.offset[0] for v in visits]))
    assert len({int((a + 180) // 90) for a in angles}) >= 3          # random directions, not one
    for v, p in zip(visits, route.places):
        assert v.place == p and (v.x, v.y) == (p.x + v.offset[0], p.y + v.offset[1])
    assert all(v.offset == (0.0, 0.0) for v, _, _ in route.visits("same", 5))
    # the frame is the place's room seen from the displaced camera, under the mapping light
    v = visits[3]
    p = v.place
    moved = replace(p.room, offset=(p.room.offset[0] + v.offset[0], p.room.offset[1] + v.offset[1]))
    cam = replace(route.camera, azimuth_offset=v.heading)
    want = Simulation(camera=cam, frames=64, fps=15.0, seed=p.seed, room=moved).render(
        routes._noise_frame("offpath", 5)).image
    got = route.place_visits(3, [("offpath", 5)])[0][1]
    assert np.array_equal(got, want)
    at_place = Simulation(camera=cam, frames=64, fps=15.0, seed=p.seed, room=p.room).render(
        routes._noise_frame("offpath", 5)).image
    assert np.abs(got.astype(int) - at_place.astype(int)).mean() > 2.0
    # the run's truth is the mapped place
    path = route.write_run("offpath", tmp_path / "off", seed=5)
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    assert [(float(r["x"]), float(r["y"])) for r in rows] == [(p.x, p.y) for p in route.places]


def _best_other_area(r):
    """Per corridor place of the route's mapping run, the largest normalised circular correlation of its
    grey column means with those of any place of another area."""
    fe = r.camera.front_end(360, 64)
    g = []
    for _, frame in r.run("map"):
        x = fe(frame).astype(np.float64).mean(0)
        x -= x.mean()
        g.append(x / np.linalg.norm(x))
    g = np.array(g)
    out = []
    for i, p in enumerate(r.places):
        if p.area.startswith("corridor"):
            others = [j for j, q in enumerate(r.places) if q.area != p.area]
            c = [max(float(np.dot(g[i], np.roll(g[j], s))) for s in range(g.shape[1])) for j in others]
            out.append(max(c))
    return np.array(out)


def test_corridor_route_looks_alike():
    default = routes.Route.generate(places=70, seed=0)
    alike = routes.Route.generate(places=70, seed=0, corridors=True)
    # the rooms are the default route's; the corridors are copies of one design with pictures of their own
    rooms_of = lambda r: [(p.label, p.room, p.seed, p.y) for p in r.places if p.area.startswith("room")]
    n = min(len(rooms_of(alike)), len(rooms_of(default)))
    assert n > 30 and rooms_of(alike)[:n] == rooms_of(default)[:n]
    corridors = sorted({p.area for p in alike.places if p.area.startswith("corridor")})
    assert len(corridors) >= 3
    rooms = {(p.room.depth, p.room.width, p.seed) for p in alike.places if p.area.startswith("corridor")}
    assert len(rooms) == 1
    a, b = default.places, alike.places
    c1 = [i for i, p in enumerate(b) if p.area == corridors[0]][0]
    c2 = [i for i, p in enumerate(b) if p.area == corridors[1]][0]
    f1, f2 = alike.place_visits(c1, [("map", 0)])[0][1], alike.place_visits(c2, [("map", 0)])[0][1]
    assert not np.array_equal(f1, f2)                                    # told apart by their pictures
    d, s = _best_other_area(default), _best_other_area(alike)
    assert np.median(s) > 0.9 and np.median(s) > np.median(d) + 0.2, (np.median(d), np.median(s))
    with pytest.raises(ValueError, match="places must be"):
        routes.Route.generate(places=0, corridors=True)


# --------------------------------------------------------------- the evaluation and its command line

def run(*args):
    return subprocess.run([sys.executable, "-m", "dpsym", *map(str, args)], capture_output=True, text=True,
                          timeout=900)


def test_cli_heldout_seed_and_route(tmp_path):
    out = tmp_path / "loc.md"
    p = run("map", "evaluate", "--places", 3, "--seed", 5, "--heldout-seed", 6, "--conditions", "dimmed,night",
            "--route", "corridors", "-j", 1, "--timing-places", 20, "-o", out, "-q")
    assert p.returncode == 0, p.stderr
    text = out.read_text()
    for part in ("## Tuning seed 5", "## Held-out seed 6", "## Targets (tuning seed 5)",
                 "## Targets at the held-out seed 6", "route `corridors`"):
        assert part in text, part
    assert text.count("| night |") == 8 and text.count("| dimmed |") == 8       # four tables at each seed
    held = text[text.index("## Targets at the held-out seed 6"):]
    assert "| night" in held and "| dimmed" in held


@pytest.mark.parametrize("args, message", [
    (["--seed", "2", "--heldout-seed", "2"], "--heldout-seed 2 is the tuning seed"),
    (["--heldout-seed", "0"], "--heldout-seed 0 is the tuning seed"),           # the default seed is 0
    (["--route", "maze"], "invalid choice: 'maze'"),
    (["--map", "m.yml", "--heldout-seed", "1"], "--heldout-seed go"),
    (["--map", "m.yml", "--route", "rooms"], "--route go"),
])
def test_cli_usage_errors(args, message):
    p = run("map", "evaluate", *args)
    assert p.returncode == 2 and message in p.stderr, p.stderr


def _fake(seed, values):
    """An evaluation's results with recall@1 ``values[name][condition]`` (1 where not given)."""
    from dpsym.evaluate import localisation as L
    conds = ["same", "lamps", "night", "offpath"]
    names = [n for n, _ in L.EVAL_DESCRIPTORS] + [L.PERFECT_MEMORY] + [L.sequence_name(d, m)
                                                                        for d, m in L.SEQUENCE_RUNS]
    M = {}
    for c in conds:
        for n in names:
            r = values.get(n, {}).get(c, 1.0)
            M[(c, n)] = {"recall1": r, "recall5": 1.0, "heading_median": 0.1, "heading_p90": 0.2, "ms": 1.0}
    return {"places": 40, "areas": 4, "seed": seed, "route": "rooms", "conditions": conds, "render_s": 4.0,
            "render_s_per_place": 0.1, "jobs": 1, "width": 720, "metrics": M}


def test_heldout_targets_report_misses_as_misses():
    from dpsym.evaluate import localisation as L
    seqA, seqV, seqC = (L.sequence_name(d, m) for d, m in
                        (("axes, 4 bands", "seqslam"), ("axes, 4 bands", "viterbi"), ("column means, 4 bands", "seqslam")))
    ours = [n for n, kw in L.EVAL_DESCRIPTORS if kw["descriptor"] in ("axes", "symmetry", "multi")]
    ours_seq = [L.sequence_name(d, m) for d, m in L.SEQUENCE_RUNS if d in ours]
    assert {seqA, seqV} <= set(ours_seq) and seqC in [L.sequence_name(d, m) for d, m in L.SEQUENCE_RUNS]
    # tuning: Viterbi best with sequence matching (the other sequence runs drop under night), axes 4 bands best
    # one frame (the other dpsym descriptors at 50 % under night)
    low = {n: {"night": 0.5} for n in ours}
    low.update({n: {"night": 0.9} for n in ours_seq if n != seqV})
    tuning = _fake(0, {**low, "axes, 4 bands": {"night": 0.95}})
    assert L.best_configuration(tuning, True) == seqV
    assert L.best_configuration(tuning, False) == "axes, 4 bands"
    # held out: column means of one band worst under night, then lamps (the strongest changes);
    # Viterbi 98 % under night (a miss of 99 %), 100 % under lamps but the perfect memory 95 % there (+5: a miss);
    # under night the best peer is column means + SeqSLAM at 80 % (+18: met);
    # axes, 4 bands behind Fourier, 4 bands under night (70 vs 75 %), tied at 100 % elsewhere
    held = _fake(1, {"column means": {"night": 0.1, "lamps": 0.3}, "column means, 4 bands": {"night": 0.5, "lamps": 0.9},
                     "Fourier": {"night": 0.4, "lamps": 0.9}, "Fourier, 4 bands": {"night": 0.75, "lamps": 0.9},
                     L.PERFECT_MEMORY: {"night": 0.6, "lamps": 0.95}, seqC: {"night": 0.8, "lamps": 0.9},
                     seqV: {"night": 0.98}, "axes, 4 bands": {"night": 0.7}, seqA: {"night": 0.99, "lamps": 0.99},
                     # the 16-band peers below the others
                     "column means, 16 bands": {"night": 0.5, "lamps": 0.9},
                     L.sequence_name("column means, 16 bands", "seqslam"): {"night": 0.7, "lamps": 0.9}})
    text = "\n".join(L._heldout_targets(tuning, held))
    assert f"with sequence matching **{seqV}**, without **axes, 4 bands**" in text
    assert "night, lamps (marked *; the 10 points are required there only" in text
    assert f"- {seqV}: recall@1 >= 99 % under every condition: not met (night 98%)." in text
    assert (f"- {seqV}: at least 10 points above the best peer under the strongest lighting changes (night, lamps): "
            f"not met (lamps 100% vs {L.PERFECT_MEMORY} 95%).") in text
    assert ("- axes, 4 bands (no sequence matching) ahead of every peer under every condition: not met "
            "(night 70% vs Fourier, 4 bands 75%).") in text
    row = [r for r in text.splitlines() if r.startswith("| night *")][0].split(" | ")
    assert row[1:7] == ["98%", "**no**", seqC, "80%", "+18", "yes"]
    assert "Chosen at this seed instead, the best would be" in text      # SeqSLAM is better at seed 1
    timing = {(n, 100): {"ms": 1.0, "p90": 1.0, "found": 1.0} for n, _ in L.EVAL_DESCRIPTORS}
    full = L.report(tuning, timing, 1.0, "here", held)
    assert "## Tuning seed 0" in full and "## Held-out seed 1" in full and "### Recall@1" in full
