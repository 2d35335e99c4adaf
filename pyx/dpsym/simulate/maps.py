"""The grids and the clock every part of the simulator shares:
``dpsym.simulate.maps``.

The environment map is equirectangular over (bearing, elevation): RES
degrees per pixel, bearings -180..180 (column 0 at the left edge), elevations
from E_MAX (the top edge of row 0) down to E_MIN, with PAD wrapped columns on
either side once padded (:func:`_pad`). The lighting grid is the same at
LRES degrees per cell with LPAD wrapped columns. Sprites and wall canvases
are drawn at SPRITE_RES metres per pixel. Frame ``i`` is taken at
``i / fps``; a time belongs to the first frame at or after it
(:func:`_frame_of`).
"""

from __future__ import annotations

import math

import numpy as np

# Environment map: RES degrees per pixel in bearing and elevation, from E_MAX
# (top edge of row 0) down to E_MIN; PAD wrapped columns on either side.
RES = 0.25
E_MAX, E_MIN = 34.0, -62.0
ENV_W = int(round(360 / RES))
ENV_H = int(round((E_MAX - E_MIN) / RES))
PAD = 2
# Lighting grid: LRES degrees per cell, LPAD wrapped columns.
LRES = 1.0
L_W = int(round(360 / LRES))
L_H = int(round((E_MAX - E_MIN) / LRES))
LPAD = 1
SPRITE_RES = 0.01     # person / prop sprites and wall canvases: metres per pixel
_EPS = 1e-6


def _frame_of(t: float, fps: float) -> int:
    """The first frame at or after time t."""
    return int(math.ceil(t * fps - _EPS))


def _pad(env: np.ndarray) -> np.ndarray:
    """The map with PAD wrapped columns on either side."""
    return np.concatenate([env[:, -PAD:], env, env[:, :PAD]], axis=1)
