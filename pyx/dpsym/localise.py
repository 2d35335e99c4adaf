"""The place-map jobs of the command line (``dpsym map build``, ``map
locate``, ``map evaluate``) and the localisation evaluation
(docs/localisation.md).

A recording (video, image folder or image) becomes one descriptor per frame
(:func:`describe_recording`: front end, signature pipeline,
:func:`dpsym.place_descriptor`); ``build`` merges the recordings in input
order into a :class:`dpsym.PlaceMap`. Recordings are described inline, in
local worker processes (``jobs``) or as tasks on a Dask distributed cluster
(``scheduler``): the same function on the same input, so the map is the same.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from typing import Any, Callable, Optional, Sequence

import multiprocessing

import numpy as np

from . import LocalisationParams, PipelineParams, PlaceMap, SignaturePipeline, place_descriptor

__all__ = ["descriptor_source", "describe_panorama", "describe_recording", "read_poses", "run_recordings",
           "build_map", "locate_rows", "evaluate", "report", "time_queries", "EVAL_DESCRIPTORS", "LOCATE_COLUMNS"]

LOCATE_COLUMNS = ["frame", "time", "place", "label", "score", "shift", "heading", "place_x", "place_y",
                  "place_heading", "heading_estimate"]
TRUTH_COLUMNS = ["truth_label", "truth_x", "truth_y", "truth_heading", "hit", "hit_k", "position_error",
                 "heading_error"]


# ------------------------------------------------------------------ descriptors

def descriptor_source(result, params: LocalisationParams) -> np.ndarray:
    """The image a descriptor is built from: H (axes), S (symmetry) or the
    grey panorama (column_means, fourier) of a :class:`dpsym.PipelineResult`."""
    if params.descriptor == "axes":
        return result.hysteresis
    if params.descriptor == "symmetry":
        return result.symmetry
    pano = result.panorama
    if pano.ndim == 3:
        import cv2
        pano = cv2.cvtColor(pano, cv2.COLOR_BGR2GRAY)
    return pano


def describe_panorama(pipeline: SignaturePipeline, panorama: np.ndarray,
                      params: Sequence[LocalisationParams]) -> list[np.ndarray]:
    """One descriptor per parameter set of one panorama (the pipeline runs once)."""
    res = pipeline.compute(panorama)
    return [place_descriptor(descriptor_source(res, p), p) for p in params]


@dataclass
class RecordingSpec:
    """What a worker needs to describe one recording (all picklable)."""
    path: str
    front_end: dict            # the front-end flags of the command line (argparse names)
    pipeline: PipelineParams
    localisation: LocalisationParams
    every: int = 1
    limit: Optional[int] = None


@dataclass
class Described:
    """A recording's descriptors (n, bands, W) and their frame indices and times."""
    name: str
    descriptors: np.ndarray
    frames: list = field(default_factory=list)
    times: list = field(default_factory=list)


def describe_recording(spec: RecordingSpec, progress: Optional[Callable[[int], None]] = None) -> Described:
    """Every ``every``-th frame of a recording described (a task of
    ``map build``: the same in this process, a worker process or on Dask)."""
    from .cli import _FrontEndChoice  # the flags' meaning is the command line's
    from .frames import open_frames
    fes = _FrontEndChoice(argparse.Namespace(**spec.front_end), default_polar=True)
    src = open_frames(spec.path, limit=spec.limit, grey=fes.kind is None)
    pipe, fe = None, None
    out, frames, times = [], [], []
    with src:
        for i, t, frame in src:
            if pipe is None:
                fe = fes.build(frame)
                pipe = SignaturePipeline(spec.pipeline)
            if i % spec.every == 0:
                pano = fe(frame) if fe is not None else frame
                out.append(describe_panorama(pipe, pano, [spec.localisation])[0])
                frames.append(i)
                times.append(t)
            if progress is not None:
                progress(1)
    if not out:
        raise ValueError(f"{spec.path}: no frames")
    return Described(spec.path, np.stack(out), frames, times)


def _describe_quietly(spec: RecordingSpec) -> Described:
    return describe_recording(spec)


