"""The localisation evaluation (``dpsym map evaluate``, docs/LOCALISATION.md):
every place descriptor on a simulated route, under every revisit condition,
and query times against large maps.

    from dpsym.evaluate import localisation
    res = localisation.evaluate(places=8, conditions=["same", "dimmed"], jobs=1)
    timing = localisation.time_queries(sizes=(100,))
    print(localisation.report(res, timing, elapsed=0.0, machine="here"))

:func:`evaluate` renders a route of :mod:`dpsym.simulate.routes`, builds a
map of every configuration of :data:`EVAL_DESCRIPTORS` from the mapping run
(heading 0, constant light) and locates every revisit (one lighting
condition each, a random heading): recall@1 and @5 (the true place among
the best k) and the heading error over the recall@1 hits, per condition and
descriptor. Places render in ``jobs`` worker processes; ``progress(1)``
follows each place; ``route="corridors"`` takes the look-alike corridors
route (:data:`dpsym.simulate.routes.ROUTES`). :func:`time_queries` times
``locate`` against maps of synthetic descriptors; :func:`report` writes the
Markdown with the targets, and given a second evaluation at a held-out seed
(``report(res, timing, elapsed, machine, heldout=res2)``) its tables too and
the targets checked there for the configurations chosen at the tuning seed
(:func:`best_configuration`).

Beside the descriptors runs the field's standard of insect-inspired route
navigation, the perfect-memory rotational image difference
(:data:`PERFECT_MEMORY`, :func:`rotational_image_difference`): every
mapping panorama is kept whole as a snapshot, and a query's place is the
snapshot, and its heading the column rotation, of least RMS grey-level
difference over all snapshots and all W rotations (by FFT along the
columns). It keeps W x H values per place where the descriptors keep W per
band, and compares raw grey levels (no normalisation).
"""

from __future__ import annotations

import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Callable, Literal, Optional, Sequence

import numpy as np

from .. import LocalisationParams, PipelineParams, PlaceMap, SignaturePipeline, descriptor_rows, shift_heading
from ..angles import angle_difference
from ..intensity import grey
from ..localisation import describe_panorama, pipeline_for_width, sequence_matches
from ..sequence import SequenceMatcher
from ..simulate.routes import CONDITIONS, ROUTES, Route

__all__ = ["MULTI3", "EVAL_DESCRIPTORS", "PERFECT_MEMORY", "SEQUENCE_RUNS", "sequence_name", "RotationalImageDifference",
           "rotational_image_difference", "evaluate", "time_queries", "report", "best_configuration",
           "LIGHTING_EXCLUDED"]

#: the three-cue descriptor of the evaluation (axes, S and grey bands, 16 of each)
MULTI3 = "multi (axes + S + grey), 16 bands"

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
    ("multi (S + grey), 4 bands", dict(descriptor="multi", bands=4)),
    ("multi (axes + grey), 4 bands", dict(descriptor="multi", bands=4, symmetry_cue="axes")),
    ("column means, 16 bands", dict(descriptor="column_means", bands=16)),
    # the three cues at the weights chosen at the tuning seed 0 on a 100-place route (docs/localisation.md, "Three
    # cues"): H 0.9 x 0.9 = 0.81 of the score, S 0.09, the grey bands 0.1
    (MULTI3, dict(descriptor="multi", bands=16, symmetry_cue="both", symmetry_weight=0.9, axes_share=0.9)),
]


# the peer beside the descriptors: the snapshot and rotation of least pixel difference
PERFECT_MEMORY = "rotational image difference (perfect memory)"

# (descriptor of EVAL_DESCRIPTORS, method of dpsym.sequence): sequence matching over the revisit, in route order,
# with SequenceMatcher's defaults (not tuned on the route)
SEQUENCE_RUNS: list[tuple[str, Literal["seqslam", "viterbi"]]] = [
    ("axes, 4 bands", "seqslam"), ("axes, 4 bands", "viterbi"), ("column means, 4 bands", "seqslam"),
    ("multi (S + grey), 4 bands", "seqslam"), ("multi (axes + grey), 4 bands", "seqslam"),
    ("column means, 16 bands", "seqslam"), (MULTI3, "seqslam")]


