"""Motion methods measured against a ground truth: the paper's symmetry
signature error, its noise-aware and differencing options, each with and
without the bearing tracker, and the intensity peers a user would pick
instead (OpenCV MOG2 and frame differencing), on the same panoramas.

    from dpsym import evaluate
    table = evaluate.run(["walk", "lamp"])          # or progress=callback(frames done)
    print(evaluate.markdown(table))

Every method sees the panoramas of one front end (the scenario camera's, or
the polar unwrap of the rim for uncalibrated input) and gives, per frame,
a circular score over the columns, its ``k`` strongest peaks as ROIs
(:func:`dpsym.motion_rois`) and whether it *fires* (reports motion at all).
The first ``reference`` frames train every method and are not scored.

Metrics (``METRICS``), over the scored frames:

- ``person0``: the top ROI overlaps person 0 (the annotated person), over
  the frames where person 0 is visible;
- ``anyone``: the top ROI overlaps some visible person, over the frames
  where someone is visible;
- ``among_k``: one of the k ROIs overlaps person 0;
- ``tracked``: the method fires and its top ROI overlaps some visible person
  (what a robot acting on the output gets), over the frames where someone is
  visible;
- ``false_alarm``: the method fires, over the frames where nobody is visible;
- ``detection``: the method fires, over the frames where someone moves
  (:func:`dpsym.track.moving_people`: visible and newly so, or moved by more
  than 0.05 degrees or 5 mm since the previous frame; a person standing
  still counts neither here nor as a false alarm);
- ``on_person``: the top ROI overlaps a visible person, over the frames where
  the method fires and someone is visible;
- ``err_median`` / ``err_p90``: degrees from the top ROI (or track) to person 0;
- ``ms``: time per frame of the method (the front end, shared, excluded).

"Overlap" is :func:`dpsym.track.bearing_overlaps`: the ROI's columns touch
the person's angular extent. When a method fires: the symmetry methods when the
score's peak exceeds 1.5 times the largest peak of the same error among the
reference frames (see ``_Symmetry``), the intensity methods when the peak
column has at least 10 % of its rows foreground (MOG2), or changed by more
than 20 grey levels (frame differencing) or 0.15 in log units (normalised);
the fused method by its own calibrated decision (docs/decision.md; its 8
reference frames are not scored); the tracker variants when a confirmed
track exists. Only firing frames feed the tracker.
"""

from __future__ import annotations

import os
import platform
import time
from dataclasses import dataclass, field
from typing import Callable, Literal, Optional, Sequence

import cv2
import numpy as np

from .. import (BearingTracker, FusedMotionDetector, FusedMotionParams, IntensityMotionDetector,
                IntensityMotionParams, MotionDetector, MotionParams, OmniFrontEnd, PipelineParams, PreprocessParams,
                SignaturePipeline, motion_rois, smooth_error)
from .. import simulate
from .. import track as track_mod
from ..angles import angle_difference
from ..intensity import LABELS as INTENSITY_LABELS, grey

__all__ = ["METHODS", "METRICS", "FIRE_FACTOR", "FrameScore", "IntensityColumns", "Tally", "Result", "run", "run_sequence", "markdown",
           "heatmap", "heatmaps", "report", "default_scenarios", "simulations", "run_simulations"]

METRICS = ["person0", "anyone", "among_k", "tracked", "false_alarm", "detection", "on_person", "err_median", "err_p90",
           "ms"]


# ------------------------------------------------------------------ methods

@dataclass
class FrameScore:
    """One frame of one method: the score, its peaks and whether it fires.
    ``bearings`` overrides the ROIs' bearings (the tracker's tracks)."""
    score: np.ndarray
    rois: list
    fires: bool
    bearings: Optional[list] = None