def run_recordings(specs: Sequence[RecordingSpec], jobs: int = 1, scheduler: Optional[str] = None,
                   progress: Optional[Callable[[int], None]] = None) -> list[Described]:
    """Every recording described, in input order: inline (one recording or
    ``jobs`` 1), in ``jobs`` local worker processes, or on the Dask
    distributed scheduler at ``scheduler`` (each recording a task).
    ``progress(n)`` is told the frames done (per recording when parallel)."""
    if scheduler is not None:
        try:
            from dask.distributed import Client
        except ImportError:
            raise RuntimeError("--scheduler needs Dask distributed: pip install 'dpsym[dask]'") from None
        with Client(scheduler) as client:
            futures = client.map(_describe_quietly, list(specs), pure=False)
            index = {f.key: k for k, f in enumerate(futures)}
            out: list = [None] * len(futures)
            from dask.distributed import as_completed as dask_completed
            for fut in dask_completed(futures):
                d = fut.result()
                out[index[fut.key]] = d
                if progress is not None:
                    progress(len(d.frames) * specs[0].every)
            return out
    if jobs <= 1 or len(specs) <= 1:
        return [describe_recording(s, progress) for s in specs]
    ctx = multiprocessing.get_context("spawn")  # no fork of a process that may hold OpenCV's threads
    with ProcessPoolExecutor(max_workers=min(jobs, len(specs)), mp_context=ctx) as pool:
        futs = {pool.submit(_describe_quietly, s): k for k, s in enumerate(specs)}
        res: list = [None] * len(specs)
        for f in as_completed(futs):
            d = f.result()
            res[futs[f]] = d
            if progress is not None:
                progress(len(d.frames) * specs[0].every)
        return res


# ------------------------------------------------------------------ poses and labels

def read_poses(path: str) -> dict[int, dict]:
    """A poses or labels CSV by frame: columns ``frame`` and any of
    ``label``, ``x``, ``y``, ``heading`` (a pose needs all three)."""
    rows: dict[int, dict] = {}
    with open(path, newline="", encoding="utf-8") as f:
        r = csv.DictReader(f)
        if r.fieldnames is None or "frame" not in r.fieldnames:
            raise ValueError(f"{path}: expected a CSV with a 'frame' column")
        has_pose = all(c in r.fieldnames for c in ("x", "y", "heading"))
        if not has_pose and "label" not in r.fieldnames:
            raise ValueError(f"{path}: expected the columns label, or x, y and heading")
        for n, row in enumerate(r, start=2):
            try:
                i = int(row["frame"])
                e: dict = {}
                if has_pose and row.get("x") not in (None, ""):
                    e["pose"] = (float(row["x"]), float(row["y"]), float(row["heading"]))
                if row.get("label"):
                    e["label"] = row["label"]
            except ValueError as ex:
                raise ValueError(f"{path} line {n}: {ex}") from None
            rows[i] = e
    return rows


def build_map(described: Sequence[Described], params: LocalisationParams,
              annotations: Sequence[Optional[dict]] = ()) -> PlaceMap:
    """The map of the recordings, in input order: label from the
    annotation's ``label`` (else ``<name>:<frame>``), its pose when given."""
    m = PlaceMap(params)
    for k, d in enumerate(described):
        ann = annotations[k] if k < len(annotations) else None
        stem = os.path.splitext(os.path.basename(os.path.normpath(d.name)))[0] or "input"
        for desc, i in zip(d.descriptors, d.frames):
            a = (ann or {}).get(i, {})
            m.add(desc, a.get("label", f"{stem}:{i}"), a.get("pose"))
    return m


# ------------------------------------------------------------------ locate

def _wrap(h: float) -> float:
    return (h + 180.0) % 360.0 - 180.0


def locate_rows(m: PlaceMap, descriptor: np.ndarray, frame: int, t, k: int,
                truth: Optional[dict]) -> dict:
    """One CSV row of ``map locate``: the best place, and the truth columns
    when ``truth`` (this frame's row of the truth CSV, possibly empty) is given."""
    matches = m.locate(descriptor, k)
    b = matches[0]
    est = _wrap(b.pose.heading + b.heading) if b.pose is not None else None
    row = {"frame": frame, "time": t, "place": b.index, "label": b.label, "score": round(b.score, 6),
           "shift": round(b.shift, 4), "heading": round(b.heading, 4),
           "place_x": b.pose.x if b.pose else None, "place_y": b.pose.y if b.pose else None,
           "place_heading": b.pose.heading if b.pose else None,
           "heading_estimate": round(est, 4) if est is not None else None}
    if truth is not None:
        lab = truth.get("label")
        pose = truth.get("pose")
        row["truth_label"] = lab
        row["truth_x"], row["truth_y"], row["truth_heading"] = pose if pose else (None, None, None)
        row["hit"] = int(b.label == lab) if lab is not None else None
        row["hit_k"] = int(any(x.label == lab for x in matches)) if lab is not None else None
        row["position_error"] = (round(math.hypot(b.pose.x - pose[0], b.pose.y - pose[1]), 4)
                                 if pose and b.pose else None)
        row["heading_error"] = round(abs(_wrap(est - pose[2])), 4) if pose and est is not None else None
    return row


