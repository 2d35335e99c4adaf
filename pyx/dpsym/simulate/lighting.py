"""The lighting of a simulation: ``dpsym.simulate.lighting``.

The changes of light a robot meets, each a dataclass with its times in
seconds: :class:`Dimming` (the room light), :class:`Lamp` (a sector lit),
:class:`Flicker` (mains flicker, global or in a sector), :class:`Drift`
(slow daylight drift), :class:`ExposureJump` (auto exposure) and
:class:`Patch` (a moving shadow or sun patch). ``_LightModel`` turns a list
of them into the events of each frame and the gains of each frame over the
lighting grid (:mod:`dpsym.simulate.maps`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence, Union

import numpy as np

from ..angles import wrap_degrees
from .maps import E_MAX, L_H, L_W, LPAD, LRES, _frame_of


def _fmt(v: float) -> str:
    """A bearing in an event's text: one decimal, no trailing zeros, no -0."""
    return format(round(float(v), 1) + 0.0, "g")


@dataclass
class Dimming:
    """The room light (not the lamps) goes to ``gain`` from time ``start``,
    linearly over ``duration`` seconds. Events ``dim_start@gain`` and
    ``dim_end@gain`` (the same frame when duration is 0)."""

    gain: float = 0.5
    start: float = 4.0
    duration: float = 0.0


@dataclass
class Lamp:
    """A lamp at ``bearing`` switched on at ``on`` and off at ``off`` (None:
    stays on): the light in its sector rises by ``gain`` times the room light
    at its centre, falling off as a Gaussian of ``spread`` degrees in bearing;
    ``colour`` (B, G, R) multiplies it (default warm); ``glow`` draws the lamp
    itself as a bright spot at ``elevation``. Events ``lamp_on@bearing``,
    ``lamp_off@bearing``."""

    bearing: float = 90.0
    on: float = 4.0
    off: float | None = None
    gain: float = 0.8
    spread: float = 30.0
    elevation: float = 15.0
    colour: tuple[float, float, float] = (0.8, 0.95, 1.15)
    glow: bool = True


@dataclass
class Flicker:
    """Mains flicker from ``start`` to ``end`` (None: to the end): the light
    varies by up to ``depth`` (relative) at ``frequency`` Hz, sampled at the
    frame times with a random phase jitter (``jitter`` of a period) per frame,
    so at 15 fps 100 Hz aliases into a few Hz. ``bearing`` None: all the room
    light (it enters ``Frame.gain``); a bearing: only the sector around it
    (Gaussian of ``spread`` degrees), a flickering lamp. Events
    ``flicker_start`` / ``flicker_end`` (``@bearing`` for a sector)."""

    depth: float = 0.3
    frequency: float = 100.0
    start: float = 2.0
    end: float | None = None
    bearing: float | None = None
    spread: float = 30.0
    jitter: float = 0.15


@dataclass
class Drift:
    """Slow daylight drift from ``start`` to ``end`` (None: the end of the
    run): the room light goes smoothly to ``gain`` and its colour by the
    (B, G, R) factors ``colour``. Events ``drift_start`` / ``drift_end``."""

    gain: float = 0.6
    start: float = 0.0
    end: float | None = None
    colour: tuple[float, float, float] = (0.9, 1.0, 1.1)


@dataclass
class ExposureJump:
    """The camera's auto exposure changes its gain by the factor ``gain`` at
    ``time`` (everything, lamps included). Event ``exposure@gain``."""

    time: float = 4.0
    gain: float = 1.5


@dataclass
class Patch:
    """A moving shadow (``gain`` < 0) or sun patch (``gain`` > 0): a soft
    elliptical change of the light by the factor ``1 + gain`` at its centre,
    ``size`` = (bearing, elevation) standard deviations in degrees, centred at
    ``elevation`` and at ``bearing + speed * (t - start)``, from ``start`` to
    ``end``. Events ``shadow_on@b`` / ``shadow_off@b`` (``sun_...`` for
    gain > 0) with the bearing at that time."""

    bearing: float = 0.0
    speed: float = 10.0
    gain: float = -0.5
    elevation: float = -10.0
    size: tuple[float, float] = (12.0, 20.0)
    start: float = 0.0
    end: float | None = None


