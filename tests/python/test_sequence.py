"""Sequence matching (dpsym.sequence.SequenceMatcher) against references
written from its contract: SeqSLAM's straight lines by explicit loops, the
Viterbi values by enumerating every path of a small map; a route walked in
order with noisy scores placed better than frame by frame; the errors; and
`dpsym map locate --sequence` on a simulated route."""

import itertools
import math

import numpy as np
import pytest

import dpsym
from dpsym.sequence import METHODS, SequenceMatcher, SequenceParams

from test_localisation_cli import assert_usage, read_csv, route_dir, run  # noqa: F401,F811  (route_dir: a fixture)


def z(s):
    s = np.asarray(s, dtype=np.float64)
    return (s - s.mean()) / s.std() if s.std() > 0 else np.zeros_like(s)


def seqslam_reference(frames, length, speeds):
    """The value of every place after the last frame: the best speed's mean along its line."""
    N = len(frames[-1])
    zs = [z(f) for f in frames]
    out = []
    for p in range(N):
        best = -math.inf
        for v in speeds:
            n = min(length, len(zs))
            pts = [zs[-1 - k][p - math.floor(v * k + 0.5)] for k in range(n)
                   if 0 <= p - math.floor(v * k + 0.5) < N]
            best = max(best, sum(pts) / n)  # the points outside the map as 0
        out.append(best)
    return np.array(out)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_seqslam_is_the_best_line_of_the_definition(seed):
    rng = np.random.default_rng(seed)
    N, length = 9, 4
    m = SequenceMatcher(N, method="seqslam", length=length, min_speed=-1.0, max_speed=2.5, speeds=8)
    frames = [rng.normal(size=N) for _ in range(7)]
    for t, f in enumerate(frames):
        got = m.push(f)
        want = seqslam_reference(frames[:t + 1], length, np.linspace(-1.0, 2.5, 8))
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def viterbi_reference(frames, back, max_jump, temperature, teleport):
    """Every place's best path value by enumerating all paths, less the best of all."""
    N = len(frames[0])
    es = [z(f) / temperature for f in frames]
    step = math.log(1.0 / (back + max_jump + 1))

    def trans(q, p):
        return max(step if -back <= p - q <= max_jump else -math.inf, math.log(teleport))
    best = np.full(N, -math.inf)
    for path in itertools.product(range(N), repeat=len(frames)):
        v = sum(e[p] for e, p in zip(es, path)) + sum(trans(q, p) for q, p in zip(path, path[1:]))
        best[path[-1]] = max(best[path[-1]], v)
    return best - best.max()


@pytest.mark.parametrize("seed,back,jump", [(0, 0, 2), (1, 1, 1), (2, 2, 0)])
def test_viterbi_is_the_best_path_of_every_path(seed, back, jump):
    rng = np.random.default_rng(seed)
    N, T = 4, 4
    m = SequenceMatcher(N, method="viterbi", back=back, max_jump=jump, temperature=0.7, teleport=0.01)
    frames = [rng.normal(size=N) for _ in range(T)]
    for t, f in enumerate(frames):
        got = m.push(f)
        np.testing.assert_allclose(got, viterbi_reference(frames[:t + 1], back, jump, 0.7, 0.01), rtol=1e-12,
                                   atol=1e-12)


@pytest.mark.parametrize("method,off,share", [("seqslam", 0, 0.95), ("viterbi", 2, 0.95), ("viterbi", 0, 0.6)])
def test_a_route_walked_in_order_is_placed_better_than_frame_by_frame(method, off, share):
    """Noisy scores: the true place scores 1, the others 0, plus noise of sd 0.6 (so that a single frame's best
    is often another place). The matcher's defaults; the bounds were set on seeds 5 and 6, checked here on 3
    and 4. SeqSLAM finds the place itself; the Viterbi filter, whose steps of 0, 1 or 2 places are equally
    likely, is within 2 places but often 1 off (it does not look ahead)."""
    for seed in (3, 4):
        rng = np.random.default_rng(seed)
        N = 60
        m = SequenceMatcher(N, method=method)
        single = sequence = 0
        for t in range(N):
            s = np.eye(N)[t] + rng.normal(0, 0.6, N)
            single += int(np.argmax(s)) == t
            best = int(np.argmax(m.push(s)))
            sequence += abs(best - t) <= off if t >= 10 else 0  # after the first 10 frames
        assert single < 0.5 * N  # the frames alone are often wrong
        assert sequence >= share * (N - 10), (method, seed, single, sequence)


