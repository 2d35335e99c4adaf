"""``dpsym evaluate``: the motion methods against a ground truth, or the
illumination benchmark.

    dpsym evaluate --heldout-seed 1 -o docs/EVALUATION.md --plot docs/img/evaluation.png
    dpsym evaluate clip.mp4 --truth clip.csv
    dpsym evaluate --illumination --quick

The evaluations are :mod:`dpsym.evaluate` (motion) and
:mod:`dpsym.evaluate.illumination`; this module reads the flags, shows
progress and writes the reports.
"""

from __future__ import annotations

import os
import time

from .. import evaluate, simulate
from ..evaluate import illumination
from ..frames import InputError, open_frames
from ..truth import read_truth
from .errors import Invocation, UsageError
from .options import Primed, common, front_end_options, front_end_spec, imwrite, known_frames, need_file, \
    output_file, read_file, seed, stem, whole

NAME = "evaluate"
SUMMARY = "motion methods against a ground truth: symmetry options, tracker, MOG2, frame differencing"


def add_parser(sub) -> None:
    p = sub.add_parser(NAME, help=SUMMARY,
                       description="Runs the motion methods (the paper's symmetry error and its options, each with "
                                   "and without the bearing tracker, OpenCV MOG2 and frame differencing) on the "
                                   "simulated scenarios, or on IN with --truth, and reports per scenario and method: "
                                   "ROI on person 0, on anyone, person 0 among the k peaks, firing on someone, false "
                                   "alarms on empty frames, bearing error and ms per frame.")
    p.add_argument("input", metavar="IN", nargs="?", help="a sequence with a truth CSV (default: the simulator)")
    p.add_argument("--truth", metavar="CSV", help="the truth of IN (dpsym.simulate's format)")
    p.add_argument("--scenarios", help="comma-separated simulator scenarios (default: all)")
    p.add_argument("--methods", help="comma-separated methods (default: all; see dpsym.evaluate.METHODS)")
    p.add_argument("--frames", type=whole(2), help="frames per scenario (default: the scenario's; at least 4: "
                                                   "the first 3 train every method; with --illumination per "
                                                   "source, at least 2)")
    p.add_argument("--seed", type=seed, default=0, help="simulator seed (default 0)")
    p.add_argument("--heldout-seed", type=seed, metavar="SEED",
                   help="also run every scenario rendered from SEED and report it as a held-out section")
    p.add_argument("-o", "--output", metavar="MD", help="write the report (Markdown) here")
    p.add_argument("--plot", metavar="PNG", help="write scenario x method heat maps of 'ROI on person 0' and of "
                                                 "false alarms")
    p.add_argument("--illumination", action="store_true",
                   help="the illumination benchmark instead (docs/ILLUMINATION.md): signature correlation and ROI "
                        "under lighting changes per cost, pre-processing and signature kind; with -o, --frames "
                        "(per source, default 16), --video, --quick")
    p.add_argument("--video", metavar="MP4", help="--illumination: the catadioptric video (default "
                                                  "../shared/data/bloggie-catadioptric/input.mp4)")
    p.add_argument("--quick", action="store_true", help="--illumination: 3 frames per source, fewer configurations")
    front_end_options(p, default_polar=True, panorama_flag=False)
    common(p)
    p.set_defaults(func=run)