# the revisit conditions that are not lighting changes (the targets' "every lighting change")
LIGHTING_EXCLUDED = ("same", "people", "offpath")


def sequence_name(descriptor: str, method: str) -> str:
    return f"{descriptor} + {'SeqSLAM' if method == 'seqslam' else 'Viterbi'}"


class RotationalImageDifference:
    """The perfect-memory comparison of a query panorama (H x W) with every
    one of ``snapshots`` (N x H x W, the same size): per snapshot the least
    RMS difference over the W column rotations,
    ``min_k sqrt(mean((query - roll(snapshot, k, axis=1))**2))``, and its
    rotation k in [0, W) (the first of equal ones), as two arrays of N. The
    query's place is the snapshot of least RMS; its heading relative to it
    :func:`dpsym.shift_heading` of k, the convention of
    :meth:`dpsym.PlaceMap.locate` (``query(x) ~ place((x - k) mod W)``).
    All N x W differences at once from the cross-correlation along the
    columns (numpy's real FFT), in float64; the snapshots' spectra and
    energies are computed once, here, so a query costs one transform of
    itself and one inverse transform per snapshot."""

    def __init__(self, snapshots: np.ndarray):
        s = np.asarray(snapshots, dtype=np.float64)
        if s.ndim != 3 or s.shape[0] == 0:
            raise ValueError(f"snapshots must be N x H x W (N >= 1); got {s.shape}")
        self.shape = s.shape[1:]
        self._conj = np.conj(np.fft.rfft(s, axis=2))  # N x H x (W/2 + 1)
        self._energy = (s * s).sum(axis=(1, 2))

    def __call__(self, query: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q = np.asarray(query, dtype=np.float64)
        if q.shape != self.shape:
            raise ValueError(f"query must be H x W with the same H, W as the snapshots ({self.shape[0]} x "
                             f"{self.shape[1]}); got {q.shape}")
        H, W = q.shape
        # sum_x q[x] s[x - k] for every k: the inverse transform of Q conj(S), summed over the rows
        corr = np.fft.irfft((np.fft.rfft(q, axis=1)[None] * self._conj).sum(axis=1), n=W, axis=1)
        d2 = (q * q).sum() + self._energy[:, None] - 2.0 * corr
        shift = np.argmin(d2, axis=1)
        least = d2[np.arange(len(d2)), shift]
        return np.sqrt(np.maximum(least, 0.0) / (H * W)), shift


def rotational_image_difference(query: np.ndarray, snapshots: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:class:`RotationalImageDifference` of ``snapshots`` applied to one
    ``query``: (least RMS per snapshot, its rotation)."""
    return RotationalImageDifference(snapshots)(query)


def _eval_place(args) -> list:
    """A worker's share of the evaluation: place `index`'s descriptors
    (every configuration) and grey panorama in every run, with the visits'
    truth."""
    route, index, runs, width, height, pipeline = args
    fe = route.front_end(width, height)
    pipe = SignaturePipeline(pipeline)
    params = [LocalisationParams(**kw) for _, kw in EVAL_DESCRIPTORS]
    out = []
    for v, frame in route.place_visits(index, runs):
        pano = fe(frame)
        out.append((v.condition, v.heading, describe_panorama(pipe, pano, params), grey(pano)))
    return out


def _scored(per_place: list, c_i: int, match: Callable) -> dict:
    """Recall@1, @5, the heading error over the recall@1 hits and the median
    query time of revisit run ``c_i``: ``match(descriptors, panorama)`` gives
    a visit's five best places (best first) and the heading of the best."""
    hits1 = hits5 = 0
    herr, ms = [], []
    for i, visits in enumerate(per_place):
        _, heading, descs, pano = visits[1 + c_i]
        t1 = time.perf_counter()
        ranked, best_heading = match(descs, pano)
        ms.append((time.perf_counter() - t1) * 1e3)
        hits1 += ranked[0] == i
        hits5 += i in ranked
        if ranked[0] == i:
            herr.append(angle_difference(best_heading, heading))
    n = len(per_place)
    return {"recall1": hits1 / n, "recall5": hits5 / n,
            "heading_median": float(np.median(herr)) if herr else float("nan"),
            "heading_p90": float(np.percentile(herr, 90)) if herr else float("nan"),
            "ms": float(np.median(ms))}


def evaluate(places: int = 40, seed: int = 0, conditions: Optional[Sequence[str]] = None, jobs: int = 2,
             width: int = 720, progress: Optional[Callable[[int], None]] = None, height: int = 128,
             pipeline: Optional[PipelineParams] = None, route: str = "rooms") -> dict:
    """The route experiment: a map of ``places`` places of a route of kind
    ``route`` (a key of :data:`dpsym.simulate.routes.ROUTES`), every revisit
    condition located against it with every descriptor of
    :data:`EVAL_DESCRIPTORS`, on panoramas ``width`` x ``height`` described
    by ``pipeline`` (default :func:`dpsym.localisation.pipeline_for_width`
    of the width: the defaults at 720 columns). Returns the metrics per
    condition and descriptor, and ``render_s_per_place`` (rendering and
    describing one place in every run, wall time over the workers)."""
    if route not in ROUTES:
        raise ValueError(f"unknown route {route!r}; choose one of {', '.join(ROUTES)}")
    rows = max(kw["bands"] for _, kw in EVAL_DESCRIPTORS)
    if height < rows:
        raise ValueError(f"height {height}: the evaluated descriptors need panoramas of at least {rows} rows (their "
                         f"most bands)")
    conds = list(conditions) if conditions is not None else list(CONDITIONS)
    pipeline = pipeline_for_width(width) if pipeline is None else pipeline
    kind = route
    rt = Route.generate(places=places, seed=seed, corridors=kind == "corridors")
    runs = [("map", 0)] + [(c, seed + 1 + k) for k, c in enumerate(conds)]
    tasks = [(rt, i, runs, width, height, pipeline) for i in range(len(rt.places))]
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
    results: dict = {"places": len(rt.places), "areas": len({p.area for p in rt.places}), "seed": seed,
                     "route": kind, "conditions": conds, "render_s": render_s,
                     "render_s_per_place": render_s / len(rt.places), "jobs": jobs, "width": width,
                     "height": height, "max_radius": pipeline.symmetry.max_radius,
                     "hysteresis": (pipeline.hysteresis.low, pipeline.hysteresis.high), "metrics": {}}
    for j, (name, kw) in enumerate(EVAL_DESCRIPTORS):
        m = PlaceMap(LocalisationParams(**kw))
        for i, visits in enumerate(per_place):
            m.add(visits[0][2][j], rt.places[i].label, (rt.places[i].x, rt.places[i].y, 0.0))

        def by_descriptor(descs, pano, m=m, j=j):
            got = m.locate(descs[j], 5)
            return [g.index for g in got], got[0].heading
        for c_i, c in enumerate(conds):
            results["metrics"][(c, name)] = _scored(per_place, c_i, by_descriptor)
        for method in [meth for d, meth in SEQUENCE_RUNS if d == name]:
            for c_i, c in enumerate(conds):
                matcher = SequenceMatcher(len(m), method=method)  # one route: the revisit's frames in route order

                def by_sequence(descs, pano, m=m, j=j, matcher=matcher):
                    got = sequence_matches(m, descs[j], matcher, 5)
                    return [g.index for g in got], got[0].heading
                results["metrics"][(c, sequence_name(name, method))] = _scored(per_place, c_i, by_sequence)
    memory = RotationalImageDifference(np.stack([visits[0][3] for visits in per_place]))

    def by_snapshot(descs, pano):
        rms, shift = memory(pano)
        ranked = [int(k) for k in np.argsort(rms, kind="stable")[:5]]
        return ranked, shift_heading(float(shift[ranked[0]]), pano.shape[1])
    for c_i, c in enumerate(conds):
        results["metrics"][(c, PERFECT_MEMORY)] = _scored(per_place, c_i, by_snapshot)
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
    pool: dict = {}  # descriptors of r rows (dpsym.descriptor_rows)
    for name, kw in EVAL_DESCRIPTORS:
        p = LocalisationParams(**kw)
        r = descriptor_rows(p)
        if r not in pool:
            pool[r] = _synthetic(rng, max(sizes), r, width)
        for n in sizes:
            m = PlaceMap(p)
            for d in pool[r][:n]:
                m.add(d, "s")
            ms, found = [], 0
            for q in range(queries):
                i = int(rng.integers(n))
                d = np.roll(pool[r][i], int(rng.integers(width)), axis=1)
                d = d + rng.normal(0, 5.0, d.shape)
                t0 = time.perf_counter()
                got = m.locate(d, 5)
                ms.append((time.perf_counter() - t0) * 1e3)
                found += got[0].index == i
            out[(name, n)] = {"ms": float(np.median(ms)), "p90": float(np.percentile(ms, 90)),
                              "found": found / queries}
    return out


def _names() -> list[str]:
    """The columns of the tables: every descriptor, the perfect memory, every sequence run."""
    return [n for n, _ in EVAL_DESCRIPTORS] + [PERFECT_MEMORY] + [sequence_name(d, m) for d, m in SEQUENCE_RUNS]


def _route_text(results: dict) -> str:
    return (f"a simulated route (`dpsym.simulate.routes`, route `{results.get('route', 'rooms')}`, seed "
            f"{results['seed']}) of {results['places']} places about 1 m apart through {results['areas']} rooms and "
            f"corridors")


def _tables(results: dict, level: str = "##") -> list[str]:
    """The four tables of one evaluation (recall@1, @5, the heading errors)."""
    conds, M, names = results["conditions"], results["metrics"], _names()
    L: list[str] = []
    for title, key, fmt in (("Recall@1", "recall1", "{:.0%}"), ("Recall@5", "recall5", "{:.0%}"),
                            ("Median heading error (degrees)", "heading_median", "{:.2f}"),
                            ("90th-percentile heading error (degrees)", "heading_p90", "{:.2f}")):
        L += [f"{level} {title}", "", "| condition | " + " | ".join(names) + " |",
              "|---|" + "---:|" * len(names)]
        for c in conds:
            vals = [M[(c, n)][key] for n in names]
            L.append(f"| {c} | " + " | ".join("n/a" if v != v else fmt.format(v) for v in vals) + " |")
        L.append("")
    return L


def report(results: dict, timing: dict, elapsed: float, machine: str, heldout: Optional[dict] = None) -> str:
    """docs/LOCALISATION.md: the tables and what they say. ``heldout``: the
    same evaluation at another seed (:func:`evaluate`), reported after the
    tuning seed's tables with the issue's targets checked on it, for the
    configurations chosen at the tuning seed (:func:`best_configuration`)."""
    conds = results["conditions"]
    names = _names()
    W = results["width"]
    M = results["metrics"]
    seeds = (f"seed {results['seed']}" if heldout is None else
             f"the tuning seed {results['seed']} and the held-out seed {heldout['seed']}, each its own route and "
             f"revisits")
    L = ["# Localisation evaluation", "",
         f"Written by `make evaluate-localisation` (`dpsym map evaluate`) in {elapsed:.0f} s on {machine}. "
         f"At {seeds}: {_route_text(results)}; the map is the mapping run (heading 0, constant "
         f"light); each revisit sees every place once more under one condition (`dpsym.simulate.routes.CONDITIONS`) "
         f"and at a heading drawn uniformly in [-180, 180). Panoramas {W} columns wide ({360 / W:g} degrees per "
         f"column)" + (f", {results['height']} rows," if "height" in results else "") + f" from the "
         f"simulator's calibrated front end; "
         + (f"pipeline max_radius {results['max_radius']}, hysteresis low {results['hysteresis'][0]:g}, high "
            f"{results['hysteresis'][1]:g} (at 720 columns the defaults; narrower, the defaults resolved for the "
            f"width unless given: docs/signatures.md, \"Low-resolution panoramas\"). "
            if "max_radius" in results else "default pipeline parameters. ")
         + f"Recall@k: the true place "
         f"among the k best (a neighbouring place 1 m away counts as a miss: recall@1 is the share placed within "
         f"0.5 m, the route's tolerance; an `offpath` revisit, 0.2 to 0.5 m from its place, counts when it is "
         f"placed at that place); heading error: |estimated - true| of the "
         f"relative heading, degrees, over the recall@1 hits. See docs/localisation.md for the definitions. "
         f"The column 'rotational image difference (perfect memory)' is the field's standard baseline, the rotational image difference: "
         f"every mapping panorama kept whole ({W} x H grey levels a place), a query placed at the snapshot and "
         f"column rotation of least RMS difference. The columns '+ SeqSLAM' and '+ Viterbi' rank the places of each "
         f"frame by sequence matching over the revisit in route order (`dpsym.sequence.SequenceMatcher`, its "
         f"defaults: 10 frames, 0.5 to 2 places a frame), the rest one frame at a time.", ""]
    if heldout is None:
        L += _tables(results)
    else:
        L += [f"## Tuning seed {results['seed']}", ""] + _tables(results, "###")
        L += [f"## Held-out seed {heldout['seed']}", "",
              f"{_route_text(heldout)[0].upper()}{_route_text(heldout)[1:]}: nothing was chosen on it.", ""]
        L += _tables(heldout, "###")
    L += ["## Query time", "",
          f"ms per query (`locate`, k = 5; median over the route's queries, and of 50 queries against maps of "
          f"synthetic descriptors of width {W}: 20 to 60 spikes per band like the axes signatures, the query a "
          f"rolled copy with noise). "
          f"Correlation descriptors: the spectral bound ranks every place (of several bands: the best 4 x 64 "
          f"again by the phase-aware bound), the best `candidates` = 64 get the full circular correlation. "
          f"'found': the rolled place ranked first.", "",
          "| descriptor | route map (" + str(results["places"]) + " places) | " +
          " | ".join(f"{n} places (found)" for n in sorted({k[1] for k in timing})) + " |",
          "|---|---:|" + "---:|" * len({k[1] for k in timing})]
    for n in names:
        route_ms = float(np.median([M[(c, n)]["ms"] for c in conds]))
        cells = [f"{timing[(n, s)]['ms']:.2f} ({timing[(n, s)]['found']:.0%})" if (n, s) in timing else "n/a"
                 for s in sorted({k[1] for k in timing})]
        L.append(f"| {n} | {route_ms:.2f} | " + " | ".join(cells) + " |")
    L.append("")
    for r in [results] + ([heldout] if heldout is not None else []):
        L.append(f"Rendering and describing the route of seed {r['seed']} ({r['places']} places x "
                 f"{len(r['conditions']) + 1} runs, {r.get('jobs', 1)} worker processes): {r['render_s']:.0f} s, "
                 f"{r['render_s'] / r['places']:.2f} s a place.")
    L.append("")
    L += _targets(results, timing, "" if heldout is None else f" (tuning seed {results['seed']})")
    if heldout is not None:
        L += _heldout_targets(results, heldout)
    return "\n".join(L)


def _peers() -> tuple[list[str], list[str], list[str]]:
    """(dpsym one-frame configurations, one-frame peers, sequence peers); the
    dpsym sequence configurations are the sequence runs not in the peers."""
    sym = [n for n, kw in EVAL_DESCRIPTORS if kw["descriptor"] in ("axes", "symmetry", "multi")]
    peers = [n for n, kw in EVAL_DESCRIPTORS if kw["descriptor"] not in ("axes", "symmetry", "multi")] + [PERFECT_MEMORY]
    seq_peers = [sequence_name(d, m) for d, m in SEQUENCE_RUNS if d not in sym]
    return sym, peers, seq_peers


def best_configuration(results: dict, sequence: bool) -> str:
    """The best dpsym configuration of an evaluation, with sequence matching
    (the sequence runs of the axes, symmetry and multi-cue descriptors) or
    without (those descriptors one frame at a time): the highest lowest
    recall@1 over the conditions, then the highest mean, then the first."""
    sym, _, _ = _peers()
    pool = [sequence_name(d, m) for d, m in SEQUENCE_RUNS if d in sym] if sequence else sym
    if not pool:
        raise ValueError("no dpsym configuration with sequence matching in SEQUENCE_RUNS")
    M, conds = results["metrics"], results["conditions"]
    r1 = [[M[(c, n)]["recall1"] for c in conds] for n in pool]
    return max(zip(pool, r1), key=lambda t: (min(t[1]), float(np.mean(t[1]))))[0]


def _strongest(results: dict) -> list[str]:
    """The strongest lighting changes of an evaluation: the two where grey-level column means of one band do worst."""
    M = results["metrics"]
    means1 = next(n for n, kw in EVAL_DESCRIPTORS if kw["descriptor"] == "column_means" and kw["bands"] == 1)
    lighting = [c for c in results["conditions"] if c not in LIGHTING_EXCLUDED]
    return sorted(lighting, key=lambda c: M[(c, means1)]["recall1"])[:2]


def _heldout_targets(tuning: dict, heldout: dict) -> list[str]:
    """The issue's targets at the held-out seed, for the configurations chosen at the tuning seed."""
    M, conds = heldout["metrics"], heldout["conditions"]
    sym, peers, seq_peers = _peers()
    r1 = lambda c, n: M[(c, n)]["recall1"]
    pct = lambda v: f"{v:.0%}"
    seq = best_configuration(tuning, True)
    one = best_configuration(tuning, False)
    every = peers + seq_peers
    strongest = _strongest(heldout)
    best_peer = lambda c, pool: max(pool, key=lambda p: r1(c, p))
    L = [f"## Targets at the held-out seed {heldout['seed']}", "",
         f"The configurations are chosen at the tuning seed {tuning['seed']} (the highest lowest recall@1 over its "
         f"conditions, then the highest mean): with sequence matching **{seq}**, without **{one}**. Peers: "
         f"{', '.join(peers)} (one frame at a time) and {', '.join(seq_peers)}. The strongest lighting changes are "
         f"the two where column means of one band do worst at this seed: {', '.join(strongest)} (marked *; the "
         f"10 points are required there only, a **no** is a miss). "
         f"'ahead': above every one-frame peer, or tied at 100 %.", "",
         f"| condition | {seq} | >= 99 % | best peer | its recall@1 | points above | >= 10 points | {one} | "
         f"best one-frame peer | its recall@1 | ahead |",
         "|---|---:|:-:|---|---:|---:|:-:|---:|---|---:|:-:|"]
    yes = lambda ok: "yes" if ok else "**no**"
    plain = lambda ok: "yes" if ok else "no"          # not required: not a miss
    miss99, miss10, behind = [], [], []
    for c in conds:
        bp = best_peer(c, every)
        gap = r1(c, seq) - r1(c, bp)
        bp1 = best_peer(c, peers)
        ahead = r1(c, one) > r1(c, bp1) or r1(c, one) == r1(c, bp1) == 1.0
        if r1(c, seq) < 0.99:
            miss99.append(f"{c} {pct(r1(c, seq))}")
        if c in strongest and gap < 0.1 - 1e-12:
            miss10.append(f"{c} {pct(r1(c, seq))} vs {bp} {pct(r1(c, bp))}")
        if not ahead:
            behind.append(f"{c} {pct(r1(c, one))} vs {bp1} {pct(r1(c, bp1))}")
        L.append(f"| {c}{' *' if c in strongest else ''} | {pct(r1(c, seq))} | {yes(r1(c, seq) >= 0.99)} | {bp} | "
                 f"{pct(r1(c, bp))} | {100 * gap:+.0f} | {(yes if c in strongest else plain)(gap >= 0.1 - 1e-12)} | "
                 f"{pct(r1(c, one))} | {bp1} | "
                 f"{pct(r1(c, bp1))} | {yes(ahead)} |")
    L += ["",
          f"- {seq}: recall@1 >= 99 % under every condition: " + ("met" if not miss99 else
                                                                 "not met (" + "; ".join(miss99) + ")") + ".",
          f"- {seq}: at least 10 points above the best peer under the strongest lighting changes "
          f"({', '.join(strongest)}): " + ("met" if not miss10 else "not met (" + "; ".join(miss10) + ")") + ".",
          f"- {one} (no sequence matching) ahead of every peer under every condition: "
          + ("met" if not behind else "not met (" + "; ".join(behind) + ")") + "."]
    own_seq, own_one = best_configuration(heldout, True), best_configuration(heldout, False)
    if (own_seq, own_one) != (seq, one):
        L.append(f"- Chosen at this seed instead, the best would be {own_seq} and {own_one}.")
    L.append("")
    return L


def _targets(results: dict, timing: dict, at: str = "") -> list[str]:
    """The issue's targets, checked against these numbers (the text follows them)."""
    M, conds, W = results["metrics"], results["conditions"], results["width"]
    column = 360.0 / W
    lighting = [c for c in conds if c not in LIGHTING_EXCLUDED]
    sym = [n for n, kw in EVAL_DESCRIPTORS if kw["descriptor"] in ("axes", "symmetry", "multi")]
    means = {kw["bands"]: n for n, kw in EVAL_DESCRIPTORS if kw["descriptor"] == "column_means"}
    fourier = {kw["bands"]: n for n, kw in EVAL_DESCRIPTORS if kw["descriptor"] == "fourier"}
    bands = {n: kw["bands"] for n, kw in EVAL_DESCRIPTORS}
    r1 = lambda c, n: M[(c, n)]["recall1"]
    pct = lambda v: f"{v:.0%}"
    L = [f"## Targets{at}", ""]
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
    peers = [means[b] for b in sorted(means)] + [fourier[b] for b in sorted(fourier)] + [PERFECT_MEMORY]
    best = lambda c: max(sym, key=lambda n: r1(c, n))
    top = lambda c: max(r1(c, p) for p in peers)
    behind = [c for c in conds if r1(c, best(c)) < top(c) or (top(c) < 1 and r1(c, best(c)) == top(c))]
    L.append("- The best symmetry descriptor ahead of every peer (column means, Fourier, perfect memory) in "
             "recall@1 under every condition (strictly wherever a peer is below 100 %): "
             f"{'met' if not behind else 'not met'}"
             + (" (tied or behind under " + "; ".join(
                 f"{c}: {best(c)} {pct(r1(c, best(c)))}, best peer "
                 f"{max(peers, key=lambda p: r1(c, p))} {pct(max(r1(c, p) for p in peers))}" for c in behind) + ")"
                if behind else "") + ".")
    seq_ours = [sequence_name(d, m) for d, m in SEQUENCE_RUNS if d in sym]
    seq_peers = [sequence_name(d, m) for d, m in SEQUENCE_RUNS if d not in sym]
    if seq_ours:
        low = {n: min(conds, key=lambda c: r1(c, n)) for n in seq_ours}
        L.append("- With sequence matching, recall@1 >= 99 % under every condition: "
                 + "; ".join(f"{n} {'met' if r1(low[n], n) >= 0.99 else 'not met'} (lowest {pct(r1(low[n], n))}, "
                             f"{low[n]})" for n in seq_ours) + ".")
        if lighting:
            strongest = sorted(lighting, key=lambda c: r1(c, means[1]))[:2]
            every = peers + seq_peers
            L.append(f"- With sequence matching, at least 10 points above the best peer (one frame or with "
                     f"sequence matching) under the strongest changes ({', '.join(strongest)}): "
                     + "; ".join(f"{n} {'met' if all(r1(c, n) - max(r1(c, p) for p in every) >= 0.1 for c in strongest) else 'not met'} ("
                                 + ", ".join(f"{c} {pct(r1(c, n))} vs {max(every, key=lambda p: r1(c, p))} "
                                             f"{pct(max(r1(c, p) for p in every))}" for c in strongest) + ")"
                                 for n in seq_ours) + ".")
    # offpath is left out of the heading target: a camera 0.2 to 0.5 m off its place sees the walls near it at other
    # bearings (parallax of degrees), so no one rotation is the true one
    hconds = [c for c in conds if c != "offpath"]
    hm = lambda n: [M[(c, n)]["heading_median"] for c in hconds
                    if M[(c, n)]["heading_median"] == M[(c, n)]["heading_median"]]
    worst_h = {n: max(hm(n), default=float("nan")) for n in sym}
    L.append(f"- Median heading error at most one column ({column:g} degrees) under every condition"
             + (" but offpath (its parallax: a camera 0.2 to 0.5 m off its place sees the near walls at other "
                "bearings)" if "offpath" in conds else "") + ": "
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
              f"first harmonic, has a median error of {min(fh):.2f} to {max(fh):.2f} degrees over the conditions"
              f"{' but offpath' if 'offpath' in conds else ''}, the symmetry descriptors' {min(sh):.2f} to {max(sh):.2f} degrees (circular correlation)."]
    L.append("")
    return L


