"""dpsym.BearingTracker and TrackerParams (docs/tracking.md): the Kalman
steps against a plain numpy filter written from the equations, the wrap at
the seam, gating, birth and death, two crossing targets, the input forms, bad
input and parameter files."""

import math
import pickle

import numpy as np
import pytest

import dpsym
from probes import probes_raise, run_in_threads


# --------------------------------------------------------------- reference

def ref_wrap(a):
    """[-180, 180), written independently of the library (floor, not fmod)."""
    return a - 360.0 * math.floor((a + 180.0) / 360.0)


class RefKalman:
    """The textbook Kalman filter on [bearing, velocity] in numpy."""

    def __init__(self, z, r, v0):
        self.x = np.array([z, 0.0])
        self.P = np.diag([r * r, v0 * v0])
        self.R = r * r

    def predict(self, dt, a):
        F = np.array([[1.0, dt], [0.0, 1.0]])
        G = np.array([[dt * dt / 2], [dt]])
        Q = a * a * (G @ G.T)
        self.x = F @ self.x
        self.x[0] = ref_wrap(self.x[0])
        self.P = F @ self.P @ F.T + Q

    def correct(self, z):
        H = np.array([[1.0, 0.0]])
        y = ref_wrap(z - self.x[0])
        S = (H @ self.P @ H.T)[0, 0] + self.R
        K = (self.P @ H.T)[:, 0] / S
        self.x = self.x + K * y
        self.x[0] = ref_wrap(self.x[0])
        self.P = self.P - np.outer(K, H @ self.P)


def check_against(track, ref):
    assert track.bearing == pytest.approx(ref.x[0], abs=1e-9)
    assert track.velocity == pytest.approx(ref.x[1], abs=1e-9)
    assert track.bearing_std == pytest.approx(math.sqrt(ref.P[0, 0]), abs=1e-9)
    assert track.velocity_std == pytest.approx(math.sqrt(ref.P[1, 1]), abs=1e-9)


# --------------------------------------------------------------- Kalman steps

def test_defaults_and_fields():
    p = dpsym.TrackerParams()
    assert (p.process_noise, p.measurement_noise, p.gate, p.birth_hits, p.birth_window, p.max_misses,
            p.initial_velocity_std, p.max_tracks) == (60.0, 5.0, 3.0, 3, 5, 10, 45.0, 16)
    assert dpsym.BearingTrack._fields == ("id", "bearing", "velocity", "bearing_std", "velocity_std", "age",
                                          "hits", "misses", "confirmed", "score")
    for name in ("TrackerParams", "BearingTrack", "BearingTracker", "wrap_bearing"):
        assert name in dpsym.__all__


def test_one_step_by_hand():
    # P- = [[25 + 0.01*2025 + 3600e-4/4, 0.1*2025 + 3600e-3/2], [., 2025 + 36]] = [[45.34, 204.3], [204.3, 2061]]
    t = dpsym.BearingTracker()
    (first,) = t.update([10.0], 0.1)
    assert first == dpsym.BearingTrack(1, 10.0, 0.0, 5.0, 45.0, 1, 1, 0, False, 0.0)
    (tr,) = t.update([12.0], 0.1)
    S = 45.34 + 25
    assert tr.bearing == pytest.approx(10 + 2 * 45.34 / S, abs=1e-12)
    assert tr.velocity == pytest.approx(2 * 204.3 / S, abs=1e-12)
    assert tr.bearing_std == pytest.approx(math.sqrt(45.34 - 45.34 ** 2 / S), abs=1e-12)
    assert tr.velocity_std == pytest.approx(math.sqrt(2061 - 204.3 ** 2 / S), abs=1e-12)
    assert (tr.id, tr.age, tr.hits, tr.misses, tr.confirmed) == (1, 2, 2, 0, False)