# ------------------------------------------------------------------ evaluation

# (name, parameters): the descriptors run side by side
EVAL_DESCRIPTORS: list[tuple[str, dict]] = [
    ("axes (paper)", dict(descriptor="axes", bands=1)),
    ("axes, 4 bands", dict(descriptor="axes", bands=4)),
    ("symmetry S", dict(descriptor="symmetry", bands=1)),
    ("symmetry S, 4 bands", dict(descriptor="symmetry", bands=4)),
    ("column means", dict(descriptor="column_means", bands=1)),
    ("column means, 4 bands", dict(descriptor="column_means", bands=4)),
    ("Fourier", dict(descriptor="fourier", bands=1)),
    ("Fourier, 4 bands", dict(descriptor="fourier", bands=4)),
]


def _eval_place(args) -> list:
    """A worker's share of the evaluation: place `index`'s descriptors
    (every configuration) in every run, with the visits' truth."""
    route, index, runs, width = args
    fe = route.front_end(width)
    pipe = SignaturePipeline()
    params = [LocalisationParams(**kw) for _, kw in EVAL_DESCRIPTORS]
    out = []
    for v, frame in route.place_visits(index, runs):
        out.append((v.condition, v.heading, describe_panorama(pipe, fe(frame), params)))
    return out


def evaluate(places: int = 40, seed: int = 0, conditions: Optional[Sequence[str]] = None, jobs: int = 2,
             width: int = 720, progress: Optional[Callable[[int], None]] = None) -> dict:
    """The route experiment: a map of ``places`` places, every revisit
    condition located against it with every descriptor of
    :data:`EVAL_DESCRIPTORS`. Returns the metrics per condition and descriptor."""
    from .simulate.routes import CONDITIONS, Route
    conds = list(conditions) if conditions is not None else list(CONDITIONS)
    route = Route.generate(places=places, seed=seed)
    runs = [("map", 0)] + [(c, seed + 1 + k) for k, c in enumerate(conds)]
    tasks = [(route, i, runs, width) for i in range(len(route.places))]
    t0 = time.perf_counter()
    if jobs > 1:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
            per_place = []
            for r in pool.map(_eval_place, tasks):
                per_place.append(r)
                if progress:
                    progress(1)
    else:
        per_place = []
        for t in tasks:
            per_place.append(_eval_place(t))
            if progress:
                progress(1)
    render_s = time.perf_counter() - t0
    results: dict = {"places": len(route.places), "areas": len({p.area for p in route.places}), "seed": seed,
                     "conditions": conds, "render_s": render_s, "width": width, "metrics": {}}
    for j, (name, kw) in enumerate(EVAL_DESCRIPTORS):
        m = PlaceMap(LocalisationParams(**kw))
        for i, visits in enumerate(per_place):
            m.add(visits[0][2][j], route.places[i].label, (route.places[i].x, route.places[i].y, 0.0))
        for c_i, c in enumerate(conds):
            hits1 = hits5 = 0
            herr, ms = [], []
            for i, visits in enumerate(per_place):
                _, heading, descs = visits[1 + c_i]
                t1 = time.perf_counter()
                got = m.locate(descs[j], 5)
                ms.append((time.perf_counter() - t1) * 1e3)
                hits1 += got[0].index == i
                hits5 += any(g.index == i for g in got)
                if got[0].index == i:
                    herr.append(abs(_wrap(got[0].heading - heading)))
            n = len(per_place)
            results["metrics"][(c, name)] = {
                "recall1": hits1 / n, "recall5": hits5 / n,
                "heading_median": float(np.median(herr)) if herr else float("nan"),
                "heading_p90": float(np.percentile(herr, 90)) if herr else float("nan"),
                "ms": float(np.median(ms))}
    return results


