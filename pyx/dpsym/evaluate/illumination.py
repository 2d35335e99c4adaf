"""The illumination benchmark (``dpsym evaluate --illumination``, issue 12).

    from dpsym.evaluate import illumination
    text = illumination.main(frames=3, quick=True)     # the Markdown report (docs/ILLUMINATION.md)

Every frame of three sources, as a grey panorama (the real catadioptric video
unwarped with ``PolarUnwrap``, the packaged real still with the simulator's
walker composited in, and a rendered room), is changed by each lighting
change of :data:`PERTURBATIONS`; every configuration of :func:`configurations`
(matching cost, pre-processing of the panorama, DPS threshold, signature kind)
and the peer (grey column means after equalisation) then gives the clean and
the changed frame's signature. Reported per source, configuration and change:
the Pearson correlation of the two signatures (mean over frames) and how often
the motion ROI (reference: the source's first clean frame) stays where the
clean frame puts it; per configuration the time per frame. Definitions are
here and in docs/ILLUMINATION.md; nothing is asserted.
"""

from __future__ import annotations

import math
import os
import platform
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Optional, Sequence, cast

import cv2
import numpy as np

import dpsym
from .. import simulate
from ..frames import write_text

# the shared data folder beside a worktree, relative to the working directory (`make` runs in the worktree)
DEFAULT_VIDEO = os.path.join("..", "shared", "data", "bloggie-catadioptric", "input.mp4")
VIDEO_ANNULUS = (179.0, 147.0, 32.0, 139.0)  # --annulus CX,CY,R_IN,R_OUT of the video (docs/cli.md)
PANO_W, PANO_H = 640, 110
ROI_WIDTH = 32           # MotionParams().roi_width
LAMP_SIGMA = PANO_W / 16  # the lamp's spread in pixels (40 at 640 columns)
NOCLIP_SCALE = 0.45       # lamp without clipping: the frame scaled so that x2.2 stays below 256

# ------------------------------------------------------------------ perturbations


def _round8(v: np.ndarray) -> np.ndarray:
    """floor(v + 0.5) clipped to 0..255, uint8 (a camera's rounding and saturation)."""
    return np.clip(np.floor(v + 0.5), 0, 255).astype(np.uint8)


def lamp_gain(shape, peak: float, centre_col: Optional[float] = None, sigma: Optional[float] = None) -> np.ndarray:
    """The lamp's gain field: ``1 + (peak - 1) * exp(-(dx^2 + dy^2) / (2 sigma^2))``,
    dx the circular column distance to ``centre_col`` (default W/4: bearing
    -90), dy the row distance to the middle row (H - 1) / 2; float64 (H, W)."""
    h, w = shape
    c = w / 4 if centre_col is None else centre_col
    s = LAMP_SIGMA * w / PANO_W if sigma is None else sigma
    x = np.abs(np.arange(w) - c)
    dx = np.minimum(x, w - x)
    dy = np.arange(h) - (h - 1) / 2
    return 1 + (peak - 1) * np.exp(-(dx[None, :] ** 2 + dy[:, None] ** 2) / (2 * s * s))


def _gain(img, rng):
    return img, _round8(0.5 * img.astype(np.float64))


def _gamma(img, rng):
    return img, _round8(255 * (img.astype(np.float64) / 255) ** 1.8)


def _dim_noise(img, rng):
    return img, _round8(0.35 * img.astype(np.float64) + rng.normal(0.0, 4.0, img.shape))


def _lamp(peak, clip=True):
    def f(img, rng):
        v = img.astype(np.float64)
        if not clip:
            v = NOCLIP_SCALE * v
            return _round8(v), _round8(v * lamp_gain(img.shape, peak))
        return img, _round8(v * lamp_gain(img.shape, peak))
    return f


def _exposure(img, rng):
    return img, _round8(1.6 * img.astype(np.float64))


