"""``dpsym map build | locate | evaluate``: place maps from recordings, the
place and heading of every frame, and the evaluation on simulated routes.

    dpsym map build run1.mp4 run2.mp4 -o map.yml --poses p1.csv --poses p2.csv -j 2
    dpsym map locate query.mp4 --map map.yml -o located.csv --truth truth.csv
    dpsym map evaluate -o docs/LOCALISATION.md

The jobs are :mod:`dpsym.localisation` (build, locate) and
:mod:`dpsym.evaluate.localisation`; this module reads the flags, shows
progress and reports.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from typing import Optional

import numpy as np

from .. import LocalisationParams, PlaceMap
from ..evaluate import localisation as loc_eval
from ..frames import CsvSink, open_frames
from ..localisation import (LOCATE_COLUMNS, TRUTH_COLUMNS, RecordingSpec, build_map, locate_recording, read_poses,
                            run_recordings)
from ..simulate.routes import CONDITIONS
from .errors import Invocation, UsageError
from .options import common, front_end_options, front_end_spec, need_file, need_folder, params_options, \
    pipeline_params, read_file, worker_front_end, workers, workers_options

NAME = "map"
SUMMARY = "place maps: build from recordings, locate frames (place and heading), evaluate on simulated routes"


def _localisation_params(a, base: Optional[LocalisationParams] = None) -> LocalisationParams:
    p = base.copy() if base is not None else LocalisationParams()
    for flag, name in (("descriptor", "descriptor"), ("bands", "bands"), ("coefficients", "fourier_coefficients"),
                       ("candidates", "candidates")):
        v = getattr(a, flag, None)
        if v is not None:
            setattr(p, name, v)
    p.validate()
    return p


def build(a, inv: Invocation) -> int:
    need_folder(a.output, "-o")
    for flag in ("poses", "labels"):
        got = getattr(a, flag) or []
        if got and len(got) != len(a.inputs):
            raise UsageError(f"--{flag} is given {len(got)} time(s) for {len(a.inputs)} input(s): give it once per "
                             f"input, in the same order")
        for p in got:
            need_file(p, f"--{flag}")
    if a.poses and a.labels:
        raise UsageError("give --poses (which may have a label column) or --labels, not both")
    if a.every < 1:
        raise UsageError(f"--every must be at least 1, got {a.every}")
    jobs = workers(a, len(a.inputs))
    pp, _ = pipeline_params(a)
    lp = _localisation_params(a)
    front_end_spec(a, default_polar=True)  # the flags checked here, once
    annotations = []
    for p in (a.poses or a.labels or []):
        annotations.append(read_file(read_poses, p, f"--{'poses' if a.poses else 'labels'}"))
    total: Optional[int] = 0
    for path in a.inputs:
        with open_frames(path, limit=a.limit) as src:  # every input opens before any work starts
            total = total + src.count if (src.count is not None and total is not None) else None
    worker_fe = worker_front_end(a)
    specs = [RecordingSpec(path, worker_fe, pp, lp, a.every, a.limit) for path in a.inputs]
    prog = inv.progress(total, "map build", a.quiet)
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


def locate(a, inv: Invocation) -> int:
    need_file(a.map, "--map")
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
        truth = read_file(read_poses, a.truth, "--truth")
    pp, _ = pipeline_params(a)
    fes = front_end_spec(a, default_polar=True)
    src = open_frames(a.input, limit=a.limit, grey=fes.kind is None)
    cols = LOCATE_COLUMNS + (TRUTH_COLUMNS if truth is not None else [])
    sink = CsvSink(a.output, cols)
    prog = inv.progress(src.count, "map locate", a.quiet)
    try:
        rows = locate_recording(m, src, fes, pp, k=a.k, truth=truth, sink=sink, progress=prog.update)
    finally:
        prog.close()
        sink.close()
    n = len(rows)
    scored = [r for r in rows if truth is not None and r.get("hit") is not None]
    hits = sum(r["hit"] for r in scored)
    hits_k = sum(r["hit_k"] for r in scored)
    herr = [r["heading_error"] for r in scored if r["hit"] and r["heading_error"] is not None]
    if not a.quiet:
        s = f"map locate: {n} frame(s) against {len(m)} places -> {a.output}"
        if truth is not None and n:
            s += f"; recall@1 {hits / n:.0%}, recall@{a.k} {hits_k / n:.0%}"
            if herr:
                s += f", median heading error {float(np.median(herr)):.2f} deg"
        print(s, file=sys.stderr)
    return 0


def evaluate(a, inv: Invocation) -> int:
    conds = a.conditions.split(",") if a.conditions else None
    bad = [c for c in (conds or []) if c not in CONDITIONS]
    if bad:
        raise UsageError(f"dpsym map evaluate: unknown condition(s) {', '.join(bad)}; one of {', '.join(CONDITIONS)}")
    if a.places < 2:
        raise UsageError(f"--places must be at least 2, got {a.places}")
    if a.output:
        need_folder(a.output, "-o")
    t0 = time.perf_counter()
    prog = inv.progress(a.places, "map evaluate (places)", a.quiet)
    try:
        res = loc_eval.evaluate(a.places, a.seed, conds, jobs=a.jobs or 2, progress=prog.update)
    finally:
        prog.close()
    timing = loc_eval.time_queries(sizes=(100, a.timing_places))
    text = loc_eval.report(res, timing, time.perf_counter() - t0,
                  f"`{platform.machine()}` ({os.cpu_count()} cores, shared)")
    if a.output:
        with open(a.output, "w", encoding="utf-8") as f:
            f.write(text)
    if not a.quiet:
        print(text)
    return 0


def add_parser(sub) -> None:
    """``dpsym map build | locate | evaluate``."""
    p = sub.add_parser(NAME, help=SUMMARY,
                       description="Localisation by place descriptors of the panoramas (docs/localisation.md).")
    msub = p.add_subparsers(dest="map_command", metavar="MAP_COMMAND", parser_class=sub._parser_class)
    def usage(a, inv: Invocation) -> int:  # `dpsym map` alone, as `dpsym` alone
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
    workers_options(q)
    desc_options(q, True)
    params_options(q, motion=False)
    front_end_options(q, default_polar=True, panorama_flag=True)
    common(q)
    q.set_defaults(func=build)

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
    q.set_defaults(func=locate)

    q = msub.add_parser("evaluate", help="the localisation evaluation on a simulated route",
                        description="Renders a route through rooms and corridors (dpsym.simulate.routes), builds a map of "
                                    "every descriptor from the mapping run and locates the revisits of every "
                                    "lighting condition; times queries against maps of synthetic descriptors. "
                                    "Writes the report (docs/LOCALISATION.md).")
    q.add_argument("-o", "--output", metavar="MD", help="write the report (Markdown) here")
    q.add_argument("--places", type=int, default=40, help="places of the route (default 40)")
    q.add_argument("--seed", type=int, default=0, help="route seed (default 0)")
    q.add_argument("--conditions", help="comma-separated revisit conditions (default: all of dpsym.simulate.routes.CONDITIONS)")
    q.add_argument("--timing-places", type=int, default=10000, help="the large synthetic map (default 10000)")
    q.add_argument("-j", "--jobs", type=int, help="worker processes rendering places (default 2)")
    q.add_argument("--quiet", "-q", action="store_true", help="no progress and no report on stdout")
    q.set_defaults(func=evaluate)