def test_kalman_steps_match_the_numpy_filter():
    p = dpsym.TrackerParams(gate=math.inf, birth_hits=1, birth_window=1, max_misses=100, process_noise=35.0,
                            measurement_noise=3.0, initial_velocity_std=20.0)
    t = dpsym.BearingTracker(p)
    zs = [-170.0, -173.5, -176.0, None, -179.5, 177.0, None, 171.0, 168.5, 166.0]  # decreasing, over the seam
    dts = [0.1, 0.1, 0.05, 0.1, 0.2, 0.1, 0.033, 0.1, 0.1, 0.07]
    ref = RefKalman(zs[0], p.measurement_noise, p.initial_velocity_std)
    t.update([zs[0]], dts[0])
    for k in range(1, len(zs)):
        ref.predict(dts[k], p.process_noise)
        if zs[k] is None:
            (tr,) = t.update([], dts[k])
        else:
            ref.correct(zs[k])
            (tr,) = t.update([zs[k]], dts[k])
        check_against(tr, ref)
        assert -180 <= tr.bearing < 180
        assert tr.id == 1 and tr.age == k + 1 and tr.misses == (zs[k] is None)
    assert t.tracks[0].velocity < 0


# --------------------------------------------------------------- the seam

def test_wrap_bearing():
    assert [dpsym.wrap_bearing(a) for a in (0, 180, -180, 181, -181, 540, -358, 719.5)] == \
        [0, -180, -180, -179, 179, -180, 2, -0.5]
    assert -180 <= dpsym.wrap_bearing(-180 - 1e-300) < 180


def test_wrapped_innovation_at_the_seam():
    # predicted 179, measured -179: the innovation is +2
    t = dpsym.BearingTracker()
    t.update([179.0], 0.1)
    (tr,) = t.update([-179.0], 0.1)
    S = 45.34 + 25
    assert tr.id == 1
    assert tr.bearing == pytest.approx(179 + 2 * 45.34 / S - 360, abs=1e-12)
    assert tr.velocity == pytest.approx(2 * 204.3 / S, abs=1e-12) and tr.velocity > 0


@pytest.mark.parametrize("speed,dt", [(90, 0.1), (-90, 0.1), (200, 1 / 30), (-200, 1 / 30)])
def test_target_circling_past_the_seam_keeps_its_id(speed, dt):
    t = dpsym.BearingTracker()
    b = 120.0 if speed > 0 else -120.0
    for k in range(60):
        tracks = t.update([ref_wrap(b)], dt)
        assert [tr.id for tr in tracks] == [1], k
        tr = tracks[0]
        assert -180 <= tr.bearing < 180
        if k >= 5:
            assert tr.velocity * speed > 0, k
        if k >= 20:
            assert abs(ref_wrap(tr.bearing - ref_wrap(b))) < 3, k
        b += speed * dt
    assert tr.confirmed and tr.velocity == pytest.approx(speed, abs=1)


# --------------------------------------------------------------- gating

@pytest.mark.parametrize("k", [2.999, 3.001])
def test_gate_in_standard_deviations(k):
    t = dpsym.BearingTracker(birth_hits=1, birth_window=1)
    t.update([0.0], 0.1)
    z = k * math.sqrt(45.34 + 25)
    tracks = t.update([z], 0.1)
    if k < 3:
        assert len(tracks) == 1 and tracks[0].misses == 0 and tracks[0].bearing > 0
    else:
        one, two = tracks
        assert (one.id, one.misses, one.bearing) == (1, 1, 0.0)  # not updated: the prediction
        assert one.bearing_std == pytest.approx(math.sqrt(45.34), abs=1e-12)
        assert (two.id, two.bearing, two.hits, two.confirmed) == (2, z, 1, True)


def test_far_measurement_starts_a_tentative_track():
    t = dpsym.BearingTracker()
    for _ in range(3):
        t.update([40.0], 0.1)
    one, two = t.update([-120.0], 0.1)
    assert one.id == 1 and one.confirmed and one.misses == 1 and abs(one.bearing - 40) < 1
    assert two.id == 2 and not two.confirmed and two.bearing == -120.0