def _synthetic(rng, n: int, bands: int, W: int) -> np.ndarray:
    """n synthetic descriptors like the route's axes signatures: 20 to 60
    spikes of random height per band, each 1 to 3 columns wide, over a small
    smooth background."""
    x = np.arange(W)
    out = np.empty((n, bands, W))
    for i in range(n):
        for b in range(bands):
            d = np.zeros(W)
            k = int(rng.integers(20, 61))
            np.add.at(d, rng.integers(0, W, k), rng.uniform(10, 300, k))
            d = d + np.roll(d, 1) * rng.uniform(0, 1) + np.roll(d, -1) * rng.uniform(0, 1)
            out[i, b] = d + 20 * (1 + np.cos(2 * np.pi * x / W + rng.uniform(0, 2 * np.pi)))
    return out


def time_queries(sizes: Sequence[int] = (100, 10000), width: int = 720, queries: int = 50,
                 seed: int = 0) -> dict:
    """ms per query (median of ``queries`` locate(k=5) calls) against maps of
    synthetic descriptors of every configuration; and whether the coarse
    ranking found the rolled place."""
    rng = np.random.default_rng(seed)
    out: dict = {}
    pool = {b: _synthetic(rng, max(sizes), b, width) for b in (1, 4)}
    for name, kw in EVAL_DESCRIPTORS:
        p = LocalisationParams(**kw)
        for n in sizes:
            m = PlaceMap(p)
            for d in pool[p.bands][:n]:
                m.add(d, "s")
            ms, found = [], 0
            for q in range(queries):
                i = int(rng.integers(n))
                d = np.roll(pool[p.bands][i], int(rng.integers(width)), axis=1)
                d = d + rng.normal(0, 5.0, d.shape)
                t0 = time.perf_counter()
                got = m.locate(d, 5)
                ms.append((time.perf_counter() - t0) * 1e3)
                found += got[0].index == i
            out[(name, n)] = {"ms": float(np.median(ms)), "p90": float(np.percentile(ms, 90)),
                              "found": found / queries}
    return out


def report(results: dict, timing: dict, elapsed: float, machine: str) -> str:
    """docs/LOCALISATION.md: the tables and what they say."""
    conds = results["conditions"]
    names = [n for n, _ in EVAL_DESCRIPTORS]
    W = results["width"]
    M = results["metrics"]
    L = ["# Localisation evaluation", "",
         f"Written by `make evaluate-localisation` (`dpsym map evaluate`) in {elapsed:.0f} s on {machine}. "
         f"A simulated route (`dpsym.routes`, seed {results['seed']}) of {results['places']} places about 1 m "
         f"apart through {results['areas']} rooms and corridors; the map is the mapping run (heading 0, constant "
         f"light); each revisit sees every place once more under one lighting condition and at a heading drawn "
         f"uniformly in [-180, 180). Panoramas {W} columns wide ({360 / W:g} degrees per column) from the "
         f"simulator's calibrated front end; default pipeline parameters. Recall@k: the true place among the "
         f"k best (a neighbouring place 1 m away counts as a miss); heading error: |estimated - true| of the "
         f"relative heading, degrees, over the recall@1 hits. See docs/localisation.md for the definitions.", ""]
    for title, key, fmt in (("Recall@1", "recall1", "{:.0%}"), ("Recall@5", "recall5", "{:.0%}"),
                            ("Median heading error (degrees)", "heading_median", "{:.2f}"),
                            ("90th-percentile heading error (degrees)", "heading_p90", "{:.2f}")):
        L += [f"## {title}", "", "| condition | " + " | ".join(names) + " |",
              "|---|" + "---:|" * len(names)]
        for c in conds:
            cells = []
            vals = [M[(c, n)][key] for n in names]
            for v in vals:
                cells.append("n/a" if v != v else fmt.format(v))
            L.append(f"| {c} | " + " | ".join(cells) + " |")
        L.append("")
    L += ["## Query time", "",
          f"ms per query (`locate`, k = 5; median over the route's queries, and of 50 queries against maps of "
          f"synthetic descriptors of width {W}: 20 to 60 spikes per band like the axes signatures, the query a "
          f"rolled copy with noise). "
          f"Correlation descriptors: the spectral bound ranks every place, the best `candidates` = 64 get the "
          f"full circular correlation. 'found': the rolled place ranked first.", "",
          "| descriptor | route map (" + str(results["places"]) + " places) | " +
          " | ".join(f"{n} places (found)" for n in sorted({k[1] for k in timing})) + " |",
          "|---|---:|" + "---:|" * len({k[1] for k in timing})]
    for n in names:
        route_ms = float(np.median([M[(c, n)]["ms"] for c in conds]))
        cells = [f"{timing[(n, s)]['ms']:.2f} ({timing[(n, s)]['found']:.0%})" for s in sorted({k[1] for k in timing})]
        L.append(f"| {n} | {route_ms:.2f} | " + " | ".join(cells) + " |")
    L += ["", f"Rendering and describing the route ({results['places']} places x {len(conds) + 1} runs): "
          f"{results['render_s']:.0f} s.", ""]
    L += _targets(results, timing)
    return "\n".join(L)