# name -> (column label, description, f(uint8 panorama, numpy Generator) ->
# (clean, changed)); the clean frame is the panorama itself except for the
# lamp without clipping.
PERTURBATIONS: dict = {
    "gain": ("gain 0.5", "gain 0.5", _gain),
    "gamma": ("gamma 1.8", "gamma 1.8: 255 (I / 255)^1.8", _gamma),
    "dim_noise": ("dim + noise", "dimmed to 0.35, plus Gaussian noise of sigma 4", _dim_noise),
    "lamp1.5": ("lamp x1.5", "a lamp, x1.5 at its centre (clipped at 255 where it exceeds)", _lamp(1.5)),
    "lamp2.2": ("lamp x2.2", "a lamp, x2.2 at its centre, clipped at 255", _lamp(2.2)),
    "lamp2.2_noclip": ("lamp x2.2 no clip", f"the lamp x2.2 on the frame scaled by {NOCLIP_SCALE}, so nothing "
                       "clips; its clean frame is the scaled frame", _lamp(2.2, clip=False)),
    "exposure": ("exposure x1.6", "an auto-exposure jump: gain 1.6, clipped at 255", _exposure),
}


def perturb(name: str, img: np.ndarray, seed: int = 0) -> tuple:
    """(clean, changed) uint8 panoramas of ``img`` under the change ``name``."""
    if name not in PERTURBATIONS:
        raise ValueError(f"unknown perturbation {name!r}; one of {', '.join(PERTURBATIONS)}")
    return PERTURBATIONS[name][2](np.asarray(img, np.uint8), np.random.default_rng(seed))


# ------------------------------------------------------------------ measures


