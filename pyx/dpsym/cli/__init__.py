"""The ``dpsym`` command line (also ``python -m dpsym``).

    dpsym panorama IN -o OUT          raw catadioptric image, video or folder -> panorama(s)
    dpsym symmetry IN -o S.png        DPS symmetry image and axes image of one picture
    dpsym signature IN -o sig.csv     symmetry signatures (one row per frame), --plot sig.png
    dpsym track IN                    motion ROI per frame: annotated video, CSV, summary
    dpsym evaluate                    motion methods against a ground truth (or --illumination)
    dpsym demo [-o DIR]               a simulated walk around the robot, the paper's figures, accuracy
    dpsym map build IN... -o map.yml  a place map; map locate IN --map map.yml -o out.csv; map evaluate

Each subcommand has ``--help``; its module (``dpsym.cli.<name>``, listed in
:data:`COMMANDS`) adds its parser and runs it: it reads the flags, calls the
library's job with a progress callback, and prints. Parameters:
``--params FILE`` (the FileStorage file of ``PipelineParams.save(path,
motion=...)``, which C++ ``MotionDetectorParams::read`` reads too), flags
that override it, and ``--write-params FILE`` to save what is in effect.
Front end (raw frames -> panorama): ``--front-end FILE``
(``OmniFrontEnd.save``), a mirror model (``--hyperbolic A,B,F --centre
CX,CY``, or ``--omnidir CALIB.yml``, a cv::omnidir calibration), or
``--polar`` (no calibration: the rim found on the first frame, unwrapped
linearly in radius; the default of ``panorama`` and ``track``). Exit codes
(:mod:`dpsym.cli.errors`, the one place that decides them): 0 done, 2 bad
usage or parameters (one line on stderr), 1 failure while running (the
message says at which frame; what was written before is kept), 130
interrupted.

This is the top layer of the package: nothing in ``dpsym`` imports it.
"""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence

from .. import __version__
from . import demo, evaluate, map, panorama, signature, symmetry, track
from .errors import Invocation, exit_code
from .options import Parser

__all__ = ["main", "build_parser", "COMMANDS"]

#: The command table, in the order of ``dpsym --help``: each module has
#: NAME, SUMMARY, add_parser(subparsers) and a run(args, invocation).
COMMANDS = [panorama, symmetry, signature, track, evaluate, demo, map]


def build_parser() -> argparse.ArgumentParser:
    ap = Parser(prog="dpsym", description="Quantitative bilateral symmetry (DPS), symmetry signatures and "
                                          "motion bearings of omnidirectional video.",
                epilog="Exit codes: 0 done, 2 bad usage or parameters, 1 failure while running, 130 interrupted.")
    ap.add_argument("--version", action="version", version=f"dpsym {__version__}")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for command in COMMANDS:
        command.add_parser(sub)
    return ap


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Runs ``dpsym`` with ``argv`` (default: the process's) and returns the exit code."""
    ap = build_parser()
    inv = Invocation()
    try:
        a = ap.parse_args(argv)
        inv.command = a.command or ""
        if a.command is None:
            ap.print_help(sys.stderr)
            return 2
        return a.func(a, inv)
    except BaseException as e:  # noqa: B036 (exit_code re-raises what is not ours to map)
        return exit_code(e, inv)