class IntensityColumns:
    """An intensity peer as a user would run it, undecided: per panorama a
    per-pixel motion value and a foreground mask, by ``kind``: ``"mog2"``
    (OpenCV's MOG2, history 500, variance threshold 16, no shadows; value =
    foreground), ``"diff"`` (``|pano - previous|`` in grey levels,
    foreground above 20) or ``"lognorm"`` (the same of ``L = log(median5(plain)
    + 4)`` minus its Gaussian blur, sigma 6; foreground above 0.15). The score
    is the column sum of the value smoothed over ``smoothing`` columns each
    side, the ROIs its ``k`` strongest peaks ``separation`` apart; the frame
    fires when the smoothed foreground count of a column reaches
    ``fire_fraction`` of the rows. The first ``reference`` frames train and
    give None. (The track job's intensity methods decide instead:
    :class:`dpsym.intensity.IntensityDetector`.)"""

    def __init__(self, kind: str, reference: int, roi_width: int, smoothing: int, k: int, separation: int,
                 fire_fraction: float = 0.1):
        if kind not in ("mog2", "diff", "lognorm"):
            raise ValueError(f"unknown intensity method {kind!r}; one of mog2, diff, lognorm")
        self.kind, self.reference, self.n = kind, reference, 0
        self.roi_width, self.smoothing, self.k, self.separation = roi_width, smoothing, k, separation
        self.fire_fraction = fire_fraction
        self.prev: Optional[np.ndarray] = None
        self.mog = cv2.createBackgroundSubtractorMOG2(history=500, varThreshold=16, detectShadows=False) \
            if kind == "mog2" else None

    def _image(self, pano: np.ndarray, plain: np.ndarray) -> tuple:
        """(the per-pixel motion value, the pixels that count as foreground)."""
        if self.kind == "mog2":
            assert self.mog is not None
            fg = self.mog.apply(pano) > 0
            return fg.astype(np.float64), fg
        if self.kind == "diff":
            cur = pano.astype(np.float64)
            thr = 20.0
        else:  # illumination-normalised: log of the median-filtered image minus its blur
            lg = np.log(cv2.medianBlur(plain, 5).astype(np.float64) + 4.0)
            cur = lg - cv2.GaussianBlur(lg, (0, 0), 6.0)
            thr = 0.15
        prev, self.prev = self.prev, cur
        if prev is None:
            return np.zeros_like(cur), np.zeros(cur.shape, bool)
        d = np.abs(cur - prev)
        return d, d > thr

    def apply(self, pano: np.ndarray, plain: np.ndarray) -> Optional[FrameScore]:
        """The frame's score (None while training): ``pano`` the equalised
        grey panorama, ``plain`` the same without equalisation (``lognorm``)."""
        value, fg = self._image(pano, plain)
        self.n += 1
        if self.n <= self.reference:
            return None
        score = smooth_error(value.sum(axis=0), self.smoothing)
        rois = list(motion_rois(score, self.roi_width, self.k, self.separation))
        count = smooth_error(fg.sum(axis=0).astype(np.float64), self.smoothing)
        fires = bool(count.max() >= self.fire_fraction * fg.shape[0])
        return FrameScore(score, rois, fires)


class _Symmetry:
    """A MotionDetector with the given options. It fires when the score's peak
    exceeds ``FIRE_FACTOR`` times the largest peak the same error gives among
    the reference frames themselves (assumed still, as the reference is):
    leave-one-out for the paper's error and the z-score (each reference
    signature against the mean / variance of the others), consecutive
    reference frames for the differences. Without such a rule the symmetry
    methods would report motion on every frame."""

    def __init__(self, W: int, reference: int, **motion):
        self.mp = MotionParams(reference_frames=reference, **motion)
        self.det = MotionDetector(PipelineParams(), self.mp)
        self.kind = self.mp.error
        self.sigs: list = []
        self.S: list = []
        self.pipe = SignaturePipeline(PipelineParams()) if self.kind == "symmetry_difference" else None
        self.threshold: Optional[float] = None

    def _peak(self, e: np.ndarray) -> float:
        return float(smooth_error(e, self.mp.smoothing).max())

    def _calibrate(self) -> float:
        s, peaks = self.sigs, []
        if self.kind in ("paper", "zscore"):
            for i in range(len(s)):
                others = np.array([x for j, x in enumerate(s) if j != i])
                e = (others.mean(axis=0) - s[i]) ** 2
                if self.kind == "zscore":
                    e = e / np.maximum(others.var(axis=0), self.mp.variance_floor)
                peaks.append(self._peak(e))
        elif self.kind == "signature_difference":
            peaks = [self._peak((s[i] - s[i - 1]) ** 2) for i in range(1, len(s))]
        else:
            peaks = [self._peak(np.abs(self.S[i].astype(np.float64) - self.S[i - 1]).sum(axis=0))
                     for i in range(1, len(self.S))]
        return FIRE_FACTOR * max(peaks) if peaks else 0.0

    def apply(self, pano: np.ndarray, plain: np.ndarray) -> Optional[FrameScore]:
        r = self.det.apply(pano)
        if r.is_reference:
            self.sigs.append(r.signature)
            if self.pipe is not None:
                self.S.append(self.pipe.compute(pano).symmetry)
            return None
        if self.threshold is None:
            self.threshold = self._calibrate()
        assert r.roi is not None and r.score is not None  # not a reference frame
        rois = list(r.rois or [r.roi])
        return FrameScore(r.score, rois, bool(r.roi.error > self.threshold))


