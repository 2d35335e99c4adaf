"""``dpsym demo``: a simulated walk around the robot, the paper's figures and accuracy.

    dpsym demo -o dpsym-demo                  # what ``make demo`` runs
    dpsym demo --scenario lamp --seed 1

The job is :func:`dpsym.evaluate.demo.run_demo`; this module prints its
summary, the files it wrote and the time it took.
"""

from __future__ import annotations

import os
import time

from ..evaluate import demo
from .errors import Invocation, UsageError
from .options import integer, output_folder, seed

NAME = "demo"
SUMMARY = "simulated walk around the robot: the paper's figures and accuracy"


def add_parser(sub) -> None:
    p = sub.add_parser(NAME, help=SUMMARY,
                       description="Simulates a person walking around a robot with a hyperboloidal-mirror "
                                   "camera, runs the whole pipeline from the raw frames, writes the paper's "
                                   "Fig. 9 panel, the Fig. 10 video and a contact sheet, and prints the ROI hit "
                                   "rate against the ground truth beside OpenCV MOG2 on the same frames.")
    p.add_argument("-o", "--output", default="dpsym-demo", metavar="DIR", help="output folder (default dpsym-demo)")
    p.add_argument("--scenario", default="walk", help="a dpsym.simulate scenario (default walk)")
    p.add_argument("--frames", type=integer, help="number of frames (default: the scenario's; at least 4)")
    p.add_argument("--seed", type=seed, default=0, help="simulator seed (default 0)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bars")
    p.set_defaults(func=run)


def run(a, inv: Invocation) -> int:
    try:
        demo.check_options(a.scenario, a.frames)
    except ValueError as e:
        raise UsageError(f"dpsym demo: {e}") from None
    output_folder(a.output, "-o")
    t_start = time.perf_counter()
    result = demo.run_demo(a.output, a.scenario, a.seed, a.frames,
                           progress_factory=lambda total, desc: inv.progress(total, desc, a.quiet))
    print(result.text)
    for path in result.files:
        print(f"wrote  {path}")
    print(f"demo done in {time.perf_counter() - t_start:.1f} s; the figures are in {os.path.abspath(a.output)}")
    return 0