def _targets(results: dict, timing: dict) -> list[str]:
    """The issue's targets, checked against these numbers (the text follows them)."""
    M, conds, W = results["metrics"], results["conditions"], results["width"]
    column = 360.0 / W
    lighting = [c for c in conds if c not in ("same", "people")]
    sym = [n for n, kw in EVAL_DESCRIPTORS if kw["descriptor"] in ("axes", "symmetry")]
    means = {kw["bands"]: n for n, kw in EVAL_DESCRIPTORS if kw["descriptor"] == "column_means"}
    fourier = {kw["bands"]: n for n, kw in EVAL_DESCRIPTORS if kw["descriptor"] == "fourier"}
    bands = {n: kw["bands"] for n, kw in EVAL_DESCRIPTORS}
    r1 = lambda c, n: M[(c, n)]["recall1"]
    pct = lambda v: f"{v:.0%}"
    L = ["## Targets", ""]
    if lighting:
        # the strongest changes: those where column means of one band do worst
        strongest = sorted(lighting, key=lambda c: r1(c, means[1]))[:2]
        L.append(f"- Recall@1 >= 95 % under every lighting change ({', '.join(lighting)}):")
        for n in sym:
            worst = min(lighting, key=lambda c: r1(c, n))
            ok = r1(worst, n) >= 0.95
            L.append(f"  {n}: {'met' if ok else 'not met'} (lowest {pct(r1(worst, n))}, {worst}).")
        L.append(f"- At least 20 points above grey-level column means of the same bands under the strongest "
                 f"changes ({', '.join(strongest)}, where column means do worst):")
        for n in sym:
            gaps = [r1(c, n) - r1(c, means[bands[n]]) for c in strongest]
            L.append(f"  {n}: {'met' if min(gaps) >= 0.2 else 'not met'} ("
                     + ", ".join(f"{c} {pct(r1(c, n))} vs {pct(r1(c, means[bands[n]]))}" for c in strongest) + ").")
    hm = lambda n: [M[(c, n)]["heading_median"] for c in conds if M[(c, n)]["heading_median"] == M[(c, n)]["heading_median"]]
    worst_h = {n: max(hm(n), default=float("nan")) for n in sym}
    L.append(f"- Median heading error at most one column ({column:g} degrees) under every condition: "
             + "; ".join(f"{n} {'met' if v <= column else 'not met'} (largest {v:.2f})" if v == v
                         else f"{n} not met (no place found)" for n, v in worst_h.items())
             + ".")
    big = max(k[1] for k in timing)
    slow = max(timing[(n, big)]["ms"] for n, _ in EVAL_DESCRIPTORS)
    L.append(f"- A query against {big} places in under 10 ms: {'met' if slow < 10 else 'not met'} for every "
             f"descriptor (the slowest median {slow:.2f} ms).")
    L += ["", "Where the Fourier signature wins or ties (recall@1 at least that of every symmetry descriptor of the "
          "same bands):"]
    wins = []
    for b, fn in fourier.items():
        same = [n for n in sym if bands[n] == b]
        for c in conds:
            if all(r1(c, fn) >= r1(c, n) for n in same):
                wins.append(f"{fn} under {c} ({pct(r1(c, fn))} vs " + ", ".join(f"{n} {pct(r1(c, n))}" for n in same)
                            + ")")
    L += [f"- {w}" for w in wins] or ["- nowhere"]
    fh = [v for n in fourier.values() for v in hm(n)]
    sh = [v for n in sym for v in hm(n)]
    if fh and sh:
        L += ["", f"It is cheaper to query (no correlation: K magnitudes per band). Its heading, from the phase of the "
              f"first harmonic, has a median error of {min(fh):.2f} to {max(fh):.2f} degrees over the conditions, "
              f"the symmetry descriptors' {min(sh):.2f} to {max(sh):.2f} degrees (circular correlation)."]
    L.append("")
    return L