def run(a, inv: Invocation) -> int:
    if a.illumination:
        return _illumination(a, inv)
    if a.quick or a.video:
        raise UsageError("--quick and --video go with --illumination")
    if a.frames is not None and a.frames < 4:
        raise UsageError(f"--frames must be at least 4 (the first 3 frames train every method), got {a.frames}")
    methods = a.methods.split(",") if a.methods else list(evaluate.METHODS)
    bad = [m for m in methods if m not in evaluate.METHODS]
    if bad:
        raise UsageError(f"dpsym evaluate: unknown method(s) {', '.join(bad)}; one of {', '.join(evaluate.METHODS)}")
    if a.output:
        output_file(a.output, "-o")
    if a.plot:
        output_file(a.plot, "--plot", "image")
    if a.heldout_seed is not None and (a.input or a.heldout_seed == a.seed):
        raise UsageError("--heldout-seed goes with the simulated scenarios and a seed other than --seed")
    t0 = time.perf_counter()
    load0 = os.getloadavg()[0]
    heldout = None
    if a.input:  # a user's sequence with its truth
        if not a.truth:
            raise UsageError("dpsym evaluate IN needs --truth CSV")
        fes = front_end_spec(a, default_polar=True)
        try:
            src = Primed(open_frames(a.input, limit=a.limit))
        except InputError as e:
            raise UsageError(f"dpsym evaluate: {e}") from None
        with src:
            truth = read_file(read_truth, a.truth, "--truth", frames=known_frames(src, a))
            if src.count is not None and len(truth) < src.count:  # the first --limit frames
                raise UsageError(f"--truth {a.truth}: its {len(truth)} rows end before the {src.count} frames "
                                 f"of {a.input} evaluated: no row for frame {len(truth)}")
            it = iter(src)
            first = next(it)
            fe = fes.required(first[2])

            def frames():
                yield first[2]
                for _, _, f in it:
                    yield f
            with inv.progress(src.count, "evaluate", a.quiet) as prog:
                res = evaluate.run_sequence(frames(), truth, fe, methods, fps=src.fps or 15.0,
                                            progress=prog.update)
        results = [evaluate.Result(stem(a.input), m, metrics, n) for m, (metrics, n) in res.items()]
        what = f"`{os.path.basename(a.input)}` with the truth `{os.path.basename(a.truth)}`"
    else:
        if a.truth:
            raise UsageError("--truth goes with an input sequence")
        scenarios = a.scenarios.split(",") if a.scenarios else evaluate.default_scenarios()
        bad = [x for x in scenarios if x not in simulate.SCENARIOS]
        if bad:
            raise UsageError(f"dpsym evaluate: unknown scenario(s) {', '.join(bad)}; one of "
                             f"{', '.join(simulate.SCENARIOS)}")
        seeds = [a.seed] + ([a.heldout_seed] if a.heldout_seed is not None else [])
        inv.start()  # from here on a failure is a failure of the run
        runs = [evaluate.simulations(scenarios, frames=a.frames, seed=s) for s in seeds]  # built once
        with inv.progress(sum(len(sim) for sims in runs for _, sim in sims), "evaluate", a.quiet) as prog:
            results = evaluate.run_simulations(runs[0], methods, progress=prog.update)
            if a.heldout_seed is not None:
                heldout = (a.heldout_seed, evaluate.run_simulations(runs[1], methods, progress=prog.update))
        what = (f"the simulated scenarios ({', '.join(scenarios)}), seed {a.seed}"
                + (f", {a.frames} frames each" if a.frames else ""))
    link = os.path.relpath(a.plot, os.path.dirname(os.path.abspath(a.output)) if a.output else ".") if a.plot else None
    load = f"load average {load0:.1f} at the start, {os.getloadavg()[0]:.1f} at the end"
    text = evaluate.report(results, what, time.perf_counter() - t0, plot=link, heldout=heldout, load=load)
    if a.output:
        with open(a.output, "w", encoding="utf-8") as f:
            f.write(text)
    if a.plot:
        imwrite(a.plot, evaluate.heatmaps(results))
    if not a.quiet:
        print(text)
    return 0


def _illumination(a, inv: Invocation) -> int:
    """dpsym evaluate --illumination: the lighting benchmark of dpsym.evaluate.illumination."""
    if a.input or a.truth or a.methods or a.scenarios or a.plot:
        raise UsageError("--illumination takes -o, --frames, --video and --quick only")
    if a.output:
        output_file(a.output, "-o")
    if a.video:
        need_file(a.video, "--video")

    inv.start()
    text = illumination.main(frames=a.frames or 16, quick=a.quick, video=a.video, output=a.output,
                             progress_factory=lambda total, desc: inv.progress(total, desc, a.quiet))
    if not a.quiet:
        print(text)
    return 0
