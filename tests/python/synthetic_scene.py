"""Synthetic 360-degree panoramas for the scene tests: a textured background
and bilaterally symmetric objects (bars, figure-like silhouettes) at known
columns, rendered as a camera would see them (optional global illumination
change, sensor noise, 8-bit) and histogram-equalised as the front end does.

One column per degree by default (W = 360), so column c has the bearing
(c + 0.5) - 180 degrees (spec section 5).
"""

import cv2
import numpy as np

HEIGHT, WIDTH = 80, 360


def texture(seed, shape=(HEIGHT, WIDTH)):
    """Blurred Gaussian noise around grey 128: a background without long
    vertical structure (float32)."""
    rng = np.random.default_rng(seed)
    n = rng.normal(0, 25, shape).astype(np.float32)
    return cv2.GaussianBlur(n, (0, 0), 1.0) * 2 + 128


def _columns(c, half, width):
    return np.arange(c - half, c + half + 1) % width


def draw_bar(img, column, value, half_width=7, top=5, bottom=None):
    """A vertical bar of width 2*half_width+1 centred at `column` (wraps)."""
    bottom = img.shape[0] - 5 if bottom is None else bottom
    img[top:bottom, _columns(column, half_width, img.shape[1])] = value


def figure_rows(top=8):
    """Rows of the head and torso of draw_figure (where the axis is the figure's centre)."""
    return range(top, top + 30)


def draw_figure(img, column, value, top=8):
    """A standing figure symmetric about `column`: head (radius 4), torso
    (13 wide, 22 high), two legs (5 wide, 3 apart); wraps around the seam."""
    H, W = img.shape
    yy, xx = np.mgrid[0:H, 0:W]
    dx = (xx - column + W // 2) % W - W // 2  # signed column offset, circular
    head = dx ** 2 + (yy - (top + 4)) ** 2 <= 16
    torso = (np.abs(dx) <= 6) & (yy >= top + 8) & (yy < top + 30)
    legs = (np.abs(np.abs(dx) - 3) <= 2) & (yy >= top + 30) & (yy < top + 52)
    img[head | torso | legs] = value


def render(objects, texture_seed=1, frame_seed=None, noise=2.0, illumination=None, equalize=True):
    """The 8-bit panorama of `objects`, a list of (kind, column, value) with
    kind "bar" or "figure". `frame_seed` adds sensor noise of std `noise`;
    `illumination` (a function on the float image) models a global gain or
    gamma change before the 8-bit quantisation; the result is
    histogram-equalised unless `equalize` is False."""
    img = texture(texture_seed)
    for kind, column, value in objects:
        (draw_bar if kind == "bar" else draw_figure)(img, column, value)
    if frame_seed is not None:
        img = img + np.random.default_rng(frame_seed).normal(0, noise, img.shape)
    img = np.clip(img, 0, 255)
    if illumination is not None:
        img = np.clip(illumination(img), 0, 255)
    img = img.astype(np.uint8)
    return cv2.equalizeHist(img) if equalize else img


def panoramas(n=8, start=40, step=23):
    """Panoramas (80x360) with a symmetric figure walking `step` columns per frame,
    after `3` frames without it."""
    out = []
    for i in range(n):
        objs = [("bar", 300, 230)]
        if i >= 3:
            objs.append(("figure", (start + step * (i - 3)) % 360, 40))
        out.append(render(objs, frame_seed=100 + i))
    return out


def gain(g):
    return lambda img: img * g


def gamma(g):
    return lambda img: 255.0 * (img / 255.0) ** g


def bearing(column, width=WIDTH):
    """The spec's bearing of a column, for the expected values of the tests."""
    return (column + 0.5) * 360 / width - 180