Lighting = Union[Dimming, Lamp, Flicker, Drift, ExposureJump, Patch]


def _bump(grid_b, grid_e, bearing, elevation, sb, se):
    """A Gaussian bump on the lighting grid (separable: grid_b[0] and grid_e[:, 0]
    are its bearings and elevations); elevation None: constant in elevation."""
    db = wrap_degrees(grid_b[0] - bearing)
    out = np.exp(-0.5 * (db / sb) ** 2).astype(np.float32)[None, :]
    if elevation is None:
        return np.repeat(out, grid_e.shape[0], axis=0)
    ev = np.exp(-0.5 * ((grid_e[:, 0] - elevation) / se) ** 2).astype(np.float32)
    return ev[:, None] * out


# the bearing and elevation of every cell of the lighting grid (read-only, shared)
_GRID_B, _GRID_E = np.meshgrid((np.arange(-LPAD, L_W + LPAD) + 0.5) * LRES - 180.0,
                               E_MAX - (np.arange(L_H) + 0.5) * LRES)
_GRID_B.setflags(write=False)
_GRID_E.setflags(write=False)


class _LightModel:
    """The lighting of a run of ``frames`` frames at ``fps``: the lighting
    grid (``_lb``, ``_le``: bearing and elevation of each cell), the static
    profile of each lamp and sector flicker (``static``, one per item of
    ``lighting``, None for the others), the events per frame (``events``)
    and the gains of frame i (:meth:`at`)."""

    def __init__(self, lighting: Sequence[Lighting], frames: int, fps: float) -> None:
        self.lighting = lighting
        self.frames = frames
        self.fps = fps
        self._lb, self._le = _GRID_B, _GRID_E
        self.static = []
        for L in self.lighting:
            if isinstance(L, Lamp):
                prof = _bump(self._lb, self._le, L.bearing, None, L.spread, 0)
                prof = prof * (0.55 + 0.45 * np.exp(-0.5 * ((self._le - L.elevation) / 25.0) ** 2)).astype(np.float32)
                if L.glow:
                    prof = prof + 6.0 * _bump(self._lb, self._le, L.bearing, L.elevation, 2.0, 2.0)
                self.static.append(prof[..., None] * np.asarray(L.colour, np.float32) * L.gain)
            elif isinstance(L, Flicker) and L.bearing is not None:
                self.static.append(_bump(self._lb, self._le, L.bearing, None, L.spread, 0))
            else:
                self.static.append(None)
        self.events = self._list_events()

    def _list_events(self) -> dict[int, list[str]]:
        """The events of the run: frame -> their texts, in the order of ``lighting``."""
        ev: dict[int, list[str]] = {}
        fps = self.fps

        def add(t, text):
            k = _frame_of(t, fps)
            if 0 <= k < self.frames:
                ev.setdefault(k, []).append(text)

        for L in self.lighting:
            if isinstance(L, Dimming):
                add(L.start, f"dim_start@{L.gain:.2f}")
                add(_frame_of(L.start, fps) / fps + L.duration, f"dim_end@{L.gain:.2f}")
            elif isinstance(L, Lamp):
                add(L.on, f"lamp_on@{_fmt(L.bearing)}")
                if L.off is not None:
                    add(L.off, f"lamp_off@{_fmt(L.bearing)}")
            elif isinstance(L, Flicker):
                tag = "" if L.bearing is None else f"@{_fmt(L.bearing)}"
                add(L.start, "flicker_start" + tag)
                if L.end is not None:
                    add(L.end, "flicker_end" + tag)
            elif isinstance(L, Drift):
                add(L.start, "drift_start")
                add(L.end if L.end is not None else (self.frames - 1) / fps, "drift_end")
            elif isinstance(L, ExposureJump):
                add(L.time, f"exposure@{L.gain:.2f}")
            elif isinstance(L, Patch):
                kind = "sun" if L.gain > 0 else "shadow"
                add(L.start, f"{kind}_on@{_fmt(wrap_degrees(L.bearing))}")
                if L.end is not None:
                    k = _frame_of(L.end, fps)
                    b = L.bearing + L.speed * (k / fps - _frame_of(L.start, fps) / fps)
                    add(L.end, f"{kind}_off@{_fmt(wrap_degrees(b))}")
        return ev

    def at(self, i: int, rng) -> tuple[np.ndarray | None, np.ndarray, float]:
        """(spatial gain grid (L_H x L_W+2 x 3) or None, per-channel global gain, Frame.gain)."""
        t = i / self.fps
        fps = self.fps
        ambient = 1.0
        colour: np.ndarray = np.ones(3, np.float32)  # (B, G, R) factors, float32 throughout
        exposure = 1.0
        grid_mul = None      # multiplies the room light
        grid_add = None      # lamps, added to the room light
        grid_all = None      # multiplies everything (sector flicker)
        for L, static in zip(self.lighting, self.static):
            if isinstance(L, Dimming):
                k = _frame_of(L.start, fps)
                if i >= k:
                    u = 1.0 if L.duration <= 0 else min(1.0, (t - k / fps) / L.duration)
                    ambient *= 1.0 + (L.gain - 1.0) * u
            elif isinstance(L, Drift):
                k0 = _frame_of(L.start, fps)
                k1 = _frame_of(L.end, fps) if L.end is not None else self.frames - 1
                if i >= k0:
                    u = 1.0 if k1 <= k0 else min(1.0, (i - k0) / (k1 - k0))
                    u = u * u * (3 - 2 * u)
                    ambient *= 1.0 + (L.gain - 1.0) * u
                    colour = colour * (1.0 + (np.asarray(L.colour, np.float32) - 1.0) * u)
            elif isinstance(L, ExposureJump):
                if i >= _frame_of(L.time, fps):
                    exposure *= L.gain
            elif isinstance(L, Flicker):
                active = i >= _frame_of(L.start, fps) and (L.end is None or i < _frame_of(L.end, fps))
                jit = float(rng.uniform(-0.5, 0.5)) * L.jitter       # always drawn: same stream
                if active:
                    m = 0.5 * (1.0 + math.sin(2 * math.pi * (L.frequency * t + jit)))
                    f = 1.0 - L.depth * m
                    if L.bearing is None:
                        ambient *= f
                    else:
                        g = 1.0 - L.depth * m * static
                        grid_all = g if grid_all is None else grid_all * g
            elif isinstance(L, Lamp):
                if i >= _frame_of(L.on, fps) and (L.off is None or i < _frame_of(L.off, fps)):
                    grid_add = static if grid_add is None else grid_add + static
            elif isinstance(L, Patch):
                k0 = _frame_of(L.start, fps)
                if i >= k0 and (L.end is None or i < _frame_of(L.end, fps)):
                    b = L.bearing + L.speed * (t - k0 / fps)
                    g = 1.0 + L.gain * _bump(self._lb, self._le, b, L.elevation, L.size[0], L.size[1])
                    grid_mul = g if grid_mul is None else grid_mul * g
        base = (ambient * colour).astype(np.float32)
        gain = exposure * ambient
        if grid_mul is None and grid_add is None and grid_all is None:
            return None, base * exposure, gain
        grid = np.ones((L_H, L_W + 2 * LPAD, 3), np.float32) * base
        if grid_mul is not None:
            grid *= grid_mul[..., None]
        if grid_add is not None:
            grid += grid_add
        if grid_all is not None:
            grid *= grid_all[..., None]
        return grid * np.float32(exposure), base * exposure, gain