def test_one_measurement_updates_one_track():
    t = dpsym.BearingTracker(birth_hits=1, birth_window=1)
    t.update([0.0, 10.0], 0.1)
    assert [tr.misses for tr in t.update([6.0], 0.1)] == [1, 0]  # nearer to track 2
    t.reset()
    t.update([0.0, 10.0], 0.1)
    assert [tr.misses for tr in t.update([5.0], 0.1)] == [0, 1]  # equidistant: the lower id


def test_confirmed_tracks_are_assigned_first():
    t = dpsym.BearingTracker()
    for _ in range(3):
        t.update([0.0], 0.1)
    t.update([0.0, 6.0], 0.1)  # 6: a tentative track 2
    one, two = t.update([3.2], 0.1)  # nearer to track 2's prediction
    assert (one.id, one.misses, two.id, two.misses) == (1, 0, 2, 1)


# --------------------------------------------------------------- birth and death

def run_pattern(pattern, **params):
    t = dpsym.BearingTracker(**params)
    return [t.update([20.0] if c == "x" else [], 0.1) for c in pattern]


def test_birth_after_exactly_m_hits_within_n():
    s = run_pattern("xxx")
    assert [f[0].confirmed for f in s] == [False, False, True]
    s = run_pattern("x..xx")
    assert [len(f) for f in s] == [1] * 5
    assert [f[0].confirmed for f in s] == [False] * 4 + [True]
    assert (s[4][0].age, s[4][0].hits, s[4][0].id) == (5, 3, 1)
    s = run_pattern("x.x.x")
    assert [f[0].confirmed for f in s] == [False] * 4 + [True]
    assert run_pattern("x", birth_hits=1, birth_window=1)[0][0].confirmed


def test_tentative_track_dies_when_it_can_no_longer_reach_m():
    assert [len(f) for f in run_pattern("x...")] == [1, 1, 1, 0]
    assert [len(f) for f in run_pattern("xx...")] == [1, 1, 1, 1, 0]
    s = run_pattern("xx..x")
    assert len(s[4]) == 1 and s[4][0].confirmed
    assert [len(f) for f in run_pattern("x.", birth_hits=2, birth_window=2)] == [1, 0]


def test_confirmed_track_dies_at_max_misses_exactly():
    s = run_pattern("xxx....", max_misses=4)
    assert [len(f) for f in s] == [1] * 6 + [0]
    assert [f[0].misses for f in s[3:6]] == [1, 2, 3]
    assert all(f[0].score == 0.0 for f in s[3:6])
    s = run_pattern("xxx...x...", max_misses=4)
    assert (s[9][0].misses, s[9][0].hits) == (3, 4)
    assert [len(f) for f in run_pattern("xxx.", max_misses=1)] == [1, 1, 1, 0]


def test_ids_are_never_reused_until_reset():
    t = dpsym.BearingTracker(birth_hits=1, birth_window=1, max_misses=1)
    assert t.update([0.0], 0.1)[0].id == 1
    assert t.update([], 0.1) == []
    assert t.update([0.0], 0.1)[0].id == 2
    assert [(tr.id, tr.bearing) for tr in t.update([0.0, 90.0, -90.0], 0.1)][1:] == [(3, 90.0), (4, -90.0)]
    assert len(t.tracks) == 3
    t.reset()
    assert t.tracks == []
    assert t.update([0.0], 0.1)[0].id == 1


def test_max_tracks_keeps_the_highest_scores_and_scores_are_reported():
    t = dpsym.BearingTracker(max_tracks=2)
    tracks = t.update([(-100, 1), (0, 5), (100, 3), (50, 3)], 0.1)
    assert [(tr.id, tr.bearing, tr.score) for tr in tracks] == [(1, 0.0, 5.0), (2, 100.0, 3.0)]
    assert sum(tr.misses for tr in t.update([-150.0], 0.1)) == 2


