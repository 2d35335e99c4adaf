"""dpsym: quantitative bilateral symmetry (Dynamic Programming Symmetry) and
symmetry signatures for omnidirectional vision.

numpy in, numpy out; mixes with ``cv2``. The algorithm contract is the
project's ``docs/DPS.md`` (see the README for the choices it makes).
"""

from ._version import __version__
from . import _localisation, _omni, _signature, _symmetry, _tracking
from ._params import Params
from ._symmetry import *  # noqa: F401,F403 (each module's __all__ lists its names)
from ._omni import *  # noqa: F401,F403
from ._signature import *  # noqa: F401,F403
from ._tracking import *  # noqa: F401,F403
from ._localisation import *  # noqa: F401,F403

__all__ = ["__version__", "Params", *_symmetry.__all__, *_omni.__all__, *_signature.__all__,
           *_tracking.__all__, *_localisation.__all__]
