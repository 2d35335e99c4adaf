"""People and props: ``dpsym.simulate.people``.

:class:`Person` walks through the room along keyframes of (time, bearing,
distance); :class:`Prop` is a static, strongly symmetric object in the
background. Both are drawn as flat sprites facing the camera (a person's
look and its walking phases drawn from a seed) and composited into the
environment map at their bearing and distance, nearer ones over farther
ones (:func:`_composite`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import cv2
import numpy as np

from ..angles import wrap_degrees
from .maps import _EPS, E_MAX, ENV_H, ENV_W, PAD, RES, SPRITE_RES
from .room import _colour, _noise

N_PHASES = 8          # walking phases drawn per person
STRIDE = 1.4          # metres walked per full gait cycle


class _Sprite:
    """A flat figure (billboard) facing the camera, drawn at 1 cm per pixel:
    premultiplied BGRA float32, x = 0 (the figure's axis) at the middle column,
    z = 0 (the floor) at the bottom edge."""

    def __init__(self, bgra: np.ndarray, top: float):
        self.bgra = bgra
        self.top = top
        self.half = bgra.shape[1] * SPRITE_RES / 2


def _composite(env: np.ndarray, sprite: _Sprite, bearing: float, distance: float,
               cam_height: float) -> tuple[int, int, int, int] | None:
    """Draws `sprite` into the (padded, uint8 or float) map at `bearing`, `distance`.
    A 4-channel (float, premultiplied BGRA) map gets the alpha too (a layer to
    put over a still). Returns the rows r0..r1 and unwrapped columns c0..c1
    (column c is map column ``c % ENV_W + PAD``) it touched, None if nothing."""
    half = math.degrees(math.atan(sprite.half / distance))
    c0 = int(math.floor((bearing - half + 180.0) / RES - 0.5))
    c1 = int(math.ceil((bearing + half + 180.0) / RES - 0.5)) + 1
    cols = np.arange(c0, c1)
    alpha = np.radians((cols + 0.5) * RES - 180.0 - bearing)
    x = distance * np.tan(alpha)
    r = distance / np.cos(alpha)
    e_hi = math.degrees(math.atan2(sprite.top - cam_height, distance))
    e_lo = math.degrees(math.atan2(-cam_height, distance))
    r0 = max(0, int(math.floor((E_MAX - e_hi) / RES - 0.5)))
    r1 = min(ENV_H, int(math.ceil((E_MAX - e_lo) / RES - 0.5)) + 1)
    if r1 <= r0:
        return None
    e = np.radians(E_MAX - (np.arange(r0, r1) + 0.5) * RES)
    z = cam_height + r[None, :] * np.tan(e)[:, None]
    mx = np.broadcast_to(((x + sprite.half) / SPRITE_RES - 0.5)[None, :], z.shape).astype(np.float32)
    my = ((sprite.top - z) / SPRITE_RES - 0.5).astype(np.float32)
    patch = cv2.remap(sprite.bgra, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    a = patch[..., 3:4]
    dst_cols: slice | np.ndarray = slice(c0 + PAD, c1 + PAD) if 0 <= c0 and c1 <= ENV_W else (cols % ENV_W) + PAD
    dst = env[r0:r1, dst_cols].astype(np.float32)
    if env.shape[2] == 4:
        out = patch + (1.0 - a) * dst
    else:
        out = patch[..., :3] + (1.0 - a) * dst
    if env.dtype == np.uint8:
        out = np.clip(out + 0.5, 0, 255).astype(np.uint8)
    env[r0:r1, dst_cols] = out
    return r0, r1, c0, c1


def _finish_sprite(labels: np.ndarray, palette: dict, textures: dict, top: float, shade_w: float) -> _Sprite:
    """Supersampled label image -> premultiplied BGRA sprite at 1 cm."""
    h, w = labels.shape
    if labels.dtype == np.uint8 and all(np.asarray(c).dtype == np.float32 and np.shape(c) == (3,)
                                        for c in palette.values()) \
            and all(t.dtype == np.float32 and t.shape == (h, w) for t in textures.values()):
        # each label's colour times (1 + its texture) (1 for none), by table: the same float32
        # products per pixel as painting label by label
        lut = np.zeros((256, 3), np.float32)
        tex = np.zeros((h, w), np.float32)
        for lab, rgb in palette.items():
            lut[lab] = rgb
            t = textures.get(lab)
            if t is not None:
                np.copyto(tex, t, where=labels == lab)
        col = lut[labels]
        col *= (1.0 + tex)[..., None]
    else:
        col = np.zeros((h, w, 3), np.float32)
        for lab, rgb in palette.items():
            m = labels == lab
            if m.any():
                t = textures.get(lab)
                col[m] = rgb * (1.0 + t[m][:, None]) if t is not None else rgb
    xs = (np.arange(w) + 0.5) / w * 2 - 1                    # -1..1 over the sprite
    xm = np.clip(np.abs(xs) * (w * SPRITE_RES / 4) / max(shade_w / 2, 1e-3), 0, 1)
    col *= (1.0 - 0.22 * xm ** 2)[None, :, None].astype(np.float32)   # round body: darker sides
    a = (labels > 0).astype(np.float32)
    pm = np.empty((h, w, 4), np.float32)                     # premultiplied colour and alpha
    np.multiply(col, a[..., None], out=pm[..., :3])
    pm[..., 3] = a
    small = cv2.resize(pm, (w // 2, h // 2), interpolation=cv2.INTER_AREA)
    return _Sprite(np.ascontiguousarray(small, dtype=np.float32), top)


class _Phases(Sequence[_Sprite]):
    """The N_PHASES walking phases of a person, each drawn the first time it
    is asked for (a frame needs one; the look was drawn before)."""

    def __init__(self, draw) -> None:
        self._draw = draw
        self._done: dict[int, _Sprite] = {}

    def __len__(self) -> int:
        return N_PHASES

    def __getitem__(self, k):  # type: ignore[override]
        if isinstance(k, slice):
            return [self[j] for j in range(N_PHASES)[k]]
        k = range(N_PHASES)[k]
        sp = self._done.get(k)
        if sp is None:
            sp = self._done[k] = self._draw(k)
        return sp


def _person_sprites(rng, height: float, width: float) -> _Phases:
    """N_PHASES sprites of one person (walking phases, each drawn when first
    used); the look is drawn from rng (all of it, now)."""
    ss = 2
    scale = ss / SPRITE_RES                                  # pixels per metre, supersampled
    SW = max(1.0, width + 0.4)
    top = height + 0.03
    W = int(round(SW * scale)); H = int(round(top * scale))
    X = lambda x: int(round((x + SW / 2) * scale))
    Z = lambda z: int(round((top - z) * scale))
    skin = _colour(rng, rng.choice([(150, 180, 220), (110, 140, 190), (70, 95, 140), (50, 70, 100)]), 10)
    hair = _colour(rng, rng.choice([(20, 25, 30), (40, 60, 90), (30, 40, 50), (150, 170, 190)]), 10)
    shirt = rng.uniform(30, 230, 3).astype(np.float32)
    trousers = _colour(rng, rng.choice([(120, 70, 40), (40, 40, 40), (100, 120, 130), (60, 90, 110)]), 15)
    shoes = _colour(rng, (30, 30, 35), 10)
    logo = rng.uniform(20, 240, 3).astype(np.float32)
    bag = _colour(rng, rng.choice([(30, 60, 90), (20, 20, 20), (60, 40, 120)]), 10)
    palette = {1: skin, 2: hair, 3: shirt, 4: trousers, 5: shoes, 6: bag, 7: logo, 8: np.array([30, 30, 30], np.float32)}
    tex = {3: 0.06 * _noise(rng, (H, W), 1.5), 4: 0.08 * _noise(rng, (H, W), 0.0),
           6: 0.05 * _noise(rng, (H, W), 2.0), 2: 0.1 * _noise(rng, (H, W), 1.0)}
    if rng.random() < 0.4:                                  # horizontal stripes (symmetric)
        period = float(rng.uniform(0.04, 0.1)) * scale
        tex[3] = tex[3] + 0.25 * (np.sin(np.arange(H) * 2 * np.pi / period) > 0)[:, None].astype(np.float32)
    has_bag = rng.random() < 0.5
    bag_side = 1 if rng.random() < 0.5 else -1
    logo_x = float(rng.choice([-1, 1])) * float(rng.uniform(0.05, 0.1))
    arm = 0.085
    ws = width / 2 - arm                                     # half width of the torso at the shoulders
    zs = height - 0.26                                       # shoulders
    zh = 0.52 * height                                       # hips
    zhand = 0.43 * height

    def draw(k: int) -> _Sprite:
        ph = 2 * math.pi * k / N_PHASES
        lab = np.zeros((H, W), np.uint8)
        poly = lambda pts, v: cv2.fillPoly(lab, [np.array([(X(x), Z(z)) for x, z in pts], np.int32)], int(v))
        for side in (-1, 1):                                 # legs: the lifted foot swings
            lift = 0.07 * max(0.0, side * math.sin(ph))
            zf = 0.07 + lift
            poly([(0.0, zh + 0.02), (side * 0.88 * ws, zh + 0.02), (side * 0.15, zf), (side * 0.035, zf),
                  (side * 0.006, zh - 0.1), (0.0, zh - 0.1)], 4)
            cv2.ellipse(lab, (X(side * 0.095), Z(zf - 0.035)), (int(0.075 * scale), int(0.04 * scale)), 0, 0, 360, 5, -1)
        poly([(-ws + 0.03, zs + 0.03), (ws - 0.03, zs + 0.03), (ws, zs - 0.05), (0.88 * ws, zh - 0.05),
              (-0.88 * ws, zh - 0.05), (-ws, zs - 0.05)], 3)
        poly([(-0.04, zs + 0.06), (0.04, zs + 0.06), (0.04, zs), (-0.04, zs)], 1)      # neck
        for side in (-1, 1):                                 # arms: swing changes their apparent length
            zhd = zhand + 0.06 * max(0.0, -side * math.sin(ph))
            poly([(side * (ws - 0.02), zs + 0.02), (side * (ws + arm - 0.005), zs - 0.05),
                  (side * (ws + arm - 0.01), zhd + 0.08), (side * (ws + 0.005), zhd + 0.08)], 3)
            cv2.ellipse(lab, (X(side * (ws + arm / 2)), Z(zhd + 0.04)), (int(0.04 * scale), int(0.055 * scale)),
                        0, 0, 360, 1, -1)
        cv2.ellipse(lab, (X(0), Z(height - 0.115)), (int(0.085 * scale), int(0.115 * scale)), 0, 0, 360, 2, -1)
        cv2.ellipse(lab, (X(0), Z(height - 0.13)), (int(0.075 * scale), int(0.095 * scale)), 0, 0, 360, 1, -1)
        for side in (-1, 1):
            cv2.circle(lab, (X(side * 0.03), Z(height - 0.11)), int(0.011 * scale), 8, -1)
        cv2.rectangle(lab, (X(logo_x - 0.035), Z(zs - 0.06)), (X(logo_x + 0.035), Z(zs - 0.12)), 7, -1)
        if has_bag:
            bx = bag_side * (ws + arm * 0.3)
            poly([(bx - 0.09, zh + 0.12), (bx + 0.09, zh + 0.12), (bx + 0.09, zh - 0.12), (bx - 0.09, zh - 0.12)], 6)
            cv2.line(lab, (X(bx), Z(zh + 0.12)), (X(-bag_side * ws * 0.6), Z(zs + 0.02)), 6, max(1, int(0.02 * scale)))
        return _finish_sprite(lab, palette, tex, top, width)

    return _Phases(draw)


def _prop_sprite(kind: str, rng, height: float, width: float) -> _Sprite:
    """A strongly symmetric static object: 'vase' (an amphora on a pedestal),
    'column' or 'lamp' (a standard lamp)."""
    ss = 2
    scale = ss / SPRITE_RES
    SW = width + 0.2
    top = height + 0.02
    W = int(round(SW * scale)); H = int(round(top * scale))
    zz, xx = np.meshgrid(top - (np.arange(H) + 0.5) / scale, np.abs((np.arange(W) + 0.5) / scale - SW / 2),
                         indexing="ij")
    lab = np.zeros((H, W), np.uint8)
    c1 = _colour(rng, (90, 130, 180), 30); c2 = _colour(rng, (40, 60, 110), 20); c3 = _colour(rng, (220, 220, 215), 10)
    if kind == "vase":
        ped = height * 0.35
        lab[(zz < ped) & (xx < width * 0.3)] = 3
        lab[(zz < ped) & (zz > ped - 0.04) & (xx < width * 0.36)] = 3
        u = np.clip((zz - ped) / (height - ped), 0, 1)
        prof = width / 2 * (0.35 + 0.65 * np.sin(np.pi * np.clip(u * 1.1, 0, 1)) ** 1.5)
        prof = np.where(u > 0.85, width * 0.2, prof)
        body = (zz >= ped) & (xx < prof)
        lab[body] = 1
        bands = body & ((np.floor(u * 9) % 2) == 0)
        lab[bands] = 2
    elif kind == "column":
        lab[xx < width * 0.35] = 3
        lab[((zz < 0.12) | (zz > height - 0.12)) & (xx < width / 2)] = 2
        lab[(xx < width * 0.35) & (np.abs(((xx / (width * 0.35) * 5) % 1) - 0.5) < 0.12)] = 1
    else:  # a standard lamp
        lab[(zz < 0.04) & (xx < width * 0.3)] = 2
        lab[(xx < 0.015)] = 2
        shade = (zz > height - 0.35) & (xx < width / 2 * (0.6 + 0.4 * (height - zz) / 0.35))
        lab[shade] = 1
        lab[zz > height] = 0
    lab[zz > height] = 0
    palette = {1: c1, 2: c2, 3: c3}
    tex = {1: 0.04 * _noise(rng, (H, W), 2.0), 3: 0.04 * _noise(rng, (H, W), 1.0)}
    return _finish_sprite(lab, palette, tex, top, width)


def _sorted_path(path) -> np.ndarray:
    """Keyframes (time, bearing, distance) as an N x 3 float64 array in time order (stable)."""
    p = np.asarray(path, np.float64).reshape(-1, 3)
    return p if len(p) == 1 else p[np.argsort(p[:, 0], kind="stable")]


def _state_of(p: np.ndarray, t: float) -> tuple[float, float]:
    """(bearing wrapped into [-180, 180), distance) at time t on the sorted keyframes p."""
    if len(p) == 1:
        return float(wrap_degrees(p[0, 1])), float(p[0, 2])
    return float(wrap_degrees(np.interp(t, p[:, 0], p[:, 1]))), float(np.interp(t, p[:, 0], p[:, 2]))


@dataclass
class Person:
    """A person walking through the room.

    ``path``: keyframes ``(time s, bearing deg, distance m)``, linearly
    interpolated (bearings are not wrapped, so 100 -> 370 walks 270 degrees
    clockwise through the seam), held before the first and after the last.
    The person is in the room for ``enter <= t < leave`` (None: always).
    ``height`` and ``width`` (full width at the shoulders, arms included) in
    metres; the angular width in the ground truth is ``2 atan(width / 2d)``.
    ``look`` seeds the clothes and the asymmetries (a logo off the axis, a bag
    on one side, the swing of arms and legs); None: from the simulation's seed
    and the person's index.
    """

    path: Sequence[tuple[float, float, float]] = ((0.0, 0.0, 2.5),)
    height: float = 1.75
    width: float = 0.5
    enter: float | None = None
    leave: float | None = None
    look: int | None = None

    @classmethod
    def walking(cls, bearing: float, distance: float, speed: float = 20.0, radial_speed: float = 0.0,
                start: float = 0.0, duration: float = 3600.0, **kwargs) -> "Person":
        """Walking round the camera from ``bearing`` at ``speed`` degrees per second
        (positive: increasing bearing) and ``radial_speed`` metres per second,
        from time ``start`` for ``duration`` seconds (then standing)."""
        end_d = max(0.5, distance + radial_speed * duration)
        return cls(path=((start, bearing, distance), (start + duration, bearing + speed * duration, end_d)), **kwargs)

    @classmethod
    def standing(cls, bearing: float, distance: float, **kwargs) -> "Person":
        return cls(path=((0.0, bearing, distance),), **kwargs)

    @classmethod
    def line(cls, start: tuple[float, float], end: tuple[float, float], t0: float, t1: float,
             step: float = 0.05, **kwargs) -> "Person":
        """Walking in a straight line between two floor points (x, y) in metres
        (see the world coordinates of :mod:`dpsym.simulate`) from time t0 to t1."""
        n = max(2, int(math.ceil((t1 - t0) / step)) + 1)
        ts = np.linspace(t0, t1, n)
        xs = np.linspace(start[0], end[0], n); ys = np.linspace(start[1], end[1], n)
        b = np.degrees(np.unwrap(np.arctan2(ys, xs)))
        d = np.hypot(xs, ys)
        return cls(path=tuple((float(t), float(bb), float(dd)) for t, bb, dd in zip(ts, b, d)), **kwargs)

    def state(self, t: float) -> tuple[float, float]:
        """(bearing wrapped into [-180, 180), distance) at time t."""
        return _state_of(_sorted_path(self.path), t)

    def present(self, t: float) -> bool:
        return (self.enter is None or t >= self.enter - _EPS) and (self.leave is None or t < self.leave - _EPS)


@dataclass
class Prop:
    """A static, strongly symmetric object standing in the room (part of the
    background, not in the ground truth): ``kind`` 'vase', 'column' or 'lamp'."""

    bearing: float
    distance: float
    kind: str = "vase"
    height: float = 1.4
    width: float = 0.5
