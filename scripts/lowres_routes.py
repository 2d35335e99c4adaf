"""Localisation on low-resolution simulated routes: recall@1 for a grid of
pipeline settings (docs/localisation.md, "Low-resolution panoramas").

    .venv/bin/python scripts/lowres_routes.py --seed 0 --size 120x25 --radii 6,8,12,16,24,32,64

Renders a route of dpsym.simulate.routes once (the mapping run and one
revisit per condition), unwraps it at the given panorama size, then for
every setting of the grid builds the maps (axes, 1 and 4 bands; symmetry S,
1 band) and locates every revisit; the grey column means (1 and 4 bands)
and the perfect-memory peer on the same panoramas. Prints a Markdown table
of recall@1 averaged over the conditions and the lowest condition.
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

from dpsym import LocalisationParams, PipelineParams, PlaceMap, SignaturePipeline
from dpsym.evaluate.localisation import RotationalImageDifference
from dpsym.intensity import grey
from dpsym.localisation import describe_panorama
from dpsym.simulate.routes import CONDITIONS, Route

DESCRIPTORS = [("axes", dict(descriptor="axes", bands=1)), ("axes 4b", dict(descriptor="axes", bands=4)),
               ("S", dict(descriptor="symmetry", bands=1))]
PEERS = [("means", dict(descriptor="column_means", bands=1)), ("means 4b", dict(descriptor="column_means", bands=4))]


def render(places: int, seed: int, width: int, height: int):
    route = Route.generate(places=places, seed=seed)
    conds = list(CONDITIONS)
    runs = [("map", 0)] + [(c, seed + 1 + k) for k, c in enumerate(conds)]
    fe = route.front_end(width, height)
    panos = []  # panos[place][run]
    headings = []
    for i in range(len(route.places)):
        row, hs = [], []
        for v, frame in route.place_visits(i, runs):
            row.append(fe(frame))
            hs.append(v.heading)
        panos.append(row)
        headings.append(hs)
    return conds, panos, headings


def recall(maps_of, panos, conds):
    """recall@1 per condition: maps_of(run) -> list of per-place descriptors; place i is place i."""
    n = len(panos)
    out = {}
    for j, c in enumerate(conds):
        out[c] = sum(maps_of(i, 1 + j) == i for i in range(n)) / n
    return out


def evaluate_setting(pp: PipelineParams, panos, conds, descriptors):
    pipe = SignaturePipeline(pp)
    params = [LocalisationParams(**kw) for _, kw in descriptors]
    desc = [[describe_panorama(pipe, p, params) for p in row] for row in panos]
    res = {}
    for k, (name, _) in enumerate(descriptors):
        m = PlaceMap(params[k])
        for i in range(len(panos)):
            m.add(desc[i][0][k], str(i))
        res[name] = recall(lambda i, r: m.locate(desc[i][r][k], 1)[0].index, panos, conds)
    return res


def memory(panos, conds):
    mem = RotationalImageDifference(np.stack([grey(row[0]) for row in panos]))
    return recall(lambda i, r: int(np.argmin(mem(grey(panos[i][r]))[0])), panos, conds)


def cell(r: dict) -> str:
    v = list(r.values())
    return f"{np.mean(v):.0%} ({min(v):.0%})"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--places", type=int, default=40)
    ap.add_argument("--size", default="120x25")
    ap.add_argument("--radii", default="6,8,12,16,24,32,64")
    ap.add_argument("--axes-radius", default="1")
    ap.add_argument("--band", default="2")
    ap.add_argument("--hysteresis", default="8:16", help="low:high pairs, comma-separated; 'scaled': 8*R/64:16*R/64")
    a = ap.parse_args()
    W, H = (int(x) for x in a.size.split("x"))
    t0 = time.perf_counter()
    conds, panos, _ = render(a.places, a.seed, W, H)
    print(f"route seed {a.seed}, {len(panos)} places, {W}x{H}, conditions {', '.join(conds)}; "
          f"rendered in {time.perf_counter() - t0:.0f} s")
    print("recall@1 mean over the conditions (lowest condition)\n")
    names = [n for n, _ in DESCRIPTORS]
    print("| max_radius | axes.radius | band | hysteresis | " + " | ".join(names) + " |")
    print("|---:|---:|---:|---:|" + "---:|" * len(names))
    hyst = [x if x == "scaled" else tuple(float(v) for v in x.split(":")) for x in a.hysteresis.split(",")]
    for R, q, b, lo in itertools.product([int(x) for x in a.radii.split(",")],
                                               [int(x) for x in a.axes_radius.split(",")],
                                               [int(x) for x in a.band.split(",")], hyst):
        lo, hi = (8 * R / 64, 16 * R / 64) if lo == "scaled" else lo
        pp = PipelineParams()
        pp.symmetry.max_radius = R
        pp.axes.radius = q
        pp.symmetry.band = b
        pp.hysteresis.low, pp.hysteresis.high = lo, hi
        try:
            res = evaluate_setting(pp, panos, conds, DESCRIPTORS)
        except ValueError as e:  # a hysteresis no panorama of the width reaches
            print(f"| {R} | {q} | {b} | {lo:g}:{hi:g} | {' '.join(str(e).split())} |", flush=True)
            continue
        print(f"| {R} | {q} | {b} | {lo:g}:{hi:g} | " + " | ".join(cell(res[n]) for n in names) + " |", flush=True)
    peers = evaluate_setting(PipelineParams(), panos, conds, PEERS)
    print("\npeers on the same panoramas: " + "; ".join(f"{n} {cell(peers[n])}" for n, _ in PEERS)
          + f"; perfect memory {cell(memory(panos, conds))}")
    print(f"\ntotal {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