# ------------------------------------------------------------------ the command line (dpsym map ...)

def _front_end_flags(a) -> dict:
    """The front-end flags of the command line, as a plain dict for the workers."""
    keys = ("front_end", "hyperbolic", "omnidir", "annulus", "polar", "panorama", "centre", "width", "height",
            "min_elevation", "max_elevation", "inner")
    d = {k: getattr(a, k, None) for k in keys}
    d["polar"] = bool(d["polar"])
    d["panorama"] = bool(d["panorama"])
    d["write_front_end"] = None
    return d


def _localisation_params(a, base: Optional[LocalisationParams] = None) -> LocalisationParams:
    p = base.copy() if base is not None else LocalisationParams()
    for flag, name in (("descriptor", "descriptor"), ("bands", "bands"), ("coefficients", "fourier_coefficients"),
                       ("candidates", "candidates")):
        v = getattr(a, flag, None)
        if v is not None:
            setattr(p, name, v)
    p.validate()
    return p


def cmd_map_build(a) -> int:
    import sys
    from .cli import Progress, UsageError, _FrontEndChoice, _need_file, _need_folder, _pipeline_params
    from .frames import open_frames
    _need_folder(a.output, "-o")
    for flag in ("poses", "labels"):
        got = getattr(a, flag) or []
        if got and len(got) != len(a.inputs):
            raise UsageError(f"--{flag} is given {len(got)} time(s) for {len(a.inputs)} input(s): give it once per "
                             f"input, in the same order")
        for p in got:
            _need_file(p, f"--{flag}")
    if a.poses and a.labels:
        raise UsageError("give --poses (which may have a label column) or --labels, not both")
    if a.every < 1:
        raise UsageError(f"--every must be at least 1, got {a.every}")
    if a.jobs is not None and a.jobs < 1:
        raise UsageError(f"-j must be at least 1, got {a.jobs}")
    if a.scheduler is not None:
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            raise UsageError("--scheduler needs Dask distributed: pip install 'dpsym[dask]'") from None
    pp, _ = _pipeline_params(a)
    lp = _localisation_params(a)
    _FrontEndChoice(a, default_polar=True)  # the flags checked here, once
    annotations = []
    for p in (a.poses or a.labels or []):
        try:
            annotations.append(read_poses(p))
        except (OSError, ValueError) as e:
            raise UsageError(f"--{'poses' if a.poses else 'labels'} {p}: {e}")
    total: Optional[int] = 0
    for path in a.inputs:
        with open_frames(path, limit=a.limit) as src:  # every input opens before any work starts
            total = total + src.count if (src.count is not None and total is not None) else None
    specs = [RecordingSpec(path, _front_end_flags(a), pp, lp, a.every, a.limit) for path in a.inputs]
    jobs = a.jobs if a.jobs is not None else min(len(specs), os.cpu_count() or 1)
    prog = Progress(total, "map build", a.quiet)
    t0 = time.perf_counter()
    try:
        described = run_recordings(specs, jobs=jobs, scheduler=a.scheduler, progress=prog.update)
    finally:
        prog.close()
    m = build_map(described, lp, annotations)
    m.save(a.output)
    if not a.quiet:
        how = f"Dask at {a.scheduler}" if a.scheduler else f"{min(jobs, len(specs))} process(es)"
        print(f"map build: {len(m.labels)} places of width {m.width} from {len(specs)} recording(s) ({how}, "
              f"{time.perf_counter() - t0:.1f} s) -> {a.output}", file=sys.stderr)
    return 0