# Chosen among 1.0, 1.5 and 2.0 on the scenarios walk, empty, lamp and
# symmetric_object (seed 0, 60 frames): the smallest that keeps the empty
# rooms quiet. That is tuning on the evaluation's own scenes: say so.
FIRE_FACTOR = 1.5


class _Fused:
    """The fused detector (docs/decision.md): it decides for itself; its own
    reference (``reference_frames``, default 8, at least the evaluation's)
    is not scored."""

    def __init__(self, reference: int, roi_width: int, smoothing: int, k: int, separation: int):
        fp = FusedMotionParams(reference_frames=max(reference, FusedMotionParams().reference_frames),
                               roi_width=roi_width, smoothing=smoothing, peaks=k, peak_separation=separation)
        self.det = FusedMotionDetector(PipelineParams(), fp)

    def apply(self, pano: np.ndarray, plain: np.ndarray) -> Optional[FrameScore]:
        r = self.det.apply(grey(pano), grey(plain))
        if r.is_reference:
            return None
        assert r.score is not None and r.rois is not None  # not a reference frame
        return FrameScore(r.score, list(r.rois), bool(r.detected))


class _Decided:
    """An intensity method as the library's detector (dpsym.IntensityMotionDetector):
    the fused detector's calibrated frame-to-frame decision on one evidence
    (docs/decision.md, "Single-evidence detectors"); its reference (at least
    8 frames) is not scored."""

    def __init__(self, kind: Literal["lognorm", "diff", "mog2"], reference: int, roi_width: int, smoothing: int,
                 k: int, separation: int):
        ip = IntensityMotionParams(kind=kind, reference_frames=max(reference, IntensityMotionParams().reference_frames),
                                   roi_width=roi_width, smoothing=smoothing, peaks=k, peak_separation=separation)
        self.det, self.plain = IntensityMotionDetector(ip), kind == "lognorm"

    def apply(self, pano: np.ndarray, plain: np.ndarray) -> Optional[FrameScore]:
        r = self.det.apply(grey(plain if self.plain else pano))
        if r.is_reference:
            return None
        assert r.score is not None and r.rois is not None  # not a reference frame
        return FrameScore(r.score, list(r.rois), bool(r.detected))


class _Tracked:
    """A method's k ROIs fed to the bearing tracker as measurements (only on
    frames where the method fires); the ROI reported is the confirmed track of
    the highest score, and it fires when a confirmed track exists."""

    def __init__(self, dt: float):
        self.dt = dt
        self.tracker = BearingTracker()

    def follow(self, fs: FrameScore) -> FrameScore:
        meas = [(float(r.bearing), float(r.error)) for r in fs.rois] if fs.fires else []
        tracks = [t for t in self.tracker.update(meas, self.dt) if t.confirmed]
        tracks.sort(key=lambda t: (-t.score, t.id))
        return FrameScore(fs.score, fs.rois, bool(tracks), [t.bearing for t in tracks])


@dataclass
class Method:
    name: str
    label: str
    make: Callable[..., object]
    base: Optional[str] = None  # a tracker variant: the method whose ROIs it follows


