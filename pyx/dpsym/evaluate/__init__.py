"""Evaluations: the methods measured against a ground truth, and the reports.

    from dpsym import evaluate
    table = evaluate.run(["walk", "lamp"])          # the motion evaluation (dpsym evaluate)
    print(evaluate.markdown(table))

- :mod:`dpsym.evaluate.motion`: motion methods (symmetry options, tracker,
  MOG2, frame differencing) on simulated scenarios or a sequence with its
  truth; its names are re-exported here (``evaluate.run``,
  ``evaluate.METHODS``, ...);
- :mod:`dpsym.evaluate.illumination`: signature stability and ROI under
  lighting changes (``dpsym evaluate --illumination``);
- :mod:`dpsym.evaluate.localisation`: place descriptors (and the
  perfect-memory baseline) on simulated routes (``dpsym map evaluate``);
- :mod:`dpsym.evaluate.recorded`: a recorded route against its true poses
  (``dpsym map evaluate --map M --queries REC``);
- :mod:`dpsym.evaluate.demo`: the demo job (``dpsym demo``).

This layer uses the library and the simulator and is used only by the
command line; it prints nothing and reports progress through callbacks.
"""

from .motion import *  # noqa: F401,F403
from .motion import __all__ as _motion_all

__all__ = list(_motion_all)