def cmd_map_locate(a) -> int:
    import sys
    from .cli import Progress, UsageError, _FrontEndChoice, _need_file, _pipeline_params
    from .frames import CsvSink, open_frames
    _need_file(a.map, "--map")
    try:
        m = PlaceMap.load(a.map)
    except (RuntimeError, ValueError, TypeError) as e:
        raise UsageError(f"--map {a.map}: {' '.join(str(e).split())}")
    lp = m.params
    asked = _localisation_params(a, lp)
    if asked.descriptor != lp.descriptor or asked.bands != lp.bands:
        raise UsageError(f"--map {a.map} holds '{lp.descriptor}' descriptors of {lp.bands} band(s), not "
                         f"'{asked.descriptor}' of {asked.bands}: build the map with the descriptor to locate with")
    if len(m) == 0:
        raise UsageError(f"--map {a.map} has no places")
    if a.k < 1:
        raise UsageError(f"-k must be at least 1, got {a.k}")
    truth = None
    if a.truth:
        _need_file(a.truth, "--truth")
        try:
            truth = read_poses(a.truth)
        except (OSError, ValueError) as e:
            raise UsageError(f"--truth {a.truth}: {e}")
    pp, _ = _pipeline_params(a)
    fes = _FrontEndChoice(a, default_polar=True)
    src = open_frames(a.input, limit=a.limit, grey=fes.kind is None)
    cols = LOCATE_COLUMNS + (TRUTH_COLUMNS if truth is not None else [])
    sink = CsvSink(a.output, cols)
    prog = Progress(src.count, "map locate", a.quiet)
    pipe, fe = None, None
    hits = hits_k = n = 0
    herr: list = []
    try:
        with src:
            for i, t, frame in src:
                if pipe is None:
                    fe = fes.build(frame)
                    pipe = SignaturePipeline(pp)
                pano = fe(frame) if fe is not None else frame
                d = describe_panorama(pipe, pano, [m.params])[0]
                row = locate_rows(m, d, i, t, a.k, truth.get(i, {}) if truth is not None else None)
                sink.write(row)
                n += 1
                if truth is not None and row.get("hit") is not None:
                    hits += row["hit"]
                    hits_k += row["hit_k"]
                    if row["hit"] and row["heading_error"] is not None:
                        herr.append(row["heading_error"])
                prog.update()
    finally:
        prog.close()
        sink.close()
    if not a.quiet:
        s = f"map locate: {n} frame(s) against {len(m)} places -> {a.output}"
        if truth is not None and n:
            s += f"; recall@1 {hits / n:.0%}, recall@{a.k} {hits_k / n:.0%}"
            if herr:
                s += f", median heading error {float(np.median(herr)):.2f} deg"
        print(s, file=sys.stderr)
    return 0


def cmd_map_evaluate(a) -> int:
    import platform
    import sys
    from .cli import Progress, UsageError, _need_folder
    from .simulate.routes import CONDITIONS
    conds = a.conditions.split(",") if a.conditions else None
    bad = [c for c in (conds or []) if c not in CONDITIONS]
    if bad:
        raise UsageError(f"dpsym map evaluate: unknown condition(s) {', '.join(bad)}; one of {', '.join(CONDITIONS)}")
    if a.places < 2:
        raise UsageError(f"--places must be at least 2, got {a.places}")
    if a.output:
        _need_folder(a.output, "-o")
    t0 = time.perf_counter()
    prog = Progress(a.places, "map evaluate (places)", a.quiet)
    try:
        res = evaluate(a.places, a.seed, conds, jobs=a.jobs or 2, progress=prog.update)
    finally:
        prog.close()
    timing = time_queries(sizes=(100, a.timing_places))
    text = report(res, timing, time.perf_counter() - t0,
                  f"`{platform.machine()}` ({os.cpu_count()} cores, shared)")
    if a.output:
        with open(a.output, "w", encoding="utf-8") as f:
            f.write(text)
    if not a.quiet:
        print(text)
    return 0