def _methods(roi_width: int, smoothing: int, k: int, separation: int) -> dict:
    sym = dict(roi_width=roi_width, peaks=k, peak_separation=separation)
    cols = dict(roi_width=roi_width, smoothing=smoothing, k=k, separation=separation)
    base = [
        Method("paper", "symmetry: the paper's error (fixed reference, no smoothing)",
               lambda W, n: _Symmetry(W, n, **sym)),
        Method("paper_smoothed", f"symmetry: the paper's error, smoothed over {2 * smoothing + 1} columns",
               lambda W, n: _Symmetry(W, n, smoothing=smoothing, **sym)),
        Method("zscore", "symmetry: error / reference variance (z-score)",
               lambda W, n: _Symmetry(W, n, smoothing=smoothing, error="zscore", **sym)),
        Method("signature_difference", "symmetry: signature frame-to-frame difference",
               lambda W, n: _Symmetry(W, n, smoothing=smoothing, error="signature_difference", **sym)),
        Method("symmetry_difference", "symmetry: dense S frame-to-frame difference",
               lambda W, n: _Symmetry(W, n, smoothing=smoothing, error="symmetry_difference", **sym)),
        Method("fused", "fused: illumination-normalised change gated by the change of symmetry, its own decision "
               "(docs/decision.md)", lambda W, n: _Fused(n, **cols)),
        Method("mog2", INTENSITY_LABELS["mog2"], lambda W, n: IntensityColumns("mog2", n, **cols)),
        Method("framediff", INTENSITY_LABELS["framediff"], lambda W, n: IntensityColumns("diff", n, **cols)),
        Method("framediff_lognorm", INTENSITY_LABELS["framediff_lognorm"],
               lambda W, n: IntensityColumns("lognorm", n, **cols)),
        Method("mog2_decided", INTENSITY_LABELS["mog2"] + ", the calibrated decision (docs/decision.md)",
               lambda W, n: _Decided("mog2", n, **cols)),
        Method("framediff_lognorm_decided",
               INTENSITY_LABELS["framediff_lognorm"] + ", the calibrated decision (docs/decision.md)",
               lambda W, n: _Decided("lognorm", n, **cols)),
    ]
    out = {m.name: m for m in base}
    for m in base:
        out[m.name + "+tracker"] = Method(m.name + "+tracker", m.label + ", with the bearing tracker",
                                          lambda dt: _Tracked(dt), base=m.name)
    return out


METHODS = _methods(32, 4, 3, 32)


# ------------------------------------------------------------------ running

@dataclass
class Result:
    scenario: str
    method: str
    metrics: dict = field(default_factory=dict)
    frames: int = 0


class Tally:
    """The metrics of one method over a run, fed one frame at a time."""

    def __init__(self, W: int, roi_width: int = 32, k: int = 3):
        self.W, self.roi_width, self.k = W, roi_width, k
        self.c = {m: [0, 0] for m in ("person0", "anyone", "among_k", "tracked", "false_alarm", "detection",
                                      "on_person")}
        self.errs: list = []
        self.seconds = 0.0
        self.frames = 0

    def _add(self, key: str, ok: bool) -> None:
        self.c[key][0] += int(ok)
        self.c[key][1] += 1

    def _hit(self, bearings: Sequence[float], b: float, w: float) -> bool:
        return any(track_mod.bearing_overlaps(x, self.roi_width, self.W, b, w) for x in bearings)

    def observe(self, fs: FrameScore, truth: dict, seconds: float = 0.0, moving: Optional[list] = None) -> None:
        """One scored frame against its truth row; ``moving``: the people of
        :func:`dpsym.track.moving_people` (None: not counted)."""
        people = track_mod.visible_people(truth)
        p0 = next((p for p in people if p[0] == 0), None)
        self.seconds += seconds
        self.frames += 1
        if fs.bearings is not None:  # tracker: its tracks, best first
            tops, alls = list(fs.bearings[:1]), list(fs.bearings[: self.k])
        else:
            tops = [float(fs.rois[0].bearing)] if fs.rois else []
            alls = [float(r.bearing) for r in fs.rois[: self.k]]
        if p0 is not None:
            self._add("person0", self._hit(tops, p0[1], p0[2]))
            self._add("among_k", self._hit(alls, p0[1], p0[2]))
            if tops:
                self.errs.append(angle_difference(tops[0], p0[1]))
        if moving:
            self._add("detection", fs.fires)
        if people:
            on_someone = any(self._hit(tops, b, w) for _, b, w in people)
            self._add("anyone", on_someone)
            self._add("tracked", fs.fires and on_someone)
            if fs.fires:
                self._add("on_person", on_someone)
        else:
            self._add("false_alarm", fs.fires)

    def metrics(self) -> dict:
        m: dict = {k: (v[0] / v[1] if v[1] else None) for k, v in self.c.items()}
        e = sorted(self.errs)
        m["err_median"] = float(np.quantile(e, 0.5)) if e else None
        m["err_p90"] = float(np.quantile(e, 0.9)) if e else None
        m["ms"] = 1e3 * self.seconds / self.frames if self.frames else None
        return m


