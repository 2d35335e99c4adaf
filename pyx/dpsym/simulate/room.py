"""The rooms of the simulator: ``dpsym.simulate.room``.

:class:`Room` is a rectangular room around the camera; :func:`_build_room`
furnishes it from the seed (:func:`_furnish`: walls with doors, windows,
shelves, cabinets, desks, sofas, pictures and whiteboards drawn on metric
canvases; a floor and a ceiling) and projects it around the camera
(:func:`_project`) as the equirectangular environment map
(:mod:`dpsym.simulate.maps`). Both are kept in small caches: the
furnishing per room size and seed (:func:`_furnishing`: every camera
position of a route's area shares it), the map per room, camera position
and seed (:func:`_room_env`, with its padded uint8 copy :func:`_room_env_u8`).
``_noise`` and ``_colour`` are the texture helpers the people use too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ..angles import wrap_degrees
from .maps import E_MAX, ENV_H, ENV_W, PAD, RES, SPRITE_RES


# ----------------------------------------------------------------------------- textures

def _noise(rng, shape, sigma, amp=1.0):
    """Blurred Gaussian noise of standard deviation ~amp (float32)."""
    n = rng.standard_normal(shape).astype(np.float32)
    if sigma > 0:
        n = cv2.GaussianBlur(n, (0, 0), sigma)
        s = float(n.std()) or 1.0
        n *= 1.0 / s
    if amp != 1.0:
        n *= amp
    return n


def _colour(rng, base, spread=20.0):
    return np.clip(np.asarray(base, np.float32) + rng.normal(0, spread, 3), 5, 250).astype(np.float32)


class _Canvas:
    """A metric canvas (1 cm per pixel, BGR float32): x to the right, z up,
    z = 0 at the bottom row."""

    def __init__(self, width_m: float, height_m: float, colour, rng):
        self.h = int(math.ceil(height_m / SPRITE_RES))
        self.w = int(math.ceil(width_m / SPRITE_RES))
        self.img = np.empty((self.h, self.w, 3), np.float32)
        self.img[:] = colour
        self.rng = rng

    def _box(self, x0, z0, x1, z1):
        c0 = int(round(x0 / SPRITE_RES)); c1 = int(round(x1 / SPRITE_RES))
        r0 = int(round(self.h - z1 / SPRITE_RES)); r1 = int(round(self.h - z0 / SPRITE_RES))
        return max(r0, 0), min(r1, self.h), max(c0, 0), min(c1, self.w)

    def rect(self, x0, z0, x1, z1, colour, grain=0.0, grain_sigma=(1.0, 1.0)):
        r0, r1, c0, c1 = self._box(x0, z0, x1, z1)
        if r1 <= r0 or c1 <= c0:
            return
        col = np.asarray(colour, np.float32)
        if grain > 0:
            n = self.rng.standard_normal((r1 - r0, c1 - c0)).astype(np.float32)
            n = cv2.GaussianBlur(n, (0, 0), sigmaX=grain_sigma[0], sigmaY=grain_sigma[1])
            n *= grain / (float(n.std()) or 1.0)
            self.img[r0:r1, c0:c1] = col * (1.0 + n[..., None])
        else:
            self.img[r0:r1, c0:c1] = col

    def circle(self, x, z, r, colour):
        cv2.circle(self.img, (int(round(x / SPRITE_RES)), int(round(self.h - z / SPRITE_RES))),
                   max(1, int(round(r / SPRITE_RES))), tuple(float(c) for c in colour), -1, cv2.LINE_AA)

    def frame(self, x0, z0, x1, z1, t, colour):
        self.rect(x0, z0, x1, z0 + t, colour)
        self.rect(x0, z1 - t, x1, z1, colour)
        self.rect(x0, z0, x0 + t, z1, colour)
        self.rect(x1 - t, z0, x1, z1, colour)


class _Measure:
    """A canvas that draws nothing: an item drawn on it returns its width (what
    it draws from its own rng does not depend on the canvas, and every box is
    empty, so nothing is textured)."""

    h = w = 0

    def _box(self, x0, z0, x1, z1):
        return 0, 0, 0, 0

    def rect(self, *args, **kwargs):
        pass

    def circle(self, *args):
        pass

    def frame(self, *args):
        pass


# Wall items: each draws itself at position x (left edge) on a wall canvas.

def _door(c, x, rng, wall):
    w, h = 0.9, 2.05
    wood = rng.random() < 0.5
    leaf = _colour(rng, (60, 100, 150) if wood else (215, 215, 210), 15)
    trim = _colour(rng, (230, 230, 228), 5)
    c.rect(x - 0.07, 0, x + w + 0.07, h + 0.07, trim)
    c.rect(x, 0, x + w, h, leaf, grain=0.06 if wood else 0.02, grain_sigma=(0.6, 12.0))
    shade = leaf * 0.82
    for (z0, z1) in ((0.2, 0.95), (1.1, 1.9)):
        c.frame(x + 0.12, z0, x + w - 0.12, z1, 0.025, shade)
    knob_x = x + (w - 0.09 if rng.random() < 0.5 else 0.09)
    c.circle(knob_x, 1.0, 0.03, (60, 140, 170))
    c.rect(knob_x - 0.012, 1.04, knob_x + 0.012, 1.12, (60, 120, 150))
    sx = x + w + 0.22 if knob_x > x + w / 2 else x - 0.30
    c.rect(sx, 1.0, sx + 0.08, 1.1, (235, 235, 235))        # light switch
    return w


def _window(c, x, rng, wall):
    w = float(rng.uniform(1.0, 1.8)); sill = float(rng.uniform(0.85, 0.95)); h = float(rng.uniform(1.2, 1.45))
    frame = _colour(rng, (238, 238, 236), 4)
    # curtains, left and right
    cur = _colour(rng, rng.choice([(70, 90, 160), (140, 120, 80), (90, 140, 100), (180, 180, 190)]), 15)
    cw = float(rng.uniform(0.25, 0.4))
    for cx0 in (x - cw - 0.05, x + w + 0.05):
        c.rect(cx0, sill - 0.15, cx0 + cw, sill + h + 0.2, cur, grain=0.15, grain_sigma=(2.5, 40.0))
    c.rect(x, sill, x + w, sill + h, frame)
    panes = 2 if w < 1.4 else 3
    pw = (w - 0.05 * (panes + 1)) / panes
    for k in range(panes):
        px0 = x + 0.05 + k * (pw + 0.05)
        r0, r1, c0, c1 = c._box(px0, sill + 0.05, px0 + pw, sill + h - 0.05)
        if r1 <= r0 or c1 <= c0:
            continue
        rows = np.linspace(0.0, 1.0, r1 - r0, dtype=np.float32)[:, None, None]
        sky = np.array([250, 235, 215], np.float32) * (1 - rows) + np.array([235, 230, 220], np.float32) * rows
        out = np.broadcast_to(sky, (r1 - r0, c1 - c0, 3)).copy()
        trees = _noise(rng, (r1 - r0, c1 - c0), 6.0)
        mask = (trees + 2.2 * rows[..., 0] - 1.3) > 0
        out[mask] = np.array([60, 120, 80], np.float32) * (1 + 0.15 * trees[mask, None])
        c.img[r0:r1, c0:c1] = out
        c.rect(px0 + pw / 2 - 0.012, sill + 0.05, px0 + pw / 2 + 0.012, sill + h - 0.05, frame)   # muntin
    c.rect(x - 0.06, sill - 0.05, x + w + 0.06, sill, frame * 0.95)        # sill
    if rng.random() < 0.7:                                                  # radiator
        rw = min(w, 1.0); rx = x + (w - rw) / 2
        c.rect(rx, 0.15, rx + rw, 0.65, (225, 225, 225))
        for k in range(int(rw / 0.06)):
            fx = rx + 0.02 + k * 0.06
            c.rect(fx, 0.18, fx + 0.015, 0.62, (190, 190, 190))
    return w


def _shelf(c, x, rng, wall):
    w = float(rng.uniform(0.8, 1.2)); h = float(rng.uniform(1.8, 2.1))
    wood = _colour(rng, (50, 90, 130), 20)
    c.rect(x, 0, x + w, h, wood * 0.55)
    t = 0.025
    n = int(rng.integers(4, 7))
    step = (h - 0.1) / n
    for k in range(n):
        z0 = 0.08 + k * step
        bx = x + t
        while bx < x + w - t - 0.02:
            bw = float(rng.uniform(0.018, 0.055))
            if rng.random() < 0.08:
                bx += float(rng.uniform(0.05, 0.15))
                continue
            bh = float(rng.uniform(0.55, 0.9)) * (step - t)
            col = rng.uniform(30, 220, 3)
            c.rect(bx, z0 + t, min(bx + bw, x + w - t), z0 + t + bh, col, grain=0.05)
            bx += bw + 0.003
        c.rect(x, z0, x + w, z0 + t, wood, grain=0.08, grain_sigma=(8.0, 0.5))
    c.rect(x, 0, x + t, h, wood, grain=0.08, grain_sigma=(0.5, 8.0))
    c.rect(x + w - t, 0, x + w, h, wood, grain=0.08, grain_sigma=(0.5, 8.0))
    c.rect(x, h - t, x + w, h, wood)
    return w


def _cabinet(c, x, rng, wall):
    w = float(rng.uniform(0.8, 1.3)); h = float(rng.uniform(0.8, 0.95))
    body = _colour(rng, rng.choice([(200, 200, 198), (60, 100, 140), (110, 110, 115)]), 12)
    c.rect(x, 0.05, x + w, h, body, grain=0.03)
    c.rect(x - 0.02, h, x + w + 0.02, h + 0.03, body * 0.8)
    c.rect(x + 0.02, 0, x + w - 0.02, 0.05, body * 0.4)
    c.rect(x + w / 2 - 0.004, 0.08, x + w / 2 + 0.004, h - 0.03, body * 0.6)
    for hx in (x + w / 2 - 0.06, x + w / 2 + 0.045):
        c.rect(hx, h - 0.3, hx + 0.015, h - 0.12, (40, 40, 40))
    if rng.random() < 0.5:                                                  # a television
        tw = min(w - 0.1, float(rng.uniform(0.7, 1.0)))
        tx = x + (w - tw) / 2
        c.rect(tx + tw / 2 - 0.1, h + 0.03, tx + tw / 2 + 0.1, h + 0.07, (30, 30, 30))
        c.rect(tx, h + 0.07, tx + tw, h + 0.07 + 0.56 * tw, (25, 25, 28))
        c.rect(tx + 0.015, h + 0.085, tx + tw - 0.015, h + 0.055 + 0.56 * tw, (45, 40, 38), grain=0.1)
    elif rng.random() < 0.6:                                                # a plant
        pot = _colour(rng, (60, 80, 160), 15)
        px = x + float(rng.uniform(0.2, w - 0.2))
        c.rect(px - 0.1, h + 0.03, px + 0.1, h + 0.25, pot)
        for _ in range(25):
            c.circle(px + float(rng.normal(0, 0.1)), h + 0.35 + float(rng.normal(0, 0.12)),
                     float(rng.uniform(0.03, 0.07)), _colour(rng, (50, 130, 60), 20))
    return w


def _desk(c, x, rng, wall):
    w = float(rng.uniform(1.2, 1.6))
    top = _colour(rng, (120, 150, 170), 20)
    c.rect(x, 0.72, x + w, 0.76, top, grain=0.05, grain_sigma=(10.0, 0.5))
    for lx in (x + 0.03, x + w - 0.07):
        c.rect(lx, 0, lx + 0.04, 0.72, top * 0.6)
    mw = float(rng.uniform(0.45, 0.6)); mx = x + w / 2 - mw / 2 + float(rng.uniform(-0.15, 0.15))
    c.rect(mx + mw / 2 - 0.03, 0.76, mx + mw / 2 + 0.03, 0.88, (30, 30, 30))
    c.rect(mx, 0.88, mx + mw, 0.88 + 0.6 * mw, (20, 20, 22))
    c.rect(mx + 0.012, 0.892, mx + mw - 0.012, 0.868 + 0.6 * mw, (110, 90, 70), grain=0.2, grain_sigma=(3, 3))
    chx = x + w / 2 + float(rng.uniform(-0.3, 0.3))
    seat = _colour(rng, (40, 40, 45), 10)
    c.rect(chx - 0.22, 0.42, chx + 0.22, 0.48, seat)
    c.rect(chx - 0.2, 0.48, chx + 0.2, 1.0, seat * 1.2, grain=0.05)
    c.rect(chx - 0.02, 0.1, chx + 0.02, 0.42, (60, 60, 60))
    c.rect(chx - 0.25, 0.05, chx + 0.25, 0.09, (60, 60, 60))
    return w


def _sofa(c, x, rng, wall):
    w = float(rng.uniform(1.8, 2.3))
    cloth = _colour(rng, rng.choice([(80, 70, 60), (120, 60, 50), (60, 90, 60), (150, 150, 155)]), 15)
    c.rect(x, 0.1, x + w, 0.85, cloth * 0.85, grain=0.06)
    c.rect(x, 0.1, x + 0.18, 0.62, cloth * 0.75, grain=0.06)
    c.rect(x + w - 0.18, 0.1, x + w, 0.62, cloth * 0.75, grain=0.06)
    n = 2 if w < 2.0 else 3
    cw = (w - 0.36) / n
    for k in range(n):
        c.rect(x + 0.18 + k * cw + 0.01, 0.42, x + 0.18 + (k + 1) * cw - 0.01, 0.52, cloth, grain=0.05)
    for lx in (x + 0.05, x + w - 0.09):
        c.rect(lx, 0, lx + 0.04, 0.1, (30, 30, 30))
    return w


def _picture(c, x, rng, wall):
    w = float(rng.uniform(0.4, 0.9)); h = w * float(rng.uniform(0.6, 1.3)); z0 = float(rng.uniform(1.25, 1.6))
    c.rect(x, z0, x + w, z0 + h, _colour(rng, (40, 50, 60), 20))
    r0, r1, c0, c1 = c._box(x + 0.03, z0 + 0.03, x + w - 0.03, z0 + h - 0.03)
    if r1 > r0 and c1 > c0:
        art = np.stack([_noise(rng, (r1 - r0, c1 - c0), float(rng.uniform(2, 12))) for _ in range(3)], -1)
        c.img[r0:r1, c0:c1] = np.clip(rng.uniform(60, 190, 3) + 45 * art, 0, 255)
    return w


def _whiteboard(c, x, rng, wall):
    w = float(rng.uniform(1.2, 1.8))
    c.rect(x, 0.9, x + w, 2.0, (200, 200, 200))
    c.rect(x + 0.02, 0.92, x + w - 0.02, 1.98, (240, 242, 242))
    for _ in range(int(rng.integers(4, 10))):
        sx = x + float(rng.uniform(0.1, w - 0.5)); sz = float(rng.uniform(1.1, 1.9))
        c.rect(sx, sz, sx + float(rng.uniform(0.1, 0.4)), sz + 0.015, rng.choice([(160, 60, 40), (40, 40, 170), (40, 40, 40)]))
    c.rect(x, 0.88, x + w, 0.9, (150, 150, 150))
    return w


_ITEMS = {"door": _door, "window": _window, "shelf": _shelf, "cabinet": _cabinet, "desk": _desk,
          "sofa": _sofa, "picture": _picture, "whiteboard": _whiteboard}
_ITEM_P = {"shelf": 3, "cabinet": 3, "desk": 2, "sofa": 1.5, "picture": 2.5, "whiteboard": 1, "window": 2, "door": 0.7}


@dataclass
class Room:
    """A rectangular room around the camera: ``depth`` (along bearing 0) and
    ``width`` (along bearing 90) in metres, the camera at ``offset`` (x, y)
    from the room's centre, ``ceiling`` height. ``Room.generate(seed)`` picks
    them; the furniture is generated from the simulation's seed. ``variant``
    (None: none) makes a look-alike copy: the same furnishing, with two or
    three pictures drawn from ``variant`` hung over it (a route's look-alike
    corridors, :data:`dpsym.simulate.routes.ROUTES`)."""

    depth: float = 9.0
    width: float = 8.0
    offset: tuple[float, float] = (0.0, 0.0)
    ceiling: float = 2.7
    variant: int | None = None

    @classmethod
    def generate(cls, seed: int = 0) -> "Room":
        rng = np.random.default_rng([seed, 10])
        return cls(depth=float(rng.uniform(8.0, 10.0)), width=float(rng.uniform(7.0, 9.0)),
                   offset=(float(rng.uniform(-0.4, 0.4)), float(rng.uniform(-0.4, 0.4))),
                   ceiling=float(rng.uniform(2.6, 2.9)))

    def bounds(self) -> tuple[float, float, float, float]:
        """(x_back, x_front, y_left, y_right) relative to the camera (x_back, y_left < 0)."""
        ox, oy = self.offset
        return (-self.depth / 2 - ox, self.depth / 2 - ox, -self.width / 2 - oy, self.width / 2 - oy)

    def wall_distance(self, bearing) -> np.ndarray:
        """Horizontal distance from the camera to the wall along ``bearing`` (degrees)."""
        xb, xf, yl, yr = self.bounds()
        b = np.radians(np.asarray(bearing, np.float64))
        cb, sb = np.cos(b), np.sin(b)
        with np.errstate(divide="ignore", invalid="ignore"):
            tx = np.where(cb > 1e-12, xf / cb, np.where(cb < -1e-12, xb / cb, np.inf))
            ty = np.where(sb > 1e-12, yr / sb, np.where(sb < -1e-12, yl / sb, np.inf))
        return np.minimum(tx, ty)


@dataclass
class _Furnishing:
    """What a room's seed draws, independent of where the camera stands in it:
    the wall strip (the four wall canvases side by side, clockwise from
    above, blurred), the wall starts along it, the floor and ceiling
    canvases, the wall items (``kind``, ``wall``, ``s`` along their wall,
    ``width``) and the robot's top plate texture (``plate``, ENV_H x ENV_W).
    Read-only once built; every camera position in a room of the same size
    and seed shares it (:func:`_furnishing`)."""

    strip: np.ndarray
    starts: np.ndarray
    floor: np.ndarray
    ceil: np.ndarray
    items: list
    plate: np.ndarray


def _furnish(room: Room, rng) -> _Furnishing:
    """The room's furnishing drawn from rng (what :func:`_build_room` draws
    before it projects the room around the camera, in the same order)."""
    xb, xf, yl, yr = room.bounds()
    Wy, Wx = yr - yl, xf - xb
    lengths = [Wy, Wx, Wy, Wx]                 # front, right, back, left (clockwise from above)
    Hc = room.ceiling
    paint = _colour(rng, rng.choice([(200, 205, 210), (180, 200, 215), (205, 200, 185), (190, 205, 195)]), 8)
    walls, items, canvases = [], [], []
    door_wall = int(rng.integers(4)); window_wall = (door_wall + int(rng.integers(1, 4))) % 4
    kinds = list(_ITEM_P); weights = np.array([_ITEM_P[k] for k in kinds], float); weights /= weights.sum()
    for k, L in enumerate(lengths):
        c = _Canvas(L, Hc, paint * float(rng.uniform(0.88, 1.04)), rng)
        c.img *= 1.0 + 0.03 * _noise(rng, (c.h, c.w), 25.0)[..., None] + 0.015 * _noise(rng, (c.h, c.w), 1.0)[..., None]
        x = float(rng.uniform(0.3, 0.9))
        forced = ["door"] if k == door_wall else []
        if k == window_wall:
            forced.append("window")
        while x < L - 0.5:
            kind = forced.pop(0) if forced else str(rng.choice(kinds, p=weights))
            fn = _ITEMS[kind]
            seed_item = int(rng.integers(1 << 62))
            w = fn(_Measure(), 0.5, np.random.default_rng(seed_item), k)   # measure the width first
            if x + w + 0.45 > L:
                if kind in ("door", "window") and w < L - 0.9:
                    x = max(0.45, L - 0.45 - w)
                else:
                    break
            fn(c, x, np.random.default_rng(seed_item), k)
            items.append({"kind": kind, "wall": k, "s": x, "width": w})
            x += w + float(rng.uniform(0.25, 1.2))
        c.rect(0, 0, L, 0.08, paint * 0.7)                          # skirting board
        c.rect(0, Hc - 0.04, L, Hc, paint * 1.05)                   # cornice
        for _ in range(int(rng.integers(0, 3))):                    # sockets
            sx = float(rng.uniform(0.2, L - 0.2))
            c.rect(sx, 0.28, sx + 0.08, 0.36, (238, 238, 238))
        c.img[:, :2] *= 0.75                                         # the corner
        walls.append(c.img)
        canvases.append(c)
    if room.variant is not None:                                     # a look-alike copy's own pictures
        vrng = np.random.default_rng([int(room.variant), 11])
        for _ in range(int(vrng.integers(2, 4))):
            k = int(vrng.integers(4))
            if lengths[k] < 1.4:
                k = int(np.argmax(lengths))
            x = float(vrng.uniform(0.3, lengths[k] - 1.0))
            w = _picture(canvases[k], x, vrng, k)
            items.append({"kind": "picture", "wall": k, "s": x, "width": w})
    strip = np.concatenate(walls, axis=1)
    strip = np.asarray(cv2.GaussianBlur(strip, (0, 0), 0.6), np.float32)
    starts = np.cumsum([0.0] + lengths[:-1])

    # floor and ceiling canvases over the room's rectangle (column = y - yl, row = xf - x)
    fw, fh = int(math.ceil(Wy / SPRITE_RES)), int(math.ceil(Wx / SPRITE_RES))
    wood = rng.random() < 0.6
    if wood:
        plank = _colour(rng, (70, 110, 150), 15)
        floor = np.empty((fh, fw, 3), np.float32); floor[:] = plank
        pw = int(round(0.15 / SPRITE_RES))
        var = 1.0 + 0.08 * rng.standard_normal(fw // pw + 1).astype(np.float32)
        floor *= np.repeat(var, pw)[:fw][None, :, None]
        floor *= 1.0 + 0.06 * _noise(rng, (fh, fw), 0.0)[..., None]
        floor = np.asarray(cv2.GaussianBlur(floor, (0, 0), sigmaX=0.5, sigmaY=6.0), np.float32)
        floor[:, ::pw] *= 0.75
    else:
        tile = _colour(rng, (150, 150, 150), 25)
        floor = np.empty((fh, fw, 3), np.float32); floor[:] = tile
        floor *= 1.0 + 0.05 * _noise(rng, (fh, fw), 2.0)[..., None]
        tp = int(round(0.4 / SPRITE_RES))
        floor[:, ::tp] *= 0.55; floor[::tp, :] *= 0.55
    if rng.random() < 0.6:                                           # a rug with a symmetric border
        rw, rh = int(rng.integers(150, 250)), int(rng.integers(100, 200))
        r0, c0 = int(rng.integers(0, max(1, fh - rh))), int(rng.integers(0, max(1, fw - rw)))
        rc = _colour(rng, (60, 60, 140), 30)
        floor[r0:r0 + rh, c0:c0 + rw] = rc
        floor[r0 + 10:r0 + rh - 10, c0 + 10:c0 + rw - 10] = rc * 1.5
        floor[r0 + 20:r0 + rh - 20, c0 + 20:c0 + rw - 20] = rc
    floor = np.clip(floor, 0, 255)
    ceil = np.empty_like(floor); ceil[:] = 232.0
    ceil *= 1.0 + 0.02 * _noise(rng, (fh, fw), 15.0)[..., None]
    for _ in range(int(rng.integers(2, 5))):                         # light panels
        pr, pc = int(rng.integers(0, max(1, fh - 60))), int(rng.integers(0, max(1, fw - 120)))
        ceil[pr:pr + 60, pc:pc + 120] = 200.0
        ceil[pr + 4:pr + 56, pc + 4:pc + 116] = 250.0

    # the robot's top plate (the last draw)
    plate = np.float32(70.0) * (1.0 + 0.05 * _noise(rng, (ENV_H, ENV_W), 3.0))
    for arr in (strip, floor, ceil, plate):
        arr.setflags(write=False)
    return _Furnishing(strip, starts, floor, ceil, items, plate)


# the rows of the environment map (elevations) and its columns (bearings), in radians
_EROW = np.radians(E_MAX - (np.arange(ENV_H) + 0.5) * RES)
_BCOL = np.radians((np.arange(ENV_W) + 0.5) * RES - 180.0)
# the robot's top plate: the rows below -50 degrees (the bottom of the map), and its bolts
_ROBOT_ROW = int(np.count_nonzero(~(_EROW < math.radians(-50.0))))
_BOLT = ((np.abs(((np.degrees(_BCOL) + 180) % 45) - 22.5) < 0.6)[None, :]
         & (np.abs(np.degrees(_EROW) + 56) < 0.8)[:, None])
assert bool(np.all(_EROW[_ROBOT_ROW:] < math.radians(-50.0))) and not _BOLT[:_ROBOT_ROW].any()


def _project(room: Room, cam_height: float, f: _Furnishing) -> tuple[np.ndarray, list[dict]]:
    """The environment map (float32 ENV_H x ENV_W x 3) of the furnished room
    seen from the camera at ``room.offset`` and ``cam_height``, and its item
    list (with each item's bearing and distance from the camera).

    Per pixel the same float64 arithmetic as over the full (bearing,
    elevation) grid, but what depends only on the bearing (the wall
    distance, the wall coordinate) is computed per column, what depends only
    on the elevation per row, the floor and the ceiling only on the rows
    that see them, and nothing above the robot's plate rows (which cover
    them): the same map bit for bit."""
    xb, xf, yl, yr = room.bounds()
    Hc = room.ceiling
    starts = f.starts
    R = _ROBOT_ROW
    cb, sb = np.cos(_BCOL), np.sin(_BCOL)                    # per column
    D = room.wall_distance(np.degrees(_BCOL))
    tE = np.tan(_EROW[:R])                                   # per row, above the plate
    Z = cam_height + D[None, :] * tE[:, None]
    px, py = D * cb, D * sb
    # wall coordinate s (clockwise from above)
    s = np.where(np.isclose(px, xf), (py - yl),
        np.where(np.isclose(py, yr), starts[1] + (xf - px),
        np.where(np.isclose(px, xb), starts[2] + (yr - py), starts[3] + (px - xb))))
    below, above = Z < 0, Z > Hc
    env = np.empty((ENV_H, ENV_W, 3), np.float32)
    top = env[:R]
    # the walls: on the rows where some column sees a wall (every other row is all floor or all
    # ceiling, drawn below)
    wall_rows = np.flatnonzero((~(below | above)).any(axis=1))
    if wall_rows.size:
        w0, w1 = int(wall_rows[0]), int(wall_rows[-1]) + 1
        wx = np.ascontiguousarray(np.broadcast_to((s / SPRITE_RES - 0.5).astype(np.float32)[None, :],
                                                  (w1 - w0, ENV_W)))
        wy = np.subtract(Hc, Z[w0:w1])                  # (Hc - Z) / SPRITE_RES - 0.5, in place
        wy /= SPRITE_RES
        wy -= 0.5
        cv2.remap(f.strip, wx, wy.astype(np.float32), cv2.INTER_LINEAR, dst=top[w0:w1],
                  borderMode=cv2.BORDER_REPLICATE)
    with np.errstate(divide="ignore", invalid="ignore"):
        for mask, canvas, dist in ((below, f.floor, lambda t: np.where(t < 0, cam_height / -t, np.inf)),
                                   (above, f.ceil, lambda t: np.where(t > 0, (Hc - cam_height) / t, np.inf))):
            rows = np.flatnonzero(mask.any(axis=1))
            if rows.size == 0:
                continue
            r0, r1 = int(rows[0]), int(rows[-1]) + 1
            Dr = dist(tE[r0:r1])[:, None]
            fy = Dr * sb[None, :]                         # (fy - yl) / SPRITE_RES - 0.5, in place
            fy -= yl
            fy /= SPRITE_RES
            fy -= 0.5
            fmx = _finite_or(fy, -10.0).astype(np.float32)
            fx = Dr * cb[None, :]                         # (xf - fx) / SPRITE_RES - 0.5
            np.subtract(xf, fx, out=fx)
            fx /= SPRITE_RES
            fx -= 0.5
            fmy = _finite_or(fx, -10.0).astype(np.float32)
            img = cv2.remap(canvas, fmx, fmy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            part = top[r0:r1]
            np.copyto(part, img, where=mask[r0:r1, :, None])
    # soft shading: darker low on the walls and towards the far corners (0.92 + 0.08 clip(Z / Hc, 0, 1))
    shade = np.divide(Z, Hc)
    np.clip(shade, 0, 1, out=shade)
    shade *= 0.08
    shade += 0.92
    top *= shade.astype(np.float32)[..., None]
    # the robot's top plate below about -50 degrees
    env[R:] = f.plate[R:, :, None] * np.array([1.0, 1.0, 1.05], np.float32)
    env[_BOLT] = 170.0
    items = [dict(it) for it in f.items]
    for it in items:                                                 # item bearings, for reference
        s_mid = it["s"] + it["width"] / 2
        k = it["wall"]
        u = s_mid
        if k == 0:
            p = (xf, yl + u)
        elif k == 1:
            p = (xf - (u), yr)
        elif k == 2:
            p = (xb, yr - u)
        else:
            p = (xb + u, yl)
        it["bearing"] = float(wrap_degrees(math.degrees(math.atan2(p[1], p[0]))))
        it["distance"] = float(math.hypot(*p))
        it["s"] += starts[k]
    return np.clip(env, 0, 255, out=env), items


def _finite_or(a: np.ndarray, value: float) -> np.ndarray:
    """``a`` with every NaN and infinity set to ``value``, in place (``np.nan_to_num(a, nan=value,
    posinf=value, neginf=value)``)."""
    a[~np.isfinite(a)] = value
    return a


def _build_room(room: Room, cam_height: float, rng) -> tuple[np.ndarray, list[dict]]:
    """The room's environment map (float32 ENV_H x ENV_W x 3) and its item list."""
    return _project(room, cam_height, _furnish(room, rng))