def test_after_reset_the_frames_before_do_not_count():
    m = SequenceMatcher(5, method="seqslam", length=3)
    m.push(np.eye(5)[0])
    m.push(np.eye(5)[1])
    m.reset()
    np.testing.assert_allclose(m.push(np.eye(5)[4]), z(np.eye(5)[4]))


def test_errors_name_the_parameter():
    for kw, word in ((dict(places=0), "places"), (dict(method="dtw"), "method"), (dict(length=0), "length"),
                     (dict(min_speed=2, max_speed=1), "min_speed"), (dict(speeds=0), "speeds"),
                     (dict(max_jump=-1), "max_jump"), (dict(temperature=0), "temperature"),
                     (dict(teleport=1), "teleport"), (dict(max_speed=float("nan")), "max_speed"),
                     (dict(places=1), r"within \+-places \(1\)")):
        args = {"places": 5, **kw}
        with pytest.raises(ValueError, match=word):
            SequenceMatcher(**args)
    m = SequenceMatcher(5)
    with pytest.raises(TypeError, match=r"one value per place \(5\), got 4"):  # a shape: TypeError, as elsewhere
        m.push(np.zeros(4))
    with pytest.raises(ValueError, match="finite, got nan at place 2"):
        m.push([0, 1, np.nan, 0, 0])
    assert m.frames == 0  # the refused frames did not count


def test_the_binding_is_the_cpp_matcher_with_its_params(tmp_path):
    p = SequenceParams(method="viterbi", back=1, teleport=0.25)
    m = SequenceMatcher(6, p)
    assert m.places == 6 and m.params == p and m.params is not p
    assert repr(m).startswith("SequenceMatcher(6, params=SequenceParams(")
    from dpsym._params import field_table
    assert METHODS == tuple(next(f["choices"] for f in field_table("SequenceParams") if f["name"] == "method"))
    p.save(tmp_path / "s.yml")
    assert "sequence:" in (tmp_path / "s.yml").read_text() and SequenceParams.load(tmp_path / "s.yml") == p
    assert SequenceMatcher(6, method="viterbi", back=1, teleport=0.25).params == p
    out = m.push(np.arange(6.0))
    assert out.dtype == np.float64 and out.shape == (6,) and m.frames == 1
    assert dpsym.SequenceMatcher is SequenceMatcher
    with pytest.raises(RuntimeError, match="not initialised"):
        SequenceMatcher.__new__(SequenceMatcher).push(np.zeros(3))


def test_map_locate_with_sequence(route_dir, tmp_path):
    d, r = route_dir
    m = tmp_path / "m.yml"
    assert run("map", "build", d / "map", "--poses", d / "map" / "poses.csv", "--front-end", d / "fe.yml", "-o", m,
               "-q").returncode == 0
    for method in ("seqslam", "viterbi"):
        out = tmp_path / f"{method}.csv"
        p = run("map", "locate", d / "map", "--map", m, "--front-end", d / "fe.yml", "--sequence", 3,
                "--sequence-method", method, "--truth", d / "map" / "poses.csv", "-o", out, "-k", 2)
        assert p.returncode == 0, p.stderr
        rows = read_csv(out)
        # the mapping run itself, in route order: every frame its own place, heading 0
        assert [int(x["place"]) for x in rows] == list(range(len(r.places)))
        assert all(abs(float(x["heading"])) < 0.5 for x in rows)
    assert_usage(run("map", "locate", d / "map", "--map", m, "--front-end", d / "fe.yml", "--sequence", 0, "-o",
                     tmp_path / "o.csv"), "--sequence")