def run_sequence(frames, truth: Sequence[dict], front_end: OmniFrontEnd, methods: Sequence[str],
                 *, reference: int = 3, fps: float = 15.0, roi_width: int = 32, smoothing: int = 4, k: int = 3,
                 separation: int = 32, progress: Optional[Callable[[], None]] = None) -> dict:
    """Every method of ``methods`` over one sequence of raw frames (an
    iterable of images) with its truth rows; returns {method: (metrics,
    frames scored)}."""
    table = _methods(roi_width, smoothing, k, separation)
    unknown = [m for m in methods if m not in table]
    if unknown:
        raise ValueError(f"unknown method(s) {', '.join(unknown)}; the methods are {', '.join(table)}")
    # the same geometry without equalisation, for the illumination-normalised peer
    plain_fe = OmniFrontEnd(front_end.model, front_end.image_size, panorama=front_end.panorama,
                            preprocess=PreprocessParams(equalize=False), region=front_end.region)
    W = front_end.panorama.width
    # each base method runs once per frame; its tracker variant follows the same scores
    bases = list(dict.fromkeys(table[m].base or m for m in methods))
    runners: dict = {b: table[b].make(W, reference) for b in bases}
    trackers: dict = {m: table[m].make(1.0 / fps) for m in methods if table[m].base}
    tallies = {m: Tally(W, roi_width, k) for m in methods}
    for i, raw in enumerate(frames):
        if i >= len(truth):
            raise ValueError(f"the truth has {len(truth)} rows, the sequence more frames")
        moving = track_mod.moving_people(truth[i - 1] if i else None, truth[i])
        pano, plain = front_end(raw), plain_fe(raw)
        scores = {}
        for b, r in runners.items():
            t0 = time.perf_counter()
            scores[b] = (r.apply(pano, plain), time.perf_counter() - t0)
        for name in methods:
            fs, dt = scores[table[name].base or name]
            if fs is None:
                continue
            if name in trackers:
                t0 = time.perf_counter()
                fs = trackers[name].follow(fs)
                dt += time.perf_counter() - t0
            tallies[name].observe(fs, truth[i], dt, moving)
        if progress is not None:
            progress()
    return {name: (t.metrics(), t.frames) for name, t in tallies.items()}


def default_scenarios() -> list:
    """The simulator's scenarios (aliases left out)."""
    return [s for s in simulate.SCENARIOS if s != "constant"]


def simulations(scenarios: Optional[Sequence[str]] = None, *, frames: Optional[int] = None,
                seed: int = 0) -> list:
    """(name, :class:`dpsym.simulate.Simulation`) of every scenario (default:
    :func:`default_scenarios`), not rendered yet; their lengths size a progress bar."""
    scenarios = list(scenarios or default_scenarios())
    bad = [s for s in scenarios if s not in simulate.SCENARIOS]
    if bad:
        raise ValueError(f"unknown scenario(s) {', '.join(bad)}; one of {', '.join(simulate.SCENARIOS)}")
    return [(s, simulate.scenario(s, seed=seed, frames=frames)) for s in scenarios]


def run_simulations(sims: Sequence[tuple], methods: Optional[Sequence[str]] = None, *,
                    progress: Optional[Callable[[], None]] = None, **options) -> list:
    """Every method on every (name, simulation) of :func:`simulations`: a list of :class:`Result`."""
    methods = list(methods or METHODS)
    out = []
    for name, sim in sims:
        fe = sim.camera.front_end()
        res = run_sequence((f.image for f in sim), sim.truth_rows(), fe, methods, fps=sim.fps,
                           progress=progress or None, **options)
        out += [Result(name, m, metrics, n) for m, (metrics, n) in res.items()]
    return out