def pearson(a, b) -> float:
    """Pearson correlation of two signatures; a constant one gives 1 when the
    two are equal and 0 otherwise (nothing to correlate)."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    da, db = a - a.mean(), b - b.mean()
    saa, sbb = float(np.dot(da, da)), float(np.dot(db, db))
    if saa == 0 or sbb == 0:
        return 1.0 if np.array_equal(a, b) else 0.0
    return float(np.dot(da, db) / math.sqrt(saa * sbb))


def bearing_difference(a: float, b: float) -> float:
    """|a - b| in degrees on the circle, 0..180."""
    d = abs(a - b) % 360.0
    return min(d, 360.0 - d)


def grey_column_means(pano: np.ndarray) -> np.ndarray:
    """The peer: the column means of the globally equalised grey panorama."""
    return cv2.equalizeHist(np.ascontiguousarray(pano, np.uint8)).mean(axis=0)


# ------------------------------------------------------------------ configurations

# name -> PreprocessParams keywords (on the panorama: no mirror region to cut out)
PREPROCESSING: dict = {
    "m3+eq": dict(median=True, median_ksize=3, equalize=True, equalization="global"),  # the paper, the default
    "m3": dict(median=True, median_ksize=3, equalize=False),
    "m3+clahe": dict(median=True, median_ksize=3, equalize=True, equalization="clahe"),
    "m5+clahe": dict(median=True, median_ksize=5, equalize=True, equalization="clahe"),
    "m5": dict(median=True, median_ksize=5, equalize=False),
    "none": dict(median=False, equalize=False),
}

# Thresholds per cost, in the cost's units: absolute in grey levels (the
# default 100, and a noise-relative one: k * the panorama's noise estimate,
# at least 10); log and normalized in natural-log units (the 0.2 to
# 0.3), converted to the cost's levels (T = units * log_scale); "sat" adds
# end_at_saturation at 255 (clipped pixels end a path); census in differing
# bits of the mirrored 3x3 codes, summed along the path like grey levels.
# An entry's "symmetry" sets further SymmetryParams fields (R16: max_radius
# 16; s12: normalize_sigma 12).
THRESHOLDS: dict = {
    "absolute": [("T100", dict(threshold=100.0)), ("40 sigma", dict(noise=40.0))],
    "log": [("T0.2", dict(log_units=0.2)), ("T0.3", dict(log_units=0.3)),
            ("T0.3 sat", dict(log_units=0.3, saturation=True))],
    "normalized": [("T0.2", dict(log_units=0.2)), ("T0.3", dict(log_units=0.3)),
                   ("T0.3 sat", dict(log_units=0.3, saturation=True)),
                   # issue 23's global-change gap: chosen on the video's even frames, checked on the odd ones
                   ("T0.5 R16 s12", dict(log_units=0.5, symmetry=dict(max_radius=16, normalize_sigma=12.0)))],
    "census": [("T8", dict(threshold=8.0)), ("T16", dict(threshold=16.0))],
}
COST_PREPROCESSING = ["m3", "m5"]  # no equalisation: the costs bring their own invariance
KINDS = [("axes", {}), ("symmetry", {}), ("symmetry_above", dict(level=8.0))]


@dataclass
class Config:
    name: str
    cost: str
    pre: str
    threshold: str
    kind: str
    params: dpsym.PipelineParams
    preprocess: object  # dpsym.PreprocessParams

    @property
    def is_default(self) -> bool:
        return self.cost == "absolute" and self.pre == "m3+eq" and self.threshold == "T100" and self.kind == "axes"


def available_costs() -> list:
    """The matching costs this build of dpsym has (SymmetryParams.cost)."""
    if not hasattr(dpsym.SymmetryParams(), "cost"):
        return ["absolute"]
    return [c for c in THRESHOLDS if _cost_ok(c)]


def _cost_ok(cost: str) -> bool:
    try:
        make: Any = dpsym.SymmetryParams  # the field exists from the costs of issue 12 on
        make(cost=cost)
        return True
    except (TypeError, ValueError):
        return False


def make_config(cost: str, pre: str, threshold: str, kind: str) -> Config:
    t = dict(THRESHOLDS[cost])[threshold]
    kd = dict(KINDS)[kind]
    p = dpsym.PipelineParams()
    sym: Any = p.symmetry  # the cost fields are set by name: a build without them never gets here
    if cost != "absolute":
        sym.cost = cost
    if "noise" in t:
        p.noise_threshold = dpsym.NoiseThresholdParams(factor=t["noise"], minimum=10.0)
    elif "log_units" in t:
        sym.threshold = t["log_units"] * sym.log_scale
    else:
        sym.threshold = t["threshold"]
    if t.get("saturation"):
        sym.end_at_saturation = True
        sym.saturation_level = 255.0
    for key, value in t.get("symmetry", {}).items():  # further SymmetryParams fields of the threshold's entry
        setattr(sym, key, value)
    p.signature = dpsym.SignatureParams(kind=cast(Any, kind), level=kd.get("level", 0.0))
    p.validate()
    pp = dpsym.PreprocessParams(extract_region=False, **PREPROCESSING[pre])
    name = f"{cost}, {pre}, {threshold}, {kind}" + (f" {kd['level']:g}" if "level" in kd else "")
    return Config(name, cost, pre, threshold, kind, p, pp)


def configurations(costs: Optional[Sequence[str]] = None, quick: bool = False) -> list:
    """Every configuration measured: the absolute cost under every
    pre-processing and threshold, the other costs under COST_PREPROCESSING;
    each with every signature kind. The default configuration comes first."""
    costs = list(costs if costs is not None else available_costs())
    out = []
    for cost in costs:
        pres = list(PREPROCESSING) if cost == "absolute" else COST_PREPROCESSING
        if quick:
            pres = pres[:3] if cost == "absolute" else pres[:1]
        for pre in pres:
            for threshold, _ in THRESHOLDS[cost]:
                for kind, _ in KINDS:
                    out.append(make_config(cost, pre, threshold, kind))
    out.sort(key=lambda c: not c.is_default)
    return out


def preprocess_panorama(pano: np.ndarray, pp) -> np.ndarray:
    """The configuration's pre-processing of a grey panorama (the whole image is the region)."""
    h, w = pano.shape[:2]
    region = dpsym.MirrorRegion(((w - 1) / 2, (h - 1) / 2), 0.0, float(np.hypot(w, h)))
    return dpsym.preprocess(pano, region, pp)


# ------------------------------------------------------------------ sources


def _unwrap_front_end(image_size, annulus):
    cx, cy, r0, r1 = annulus
    return dpsym.OmniFrontEnd(dpsym.PolarUnwrap((cx, cy), r0, r1), image_size,
                              panorama=dpsym.PanoramaParams(width=PANO_W, height=PANO_H),
                              preprocess=dpsym.PreprocessParams(median=False, equalize=False))