# --------------------------------------------------------------- crossing targets

@pytest.mark.parametrize("start,merge", [(0.0, False), (180.0, False), (-60.0, True), (180.0, True)])
def test_two_crossing_targets_keep_their_ids(start, merge):
    rng = np.random.default_rng(7)
    t = dpsym.BearingTracker()
    dt = 0.1
    for k in range(30):
        a = ref_wrap(start - 40 + 60 * k * dt + rng.normal(0, 1))
        b = ref_wrap(start + 40 - 60 * k * dt + rng.normal(0, 1))
        if merge and abs(ref_wrap(a - b)) < 8:
            m = [ref_wrap(b + ref_wrap(a - b) / 2)]  # a single peak while they overlap
        else:
            m = [a, b] if k % 2 else [b, a]
        tracks = t.update(m, dt)
        if k == 3:
            assert len(tracks) == 2 and all(tr.confirmed for tr in tracks)
            id_a = next(tr.id for tr in tracks if tr.velocity > 0)
            id_b = next(tr.id for tr in tracks if tr.velocity < 0)
        if k > 3:
            by_id = {tr.id: tr for tr in tracks}
            assert by_id[id_a].velocity > 0 and by_id[id_b].velocity < 0, k
            if k > 12:
                assert abs(ref_wrap(by_id[id_a].bearing - a)) < 5, k
                assert abs(ref_wrap(by_id[id_b].bearing - b)) < 5, k


# --------------------------------------------------------------- input forms

def test_measurement_forms_are_equivalent():
    forms = [[10.0, -100.0], (10, -100), np.array([10.0, -100.0]), np.array([10, -100], np.int32),
             [(10.0, 0.0), (-100.0, 0.0)], np.array([[10.0, 0.0], [-100.0, 0.0]], np.float32)]
    results = []
    for m in forms:
        t = dpsym.BearingTracker()
        t.update(m, 0.1)
        results.append(t.update(m, 0.1))
    assert all(r == results[0] for r in results)
    for empty in ([], (), np.zeros(0), np.zeros((0, 2))):
        assert dpsym.BearingTracker().update(empty, 0.1) == []


def test_bad_input():
    t = dpsym.BearingTracker()
    t.update([10.0, 80.0], 0.1)
    before = t.tracks
    for dt in (0, -0.1, math.nan, math.inf):
        with pytest.raises(ValueError, match=r"dt must be a finite number > 0"):
            t.update([10.0], dt)
    with pytest.raises(TypeError, match="dt must be a number"):
        t.update([10.0], "0.1")
    with pytest.raises(ValueError, match=r"measurements\[1\]\.bearing"):
        t.update([10.0, math.nan], 0.1)
    with pytest.raises(ValueError, match=r"measurements\[0\]\.score"):
        t.update([(10.0, math.inf)], 0.1)
    for bad, word in ((None, "sequence"), ("12", "sequence"), ([[1, 2, 3]], "shape"), (np.zeros((2, 2, 2)), "shape"),
                      ([True, False], "real numbers"), (["a"], "real numbers"), ([1.0, (2.0, 3.0)], "ragged"),
                      ([1j], "real numbers")):
        with pytest.raises(TypeError, match=word):
            t.update(bad, 0.1)
    assert t.tracks == before  # nothing changed


@pytest.mark.parametrize("field,value,word", [
    ("process_noise", -1.0, "process_noise"), ("measurement_noise", 0.0, "measurement_noise"),
    ("gate", 0.0, "gate"), ("gate", math.nan, "gate"), ("birth_hits", 0, "birth_hits"),
    ("birth_window", 0, "birth_window"), ("birth_hits", 6, "birth_window"), ("max_misses", 0, "max_misses"),
    ("initial_velocity_std", -1.0, "initial_velocity_std"), ("max_tracks", 0, "max_tracks")])