# ----------------------------------------------------------------------------- the cache

_ROOMS: dict = {}
_FURNISHED: dict = {}


def _furnishing(room: Room, seed: int) -> _Furnishing:
    """The furnishing of a room of this size built from ``seed`` (the last two
    are kept, some 30 MB each: every place of a route's area shares one)."""
    xb, xf, yl, yr = room.bounds()
    key = (yr - yl, xf - xb, room.ceiling, seed, room.variant)
    f = _FURNISHED.get(key)
    if f is None:
        if len(_FURNISHED) > 1:
            _FURNISHED.clear()
        f = _FURNISHED[key] = _furnish(room, np.random.default_rng([seed, 0]))
    return f


def _room_env(room: Room, cam_height: float, seed: int):
    """(environment map, a copy of the item list) of the room built from ``seed`` (a few are kept; the map is read-only)."""
    r = _room_entry(room, cam_height, seed)
    return r[0], [dict(it) for it in r[1]]


def _room_entry(room: Room, cam_height: float, seed: int) -> list:
    """The cache entry of a room: [map, items, its padded uint8 map or None]."""
    key = (room.depth, room.width, tuple(room.offset), room.ceiling, room.variant, cam_height, seed)
    r = _ROOMS.get(key)
    if r is None:
        if len(_ROOMS) > 8:
            _ROOMS.clear()
        env, items = _project(room, cam_height, _furnishing(room, seed))
        env.setflags(write=False)
        r = _ROOMS[key] = [env, items, None]
    return r


def _room_env_u8(room: Room, cam_height: float, seed: int) -> np.ndarray:
    """The room's map rounded to uint8 and padded (:func:`dpsym.simulate.maps._pad`),
    what a simulation without props renders from (kept with the room; read-only)."""
    r = _room_entry(room, cam_height, seed)
    if r[2] is None:
        # _pad(np.clip(env + 0.5, 0, 255).astype(np.uint8)), in fewer passes
        t = r[0] + np.float32(0.5)
        np.clip(t, 0, 255, out=t)
        u8 = np.empty((ENV_H, ENV_W + 2 * PAD, 3), np.uint8)
        u8[:, PAD:-PAD] = t
        u8[:, :PAD] = u8[:, ENV_W:ENV_W + PAD]
        u8[:, ENV_W + PAD:] = u8[:, PAD:2 * PAD]
        u8.setflags(write=False)
        r[2] = u8
    return r[2]