def video_panoramas(path: str, n: int, annulus=VIDEO_ANNULUS) -> list:
    """``n`` frames spread evenly over the video, unwarped to grey panoramas
    (no median, no equalisation: each configuration does its own)."""
    cap = cv2.VideoCapture(path)
    if not cap.isOpened():
        raise OSError(f"cannot open {path}")
    try:
        count = int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) or n
        want = set(np.linspace(0, max(count - 1, 0), n).round().astype(int).tolist())
        frames: list = []
        i = 0
        while len(frames) < len(want):
            ok, f = cap.read()
            if not ok:
                break
            if i in want:
                frames.append(f)
            i += 1
    finally:
        cap.release()
    if len(frames) < 2:
        raise OSError(f"{path}: read {len(frames)} frames")
    fe = _unwrap_front_end((frames[0].shape[1], frames[0].shape[0]), annulus)
    return [fe(f) for f in frames]


def simulated_panoramas(scenario: str, n: int, seed: int = 0) -> list:
    """The simulator's ``scenario`` in ``n`` frames (its person enters after
    the first ones), unwarped by its camera's front end without median or
    equalisation."""
    sim = simulate.scenario(scenario, seed=seed, frames=n)
    fe = sim.camera.front_end(width=PANO_W, height=PANO_H,
                              preprocess=dpsym.PreprocessParams(median=False, equalize=False))
    return [fe(f.image) for f in sim]


def load_sources(frames: int, video: Optional[str] = None, notes: Optional[list] = None) -> dict:
    """name -> (description, list of grey panoramas). A missing video is a note, not an error."""
    notes = notes if notes is not None else []
    out = {}
    path = video or DEFAULT_VIDEO
    try:
        out["video"] = (f"the real catadioptric video `{os.path.basename(path)}`, {frames} frames spread over it, "
                        f"`PolarUnwrap` annulus {','.join(f'{v:g}' for v in VIDEO_ANNULUS)}",
                        video_panoramas(path, frames))
    except OSError as e:
        notes.append(f"Video skipped: {e}.")
    out["sample"] = ("the packaged real still (`dpsym.data.sample_path()`, `StillCamera.sample()`) with the "
                     f"simulator's walker composited in (scenario `real_walk`, {frames} frames)",
                     simulated_panoramas("real_walk", frames))
    out["simulated"] = (f"a rendered room, scenario `walk` ({frames} frames)", simulated_panoramas("walk", frames))
    return out


# ------------------------------------------------------------------ the run


@dataclass
class Cell:
    corr: list = field(default_factory=list)     # per frame
    stays: list = field(default_factory=list)    # per compared frame: ROI within ROI_WIDTH/2 columns of the clean one
    shift: list = field(default_factory=list)    # per compared frame: |bearing difference| in degrees


@dataclass
class Outcome:
    cells: dict      # (source, config name, perturbation) -> Cell
    seconds: dict    # config name -> seconds per panorama (pre-processing + pipeline)
    configs: list    # names in order (the peer last)
    sources: dict    # name -> description
    notes: list


PEER = "peer: grey column means after equalisation"


def _roi(ref: np.ndarray, s: np.ndarray):
    e = dpsym.signature_error(ref, s)
    if not np.any(e > 0):
        return None
    return dpsym.motion_roi(e, ROI_WIDTH)


def _signer(cfg: Optional[Config]) -> Callable[[np.ndarray], np.ndarray]:
    """panorama -> signature of a configuration (None: the peer)."""
    if cfg is None:
        return grey_column_means
    pipe = dpsym.SignaturePipeline(cfg.params)
    pre = cfg.preprocess
    return lambda img: pipe.signature(preprocess_panorama(img, pre))