def test_bad_params(field, value, word):
    with pytest.raises(ValueError, match=word):
        dpsym.TrackerParams(**{field: value})
    with pytest.raises(ValueError, match=word):
        dpsym.BearingTracker(**{field: value})
    p = dpsym.TrackerParams()
    setattr(p, field, value)  # setters convert; validate checks
    with pytest.raises(ValueError, match=word):
        dpsym.BearingTracker(p)
    t = dpsym.BearingTracker()
    with pytest.raises(ValueError, match=word):
        t.params = p
    assert t.params == dpsym.TrackerParams()


def test_params_types():
    with pytest.raises(TypeError, match="birth_hits must be an integer"):
        dpsym.TrackerParams(birth_hits=2.5)
    with pytest.raises(TypeError, match="params must be a dpsym.TrackerParams"):
        dpsym.BearingTracker(dpsym.MotionParams())
    with pytest.raises(TypeError, match="unknown keyword"):
        dpsym.BearingTracker(no_such=1)
    with pytest.raises(TypeError, match="not both"):
        dpsym.BearingTracker(dpsym.TrackerParams(), gate=2)
    assert dpsym.TrackerParams(gate=math.inf).gate == math.inf


def test_params_file_round_trip(tmp_path):
    p = dpsym.TrackerParams(process_noise=12.5, measurement_noise=2.25, gate=4.5, birth_hits=2, birth_window=4,
                            max_misses=7, initial_velocity_std=30.0, max_tracks=5)
    for ext in ("yml", "json", "xml"):
        p.save(tmp_path / f"t.{ext}")
        assert dpsym.TrackerParams.load(tmp_path / f"t.{ext}") == p
    text = (tmp_path / "t.yml").read_text()
    assert "dpsym_params: TrackerParams" in text and "tracker:" in text and "initial_velocity_std" in text
    assert pickle.loads(pickle.dumps(p)) == p and p.copy() == p
    # a hand-written file: absent keys keep the defaults
    (tmp_path / "h.yml").write_text("%YAML:1.0\ntracker: { gate: 2.5, max_misses: 3 }\n")
    q = dpsym.TrackerParams.load(tmp_path / "h.yml")
    assert (q.gate, q.max_misses, q.birth_hits) == (2.5, 3, 3)
    # another struct's file is refused
    dpsym.MotionParams().save(tmp_path / "m.yml")
    with pytest.raises(ValueError, match="tracker"):
        dpsym.TrackerParams.load(tmp_path / "m.yml")
    t = dpsym.BearingTracker(dpsym.TrackerParams.load(tmp_path / "t.yml"))
    assert t.params == p


def test_params_setter_keeps_the_tracks():
    t = dpsym.BearingTracker()
    t.update([0.0], 0.1)
    t.params = dpsym.TrackerParams(gate=5.0)
    assert t.params.gate == 5.0 and len(t.tracks) == 1


# --------------------------------------------------------------- threads, misuse

def test_trackers_in_threads_match_one_thread():
    rng = np.random.default_rng(3)
    seq = [rng.uniform(-180, 180, rng.integers(0, 4)) for _ in range(200)]

    def run(_):
        t = dpsym.BearingTracker(birth_hits=2, birth_window=3)
        return [t.update(m, 0.05) for m in seq]

    expected = run(0)
    assert run_in_threads(run, 4) == [expected] * 4
    shared = dpsym.BearingTracker()
    run_in_threads(lambda k: [shared.update(m, 0.05) for m in seq[:50]], 4)  # serialised, no crash
    assert all(-180 <= tr.bearing < 180 for tr in shared.tracks)


def test_uninitialised_tracker_raises():
    probes_raise("dpsym.BearingTracker.__new__(dpsym.BearingTracker)",
                 ["obj.update([1.0], 0.1)", "obj.tracks", "obj.reset()", "obj.params"],
                 "RuntimeError", "not initialised")
