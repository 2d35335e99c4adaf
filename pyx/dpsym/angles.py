"""Angles in degrees: the one owner of the wrap every layer uses.

    >>> from dpsym.angles import wrap_degrees, angle_difference
    >>> wrap_degrees(190.0)
    -170.0
    >>> angle_difference(350.0, 10.0)
    20.0

``wrap_degrees(a)`` is ``(a + 180) % 360 - 180``: a bearing, heading or
difference of two of them in [-180, 180). It takes a float (and returns a
float) or anything numpy converts to a float64 array (and returns that
array), so the simulator's vectorised bearings and the evaluations' scalar
errors share one definition. ``angle_difference(a, b)`` is
``abs(wrap_degrees(a - b))``, in [0, 180].
"""

from __future__ import annotations

from typing import Union, overload

import numpy as np

__all__ = ["wrap_degrees", "angle_difference"]

Angle = Union[float, np.ndarray]


@overload
def wrap_degrees(a: float) -> float: ...
@overload
def wrap_degrees(a: np.ndarray) -> np.ndarray: ...


def wrap_degrees(a):
    """``a`` wrapped into [-180, 180): a float for a Python or numpy scalar,
    a float64 array for an array (or a list)."""
    if isinstance(a, (int, float, np.integer, np.floating)):
        return (float(a) + 180.0) % 360.0 - 180.0
    return (np.asarray(a, dtype=np.float64) + 180.0) % 360.0 - 180.0


def angle_difference(a: float, b: float) -> float:
    """The unsigned difference of two angles in degrees, in [0, 180]."""
    return abs(wrap_degrees(float(a) - float(b)))