def add_map_parser(sub, params_options, front_end_options, common) -> None:
    """``dpsym map build | locate | evaluate`` (called by cli.build_parser)."""
    p = sub.add_parser("map", help="place maps: build from recordings, locate frames (place and heading), "
                                   "evaluate on simulated routes",
                       description="Localisation by place descriptors of the panoramas (docs/localisation.md).")
    msub = p.add_subparsers(dest="map_command", metavar="MAP_COMMAND", parser_class=sub._parser_class)
    def usage(a) -> int:  # `dpsym map` alone, as `dpsym` alone
        import sys
        p.print_help(sys.stderr)
        return 2
    p.set_defaults(func=usage)

    def desc_options(q, defaults: bool):
        g = q.add_argument_group("descriptor" + ("" if defaults else " (as the map's; given, they must match it)"))
        g.add_argument("--descriptor", choices=["axes", "symmetry", "column_means", "fourier"],
                       help="axes: column sums of H (default); symmetry: of S; column_means, fourier: the baselines")
        g.add_argument("--bands", type=int, help="horizontal bands of the panorama (default 1)")
        if defaults:
            g.add_argument("--coefficients", type=int, help="fourier: DFT coefficients per band (default 16)")
            g.add_argument("--candidates", type=int, help="places verified by the full correlation (default 64; "
                                                          "0: all)")

    q = msub.add_parser("build", help="a place map from recordings",
                        description="Every frame (or every --every-th) of each input becomes a place: its "
                                    "descriptor, a label (from --poses or --labels, else NAME:FRAME) and a pose "
                                    "when --poses gives one. Inputs run in local worker processes (-j) or on a "
                                    "Dask cluster (--scheduler), merged in input order.")
    q.add_argument("inputs", metavar="IN", nargs="+", help="videos, image folders or images")
    q.add_argument("-o", "--output", required=True, metavar="MAP", help="the map file (.yml, .xml, .json)")
    q.add_argument("--poses", action="append", metavar="CSV",
                   help="per input (repeat in input order): frame,x,y,heading[,label]")
    q.add_argument("--labels", action="append", metavar="CSV", help="per input (repeat in input order): frame,label")
    q.add_argument("--every", type=int, default=1, metavar="N", help="every N-th frame is a place (default 1)")
    q.add_argument("-j", "--jobs", type=int, help="local worker processes (default: one per input, at most the "
                                                  "cores)")
    q.add_argument("--scheduler", metavar="ADDRESS", help="run each input as a task on this Dask distributed "
                                                          "scheduler (needs dpsym[dask])")
    desc_options(q, True)
    params_options(q, motion=False)
    front_end_options(q, default_polar=True, panorama_flag=True)
    common(q)
    q.set_defaults(func=cmd_map_build)

    q = msub.add_parser("locate", help="the place and heading of every frame of a recording",
                        description="Each frame's best place of the map: CSV columns " + ", ".join(LOCATE_COLUMNS)
                                    + "; with --truth (a poses CSV) also " + ", ".join(TRUTH_COLUMNS) + ". Give "
                                    "the front-end and parameter flags the map was built with.")
    q.add_argument("input", metavar="IN", help="video, image folder or image")
    q.add_argument("--map", required=True, metavar="MAP", help="a map file (dpsym map build)")
    q.add_argument("-o", "--output", required=True, metavar="CSV", help="CSV file, or - for stdout")
    q.add_argument("-k", type=int, default=5, help="places ranked per frame (hit_k; default 5)")
    q.add_argument("--truth", metavar="CSV", help="the true poses and labels (frame,x,y,heading,label)")
    desc_options(q, False)
    params_options(q, motion=False)
    front_end_options(q, default_polar=True, panorama_flag=True)
    common(q)
    q.set_defaults(func=cmd_map_locate)

    q = msub.add_parser("evaluate", help="the localisation evaluation on a simulated route",
                        description="Renders a route through rooms and corridors (dpsym.routes), builds a map of "
                                    "every descriptor from the mapping run and locates the revisits of every "
                                    "lighting condition; times queries against maps of synthetic descriptors. "
                                    "Writes the report (docs/LOCALISATION.md).")
    q.add_argument("-o", "--output", metavar="MD", help="write the report (Markdown) here")
    q.add_argument("--places", type=int, default=40, help="places of the route (default 40)")
    q.add_argument("--seed", type=int, default=0, help="route seed (default 0)")
    q.add_argument("--conditions", help="comma-separated revisit conditions (default: all of dpsym.routes.CONDITIONS)")
    q.add_argument("--timing-places", type=int, default=10000, help="the large synthetic map (default 10000)")
    q.add_argument("-j", "--jobs", type=int, help="worker processes rendering places (default 2)")
    q.add_argument("--quiet", "-q", action="store_true", help="no progress and no report on stdout")
    q.set_defaults(func=cmd_map_evaluate)