def run(scenarios: Optional[Sequence[str]] = None, methods: Optional[Sequence[str]] = None, *,
        frames: Optional[int] = None, seed: int = 0, progress: Optional[Callable[[], None]] = None,
        **options) -> list:
    """Every method on every simulated scenario: a list of :class:`Result`;
    ``progress()`` is called after every frame (``False`` is None)."""
    return run_simulations(simulations(scenarios, frames=frames, seed=seed), methods, progress=progress, **options)


# ------------------------------------------------------------------ reports

def _pct(v) -> str:
    return "-" if v is None else f"{100 * v:.0f}"


def markdown(results: Sequence[Result], metric_names: Sequence[str] = ("person0", "anyone", "among_k", "tracked",
                                                                          "false_alarm", "detection", "on_person",
                                                                          "err_median", "ms")) -> str:
    """One table per metric would be long: one row per (scenario, method) with
    the metrics as columns (percentages, degrees, ms)."""
    head = ["scenario", "method"] + [{"person0": "ROI on person 0 %", "anyone": "ROI on anyone %",
                                      "among_k": "person 0 among k %", "tracked": "fires on someone %",
                                      "false_alarm": "false alarms %", "detection": "detection %",
                                      "on_person": "ROI on a person when firing %", "err_median": "median err (deg)",
                                      "err_p90": "p90 err (deg)", "ms": "ms/frame"}[m] for m in metric_names]
    rows = [head]
    for r in results:
        cells = [r.scenario, r.method]
        for m in metric_names:
            v = r.metrics.get(m)
            if m in ("err_median", "err_p90"):
                cells.append("-" if v is None else f"{v:.1f}")
            elif m == "ms":
                cells.append("-" if v is None else f"{v:.2f}")
            else:
                cells.append(_pct(v))
        rows.append(cells)
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    lines = ["| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |" for r in rows]
    lines.insert(1, "|" + "|".join("-" * (w + 2) for w in widths) + "|")
    return "\n".join(lines)


def heatmaps(results: Sequence[Result]) -> np.ndarray:
    """The evaluation at a glance: ROI on person 0 over the scenarios with
    people, and false alarms (red high) over those with empty frames."""
    people = [r for r in results if r.metrics.get("person0") is not None]
    empty = [r for r in results if r.metrics.get("false_alarm") is not None
             and not any(q.scenario == r.scenario and q.metrics.get("person0") is not None for q in results)]
    parts = [heatmap(people, "person0")] if people else []
    if empty:
        parts.append(heatmap(empty, "false_alarm", invert=True))
    if not parts:
        raise ValueError("nothing to plot: no scored frames")
    width = max(p.shape[1] for p in parts)
    return np.vstack([np.pad(p, ((0, 10), (0, width - p.shape[1]), (0, 0)), constant_values=255) for p in parts])