def run(sources: dict, configs: Sequence[Config], perturbations: Optional[Sequence[str]] = None,
        progress: Optional[Callable[[int], None]] = None, notes: Optional[list] = None) -> Outcome:
    """Every configuration (and the peer) on every frame of every source under every change."""
    perts = list(perturbations or PERTURBATIONS)
    cells: dict = {}
    for sname, (_, panos) in sources.items():
        # clean and changed panoramas, once per frame and change
        pairs = {p: [perturb(p, pano, seed=1000 * i + k) for i, pano in enumerate(panos)]
                 for k, p in enumerate(perts)}
        for cfg in [*configs, None]:
            sig = _signer(cfg)
            name = PEER if cfg is None else cfg.name
            memo: dict = {}  # the clean signatures, shared by the changes whose clean frame is the panorama

            def clean_sig(i, img, p):
                key = i if img is panos[i] else (i, p)
                if key not in memo:
                    memo[key] = sig(img)
                return memo[key]
            for p in perts:
                cell = cells.setdefault((sname, name, p), Cell())
                ref = clean_sig(0, pairs[p][0][0], p)
                for i, (clean, changed) in enumerate(pairs[p]):
                    sc, sp = clean_sig(i, clean, p), sig(changed)
                    cell.corr.append(pearson(sc, sp))
                    if i == 0:
                        continue
                    rc, rp = _roi(ref, sc), _roi(ref, sp)
                    if rc is None:
                        continue  # the clean frame equals the reference: no ROI to keep
                    if rp is None:
                        cell.stays.append(False)
                        cell.shift.append(180.0)
                        continue
                    d = abs(rc.center - rp.center) % PANO_W
                    cell.stays.append(min(d, PANO_W - d) <= ROI_WIDTH // 2)
                    cell.shift.append(bearing_difference(rc.bearing, rp.bearing))
                if progress is not None:
                    progress(len(pairs[p]))
    first = next(iter(sources.values()))[1] if sources else []
    seconds = time_configs(configs, first[:TIMING_FRAMES])
    return Outcome(cells, seconds, [c.name for c in configs] + [PEER],
                   {k: v[0] for k, v in sources.items()}, list(notes or []))


TIMING_FRAMES, TIMING_ROUNDS = 5, 5


def time_configs(configs: Sequence[Config], panos: Sequence[np.ndarray], rounds: int = TIMING_ROUNDS) -> dict:
    """Seconds per panorama of each configuration (pre-processing plus
    SignaturePipeline.signature): the configurations take turns, one pass over
    ``panos`` each per round, and the median over the rounds is kept, so that
    a load change on a shared machine hits every configuration alike."""
    if not len(panos):
        return {c.name: float("nan") for c in configs}
    pipes = [dpsym.SignaturePipeline(c.params) for c in configs]
    times: dict = {c.name: [] for c in configs}
    for _ in range(rounds):
        for c, pipe in zip(configs, pipes):
            t0 = time.perf_counter()
            for img in panos:
                pipe.signature(preprocess_panorama(img, c.preprocess))
            times[c.name].append((time.perf_counter() - t0) / len(panos))
    return {k: float(np.median(v)) for k, v in times.items()}


def total_steps(sources: dict, configs: Sequence[Config], perturbations: Optional[Sequence[str]] = None) -> int:
    """What run() reports to ``progress``: frames x changes x (configurations + the peer)."""
    perts = list(perturbations or PERTURBATIONS)
    return sum(len(p) for _, p in sources.values()) * len(perts) * (len(configs) + 1)


# ------------------------------------------------------------------ the report


def _mean(v) -> Optional[float]:
    return float(np.mean(v)) if len(v) else None


def table(outcome: Outcome, source: str, perturbations: Optional[Sequence[str]] = None) -> str:
    """The Markdown table of one source: a row per configuration, per change
    the mean correlation and (in brackets) the percentage of compared frames
    whose ROI stays; the time per frame relative to the default."""
    perts = [p for p in (perturbations or PERTURBATIONS)
             if any((source, c, p) in outcome.cells for c in outcome.configs)]
    default = next((c for c in outcome.configs if c.startswith("absolute, m3+eq, T100, axes")), None)
    t0 = outcome.seconds.get(default, float("nan")) if default else float("nan")
    head = "| configuration | " + " | ".join(PERTURBATIONS[p][0] for p in perts) + " | ms/frame | vs default |"
    lines = [head, "|" + "---|" * (len(perts) + 3)]
    for c in outcome.configs:
        row = [c if c != default else f"**{c}** (default)"]
        for p in perts:
            cell = outcome.cells.get((source, c, p))
            if cell is None:
                row.append("-")
                continue
            r, st = _mean(cell.corr), _mean(cell.stays)
            row.append(("-" if r is None else f"{r:.2f}") + ("" if st is None else f" ({100 * st:.0f})"))
        s = outcome.seconds.get(c)
        if s is None or not math.isfinite(s):
            row += ["-", "-"]
        else:
            row += [f"{1000 * s:.2f}", f"{s / t0:.2f}x" if math.isfinite(t0) and t0 > 0 else "-"]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def summary(outcome: Outcome, source: str = "video") -> dict:
    """Per configuration the mean correlations of the issue's target groups on
    ``source``: global (gain, gamma, dimming with noise: the least of the
    three), lamp (the least of the lamp cases) and the time ratio."""
    default = next((c for c in outcome.configs if c.startswith("absolute, m3+eq, T100, axes")), None)
    t0 = outcome.seconds.get(default, float("nan")) if default else float("nan")
    out = {}
    for c in outcome.configs:
        def m(p):
            cell = outcome.cells.get((source, c, p))
            return _mean(cell.corr) if cell else None
        glob = [m(p) for p in ("gain", "gamma", "dim_noise")]
        lamp = [m(p) for p in ("lamp1.5", "lamp2.2", "lamp2.2_noclip")]
        if any(v is None for v in glob + lamp):
            continue
        stays = [_mean(outcome.cells[(source, c, p)].stays) for p in PERTURBATIONS if (source, c, p) in outcome.cells]
        stays = [v for v in stays if v is not None]
        s = outcome.seconds.get(c, float("nan"))
        out[c] = dict(glob=min(glob), lamp=min(lamp), roi=_mean(stays),
                      ratio=s / t0 if c != PEER and t0 > 0 else float("nan"))
    return out


def report(outcome: Outcome, elapsed: float, quick: bool = False) -> str:
    """docs/ILLUMINATION.md: set-up, definitions, one table per source, the targets."""
    perts = list(PERTURBATIONS)
    lines = ["# Illumination benchmark", "",
             f"Generated by `dpsym evaluate --illumination{' --quick' if quick else ''}` on {platform.machine()}, "
             f"{os.cpu_count()} cores, CPython {platform.python_version()}, in {elapsed:.0f} s "
             "(issue 12; the machinery is `dpsym/evaluate/illumination.py`). Nothing here is asserted by a test.", ""]
    lines += ["Sources (grey panoramas, " f"{PANO_W}x{PANO_H}, unwarped without median or equalisation):", ""]
    lines += [f"- `{k}`: {v}" for k, v in outcome.sources.items()]
    lines += ["", "Lighting changes, each applied to the panorama (values as float64, then `floor(v + 0.5)` "
              "clipped to 0..255, as a camera rounds and saturates):", ""]
    lines += [f"- *{PERTURBATIONS[k][0]}* (`{k}`): {PERTURBATIONS[k][1]}" for k in perts]
    lines += ["", f"The lamp multiplies by `1 + (p - 1) exp(-(dx^2 + dy^2) / (2 s^2))`, s = {LAMP_SIGMA:g} px, "
              "centred at column W/4 (bearing -90) and the middle row, dx circular; the noise is seeded per frame "
              "and change.", "",
              "Configuration = matching cost, pre-processing of the panorama (`m3`/`m5`: median 3/5; `eq`: global "
              "equalisation, the paper; `clahe`: `equalization: clahe`, clip 2, 8x8 tiles; `none`), DPS threshold "
              "(`T100`: the default; `40 sigma`: `noise_threshold` factor 40, minimum 10; log and normalized: "
              "`T0.2`/`T0.3` natural-log units, times `log_scale`; `sat`: `end_at_saturation` at 255; census: "
              "`T8`/`T16` differing bits) and signature kind "
              "(`axes`: the paper's; `symmetry`: column sums of S; `symmetry_above 8`: of max(S - 8, 0)). The other "
              "DPS, axes and hysteresis parameters are the `PipelineParams` defaults (band 2, max radius 64, wrap; "
              "hysteresis 8/16). The peer: column means of `cv2.equalizeHist(panorama)`.", "",
              "Cells: the Pearson correlation of the clean and the changed frame's signatures, mean over the frames; "
              "in brackets the percentage of compared frames (all but the first, whose clean signature is the "
              "motion reference; frames equal to the reference left out) whose ROI (argmax of "
              f"`(reference - s)^2`, width {ROI_WIDTH}) on the changed frame stays within {ROI_WIDTH // 2} columns "
              "of the ROI on the clean frame. *ms/frame*: pre-processing plus `SignaturePipeline.signature` on "
              f"the first {TIMING_FRAMES} clean panoramas of the first source, the configurations taking turns, "
              f"median of {TIMING_ROUNDS} rounds (wall clock on a shared machine: compare the ratios).", ""]
    for n in outcome.notes:
        lines += [f"*Note*: {n}", ""]
    for s, desc in outcome.sources.items():
        lines += [f"## {s}", "", desc + ".", "", table(outcome, s, perts), ""]
    src = "video" if "video" in outcome.sources else next(iter(outcome.sources), None)
    if src is not None:
        summ = summary(outcome, src)
        lines += ["## Targets", "",
                  f"On `{src}`: per configuration the least mean correlation under gain, gamma and dimming with noise "
                  "(target >= 0.95), the least under the three lamps (target >= 0.8, and ahead of the peer's), the "
                  "percentage of ROIs that stay, mean over the seven changes (no worse than the default's), and "
                  "the time relative to the default (target <= 1.5x). The eight best by global + lamp, the default "
                  "and the peer.", ""]
        peer_lamp = summ.get(PEER, {}).get("lamp", float("nan"))
        ranked = sorted(((v["glob"] + v["lamp"], c, v) for c, v in summ.items() if c != PEER), reverse=True)
        default = next((c for c in summ if c.startswith("absolute, m3+eq, T100, axes")), None)
        roi0 = summ[default]["roi"] if default else None

        def pct(v):
            return "-" if v is None else f"{100 * v:.0f}"
        lines += ["| configuration | global (min) | lamp (min) | ROI stays % | vs default | targets met |",
                  "|---|---|---|---|---|---|"]
        shown = [c for _, c, _ in ranked[:8]] + ([default] if default and default not in [c for _, c, _ in
                                                                                            ranked[:8]] else [])
        for c in shown:
            v = summ[c]
            ok = (v["glob"] >= 0.95 and v["lamp"] >= 0.8 and v["lamp"] > peer_lamp and v["ratio"] <= 1.5
                  and (roi0 is None or v["roi"] is None or v["roi"] >= roi0))
            lines.append(f"| {c} | {v['glob']:.2f} | {v['lamp']:.2f} | {pct(v['roi'])} | {v['ratio']:.2f}x | "
                         f"{'yes' if ok else 'no'} |")
        if PEER in summ:
            lines.append(f"| {PEER} | {summ[PEER]['glob']:.2f} | {peer_lamp:.2f} | {pct(summ[PEER]['roi'])} | - | - |")
        lines.append("")
    return "\n".join(lines)


def main(frames: int = 16, quick: bool = False, video: Optional[str] = None, output: Optional[str] = None,
         progress_factory=None) -> str:
    """The whole benchmark; returns the report (and writes it to ``output``).
    ``progress_factory(total, desc)`` gives an object with update(k) and close()."""
    t0 = time.perf_counter()
    notes: list = []
    costs = available_costs()
    missing = [c for c in THRESHOLDS if c not in costs]
    if missing:
        notes.append(f"this build of dpsym has no matching cost {', '.join(missing)} (`SymmetryParams.cost`): "
                     "only the absolute cost is measured")
    if quick:
        frames = min(frames, 3)
    sources = load_sources(frames, video, notes)
    configs = configurations(costs, quick=quick)
    bar = progress_factory(total_steps(sources, configs), "illumination") if progress_factory else None
    try:
        outcome = run(sources, configs, progress=bar.update if bar else None, notes=notes)
    finally:
        if bar is not None:
            bar.close()
    text = report(outcome, time.perf_counter() - t0, quick=quick)
    if output:
        write_text(output, text)
    return text