def heatmap(results: Sequence[Result], metric: str = "person0", cell: tuple = (64, 22),
            invert: bool = False) -> np.ndarray:
    """A scenarios x methods grid of one metric (percent), green good, red bad
    (``invert``: high is bad), the value written in each cell."""
    scen = list(dict.fromkeys(r.scenario for r in results))
    meth = list(dict.fromkeys(r.method for r in results))
    val = {(r.scenario, r.method): r.metrics.get(metric) for r in results}
    cw, ch = cell
    left, top = 150, 200
    img = np.full((top + ch * len(scen) + 10, left + cw * len(meth) + 10, 3), 255, np.uint8)
    font = cv2.FONT_HERSHEY_SIMPLEX
    for j, m in enumerate(meth):  # method names, written at 45 degrees upwards
        lab = np.full((20, top + 40, 3), 255, np.uint8)
        cv2.putText(lab, m, (2, 14), font, 0.4, (30, 30, 30), 1, cv2.LINE_AA)
        rot = cv2.rotate(lab, cv2.ROTATE_90_COUNTERCLOCKWISE)  # the text's start at the bottom
        rot = rot[rot.shape[0] - (top - 4):]
        x = left + j * cw + cw // 2 - 10
        img[top - 4 - rot.shape[0]: top - 4, x: x + rot.shape[1]] = rot
    for i, s in enumerate(scen):
        cv2.putText(img, s, (4, top + i * ch + ch - 7), font, 0.4, (30, 30, 30), 1, cv2.LINE_AA)
        for j, m in enumerate(meth):
            v = val.get((s, m))
            x0, y0 = left + j * cw, top + i * ch
            good = None if v is None else (1.0 - v if invert else v)
            # red (0 %) through yellow (50 %) to green (100 %), BGR
            colour = (230, 230, 230) if good is None else \
                (90, int(110 + 120 * min(1.0, 2 * good)), int(230 - 150 * max(0.0, 2 * good - 1)))
            cv2.rectangle(img, (x0, y0), (x0 + cw - 2, y0 + ch - 2), colour, -1)
            cv2.putText(img, _pct(v), (x0 + 18, y0 + ch - 7), font, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    title = {"person0": "ROI on person 0 (%)", "false_alarm": "false alarms on empty frames (%)"}.get(metric, metric)
    cv2.putText(img, title, (4, 16), font, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    return img


def report(results: Sequence[Result], what: str, seconds: float, plot: Optional[str] = None,
           heldout: Optional[tuple] = None, load: str = "") -> str:
    """The Markdown report: machine, what was run, the methods, the table;
    ``plot``: the heat map's path relative to the report, linked below it;
    ``heldout``: (seed, results) of the same run on scenes rendered from
    another seed, reported in a section of its own; ``load``: the machine's
    load average during the run, to read the ms column by."""
    seen = list(dict.fromkeys(r.method for r in results))
    lines = ["# Motion evaluation", "",
             f"Generated by `dpsym evaluate` on {what}: {platform.machine()}, {os.cpu_count()} cores, "
             f"{platform.python_implementation()} {platform.python_version()}, in {seconds:.0f} s"
             + (f" ({load})" if load else "") + ". "
             "Percentages over the scored frames (the first 3 frames train every method and are not scored).",
             "", "Localisation by place maps (recall, heading error, query times): [LOCALISATION.md](LOCALISATION.md).",
             "", "Methods:", ""]
    table = _methods(32, 4, 3, 32)
    lines += [f"- `{m}`: {table[m].label}" for m in seen]
    lines += ["", "Columns: *ROI on person 0* (the top ROI overlaps the annotated person, over the frames where "
              "they are visible), *ROI on anyone*, *person 0 among k* (one of the 3 strongest separated peaks), "
              "*fires on someone* (the method reports motion and its top ROI is on a visible person: what a robot "
              "acting on it gets), *false alarms* (it reports motion on a frame where nobody is visible), "
              "*detection* (it reports motion on a frame where someone moves: newly visible, or moved by more than "
              "0.05 degrees or 5 mm since the previous frame), *ROI on a person when firing* (over the frames where "
              "it reports motion and someone is visible), the median bearing error to person 0, and the method's time per frame (the front end excluded). A "
              "symmetry method fires when its score's peak exceeds "
              f"{FIRE_FACTOR:g} times the largest peak of the same error among the reference frames; MOG2 when "
              "10 % of a column is foreground; frame differencing when 10 % of a column changed by more than 20 "
              "grey levels (0.15 in log units normalised); the fused method when its own decision, calibrated on its "
              "8 reference frames, says so (docs/decision.md), and so do the `_decided` intensity methods (the "
              "library's IntensityMotionDetector, the same decision on one evidence); a tracker variant when it "
              "has a confirmed track. "
              "Scenarios `real_*` composite the people and lighting into the real catadioptric sample still; the "
              "others are rendered rooms (docs/simulator.md). The definitions are in `dpsym/evaluate/motion.py`.",
              "", markdown(results), "",
              "Lighting changes frame by frame (signature correlation and ROI per matching cost, pre-processing "
              "and signature kind): [ILLUMINATION.md](ILLUMINATION.md), `dpsym evaluate --illumination`.", ""]
    if plot:
        lines += [f"![ROI on person 0 and false alarms, scenario x method]({plot})", ""]
    if heldout:
        seed, held = heldout
        lines += [f"## Held-out check: the same scenarios rendered from seed {seed}", "",
                  f"The firing factor ({FIRE_FACTOR:g}) and the choice of options above were made on the scenes "
                  f"of the table above; these scenes are new renderings of the same scenarios from seed {seed} "
                  "(other textures, furniture, paths, noise), not looked at while tuning. Where a number here is "
                  "lower than above, the difference is what the tuning was worth on its own scenes.", "",
                  markdown(held), ""]
    return "\n".join(lines)
