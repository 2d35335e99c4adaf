"""Figures drawn with OpenCV (no plotting library needed): the signature and
error plots with labelled axes and a legend, the paper's Fig. 9 panel
(panorama, symmetry image, axes after non-maxima suppression, signature),
its Fig. 10 frame (panorama with the error along the bottom in red, the ROI
as a translucent green rectangle and its bearing), and a contact sheet.

Every function takes and returns numpy images (BGR uint8). The x-axis of a
plot is the bearing of the panorama's columns (degrees, -180 at the left edge
of column 0, as :func:`dpsym.column_bearing`), column for column under the
panorama it belongs to.
"""

from __future__ import annotations

from typing import Optional, Sequence

import cv2
import numpy as np

__all__ = ["plot", "fig9_panel", "fig10_frame", "contact_sheet", "to_bgr", "COLOURS"]

_FONT = cv2.FONT_HERSHEY_SIMPLEX
_AA = cv2.LINE_AA
COLOURS = [(40, 40, 40), (0, 0, 220), (200, 120, 0), (0, 160, 0), (160, 0, 160), (0, 140, 255)]
_MARGIN_LEFT, _MARGIN_RIGHT, _MARGIN_BOTTOM, _MARGIN_TOP = 56, 24, 34, 20


def to_bgr(image: np.ndarray) -> np.ndarray:
    """A BGR uint8 copy of a grey or BGR image (other dtypes scaled to 0..255)."""
    img = image
    if img.dtype != np.uint8:
        img = cv2.normalize(img.astype(np.float64), None, 0, 255, cv2.NORM_MINMAX, cv2.CV_8U)
    return cv2.cvtColor(img, cv2.COLOR_GRAY2BGR) if img.ndim == 2 else img.copy()


def _text(img, s, org, scale=0.42, colour=(40, 40, 40), thickness=1):
    cv2.putText(img, s, (int(org[0]), int(org[1])), _FONT, scale, colour, thickness, _AA)


def _nice_step(span: float, ticks: int = 4) -> float:
    raw = span / max(ticks, 1)
    mag = 10 ** np.floor(np.log10(raw)) if raw > 0 else 1.0
    for m in (1, 2, 2.5, 5, 10):
        if m * mag >= raw:
            return float(m * mag)
    return float(10 * mag)


def _tick_label(v: float) -> str:
    if v == 0:
        return "0"
    a = abs(v)
    if a >= 1e5 or a < 1e-2:
        return f"{v:.0e}"
    return f"{v:g}" if a >= 1 else f"{v:.2g}"


def plot(curves: Sequence[tuple], width: int, height: int = 170, *, y_label: str = "",
         title: str = "", markers: Sequence[tuple] = (), spans: Sequence[tuple] = (),
         plot_width: Optional[int] = None) -> np.ndarray:
    """Curves over the columns of a panorama: ``curves`` are (values, label,
    colour or None), all of the same length W; the plotting area is
    ``plot_width`` (default W) pixels wide, so it lines up with a panorama of
    that width drawn ``_MARGIN_LEFT`` pixels from the left. ``markers``:
    (bearing, label, colour) vertical lines; ``spans``: (bearing_from,
    bearing_to, colour) shaded bands. Returns a BGR image ``width`` x
    ``height`` with the bearing axis (degrees), the y-axis and a legend."""
    W = len(curves[0][0])
    pw = plot_width or W
    width = max(width, _MARGIN_LEFT + pw + _MARGIN_RIGHT)  # room for the last tick label
    img = np.full((height, width, 3), 255, np.uint8)
    x0, y0, y1 = _MARGIN_LEFT, _MARGIN_TOP, height - _MARGIN_BOTTOM  # plot area: x0..x0+pw, y0..y1
    top = max(max(float(np.max(v)) for v, _, _ in curves), 1e-12)
    step = _nice_step(top)
    top = step * np.ceil(top / step)

    def X(col):  # column centre -> pixel
        return x0 + (np.asarray(col, np.float64) + 0.5) * pw / W

    def Xb(bearing):
        return x0 + (np.asarray(bearing, np.float64) + 180.0) * pw / 360.0

    def Y(v):
        return y1 - np.asarray(v, np.float64) / top * (y1 - y0)

    for b0, b1, colour in spans:
        lo, hi = sorted((b0, b1))
        pieces = [(lo, hi)] if lo >= -180 and hi <= 180 else [(max(lo, -180), 180), (-180, hi - 360)] \
            if hi > 180 else [(lo + 360, 180), (-180, hi)]
        for a, b in pieces:
            cv2.rectangle(img, (int(Xb(a)), y0), (int(Xb(b)), y1), colour, -1)
    for k in range(int(round(top / step)) + 1):  # y grid and ticks
        v = k * step
        y = int(round(Y(v)))
        cv2.line(img, (x0, y), (x0 + pw, y), (230, 230, 230), 1)
        lab = _tick_label(v)
        (tw, th), _ = cv2.getTextSize(lab, _FONT, 0.36, 1)
        _text(img, lab, (x0 - 5 - tw, y + th // 2), 0.36, (90, 90, 90))
    for b in range(-180, 181, 45):  # bearing ticks
        x = int(round(Xb(b)))
        cv2.line(img, (x, y0), (x, y1), (230, 230, 230) if b % 90 else (205, 205, 205), 1)
        cv2.line(img, (x, y1), (x, y1 + 4), (90, 90, 90), 1)
        lab = f"{b:+d}" if b else "0"
        (tw, th), _ = cv2.getTextSize(lab, _FONT, 0.36, 1)
        _text(img, lab, (x - tw // 2, y1 + 6 + th), 0.36, (90, 90, 90))
    cv2.rectangle(img, (x0, y0), (x0 + pw, y1), (120, 120, 120), 1)
    _text(img, "bearing (deg)", (x0 + pw // 2 - 40, height - 4), 0.38, (60, 60, 60))
    if y_label:  # the y label, written vertically
        (tw, th), _ = cv2.getTextSize(y_label, _FONT, 0.38, 1)
        box = np.full((th + 6, tw + 4, 3), 255, np.uint8)
        _text(box, y_label, (2, th + 1), 0.38, (60, 60, 60))
        upright = cv2.rotate(box, cv2.ROTATE_90_COUNTERCLOCKWISE)
        ly = max(0, (y0 + y1) // 2 - upright.shape[0] // 2)
        upright = upright[: height - ly]
        img[ly: ly + upright.shape[0], 2: 2 + upright.shape[1]] = upright
    for bearing, label, colour in markers:
        x = int(round(Xb(bearing)))
        cv2.line(img, (x, y0), (x, y1), colour, 1, _AA)
        if label:
            _text(img, label, (x + 3, y0 + 12), 0.36, colour)
    for i, (values, label, colour) in enumerate(curves):
        colour = colour or COLOURS[i % len(COLOURS)]
        pts = np.stack([X(np.arange(W)), Y(values)], 1).round().astype(np.int32)
        cv2.polylines(img, [pts], False, colour, 1, _AA)
    if title:
        _text(img, title, (x0, y0 - 6), 0.42, (20, 20, 20))
    labelled = [(c[1], c[2] or COLOURS[i % len(COLOURS)]) for i, c in enumerate(curves) if c[1]]
    if labelled:  # legend, top right inside the plot
        lw = max(cv2.getTextSize(s, _FONT, 0.36, 1)[0][0] for s, _ in labelled) + 30
        lx, ly = x0 + pw - lw - 6, y0 + 4
        cv2.rectangle(img, (lx, ly), (lx + lw, ly + 15 * len(labelled) + 4), (255, 255, 255), -1)
        cv2.rectangle(img, (lx, ly), (lx + lw, ly + 15 * len(labelled) + 4), (170, 170, 170), 1)
        for i, (s, colour) in enumerate(labelled):
            y = ly + 13 + 15 * i
            cv2.line(img, (lx + 5, y - 4), (lx + 20, y - 4), colour, 2, _AA)
            _text(img, s, (lx + 25, y), 0.36, (40, 40, 40))
    return img


def _framed(image: np.ndarray, width: int, label: str) -> np.ndarray:
    """``image`` placed at the plot's left margin with a caption above it."""
    img = to_bgr(image)
    out = np.full((img.shape[0] + 20, width, 3), 255, np.uint8)
    out[20:, _MARGIN_LEFT: _MARGIN_LEFT + img.shape[1]] = img[:, : width - _MARGIN_LEFT]
    _text(out, label, (_MARGIN_LEFT, 14), 0.42, (20, 20, 20))
    return out


def fig9_panel(panorama: np.ndarray, S: np.ndarray, axes: np.ndarray, signature: np.ndarray,
               hysteresis: Optional[np.ndarray] = None, title: str = "") -> np.ndarray:
    """The paper's Fig. 9: the panorama, its symmetry image S (colour-mapped,
    brighter = larger symmetric region), the symmetry axes after non-maxima
    suppression (white; those kept by the hysteresis threshold in red when
    given), and the signature plotted under it column for column."""
    W = panorama.shape[1]
    width = W + _MARGIN_LEFT + _MARGIN_RIGHT
    smax = max(int(S.max()), 1)
    s8 = np.clip(S.astype(np.float64) * (255.0 / smax), 0, 255).astype(np.uint8)
    sym = cv2.applyColorMap(s8, cv2.COLORMAP_INFERNO)
    ax = np.zeros(axes.shape + (3,), np.uint8)
    ax[axes > 0] = (255, 255, 255)
    if hysteresis is not None:
        ax[hysteresis > 0] = (0, 0, 255)
    kept = " (red: kept by the hysteresis threshold)" if hysteresis is not None else ""
    parts = [
        _framed(panorama, width, "panorama (input of DPS)"),
        _framed(sym, width, f"symmetry image S = PL + PR (0..{smax} px)"),
        _framed(ax, width, "symmetry axes after non-maxima suppression" + kept),
        plot([(np.asarray(signature, np.float64), "signature", (0, 0, 200))], width, 170,
             y_label="signature", title="symmetry signature (column sums of the axes)", plot_width=W),
    ]
    out = np.vstack(parts)
    if title:
        head = np.full((26, width, 3), 255, np.uint8)
        _text(head, title, (8, 18), 0.5, (0, 0, 0))
        out = np.vstack([head, out])
    return out


TRACK_COLOURS = [(255, 0, 255), (255, 255, 0), (0, 255, 255), (255, 128, 0), (128, 255, 0), (0, 128, 255),
                 (255, 0, 128), (128, 0, 255)]


def fig10_frame(panorama: np.ndarray, error: Optional[np.ndarray], roi, *, label: str = "",
                truth: Sequence[tuple] = (), bar_height: int = 40, other: Sequence[tuple] = (),
                tracks: Sequence[tuple] = ()) -> np.ndarray:
    """The paper's Fig. 10: the panorama with the error of every column as a
    red bar along the bottom (scaled to this frame's maximum), the ROI as a
    translucent green rectangle and its bearing written above it. ``truth``:
    (bearing, width) of the true people, drawn as yellow ticks on top;
    ``other``: (roi, colour, name) of other methods, drawn as outlines;
    ``tracks``: (id, bearing, confirmed) of the tracker, each id in its own
    colour, confirmed ones solid, tentative ones dotted.
    ``roi`` None (a reference frame): the frame only, labelled."""
    img = to_bgr(panorama)
    H, W = img.shape[:2]
    out = np.vstack([img, np.zeros((bar_height, W, 3), np.uint8)])
    if error is not None:
        e = np.asarray(error, np.float64)
        top = float(e.max())
        if top > 0:
            hts = np.round(e / top * (bar_height - 2)).astype(int)
            for col in np.nonzero(hts)[0]:
                out[H + bar_height - hts[col]: H + bar_height, col] = (0, 0, 255)
    for b, w in truth:
        x0 = int(round((b - w / 2 + 180) * W / 360.0)) % W
        x1 = int(round((b + w / 2 + 180) * W / 360.0)) % W
        for a, c in ([(x0, x1)] if x0 <= x1 else [(x0, W - 1), (0, x1)]):
            out[0:4, a: c + 1] = (0, 230, 255)
    for r, colour, name in other:
        if r is None:
            continue
        for a, c in _roi_pieces(r, W):
            cv2.rectangle(out, (a, 1), (c, H - 2), colour, 1)
        _text(out, name, (int(r.center) + 3, H - 6), 0.38, colour)
    if roi is not None:
        overlay = out.copy()
        for a, c in _roi_pieces(roi, W):
            cv2.rectangle(overlay, (a, 0), (c, H - 1), (0, 200, 0), -1)
        out = cv2.addWeighted(overlay, 0.35, out, 0.65, 0)
        for a, c in _roi_pieces(roi, W):
            cv2.rectangle(out, (a, 0), (c, H - 1), (0, 200, 0), 1)
        s = f"{roi.bearing:+.1f} deg"
        (tw, th), _ = cv2.getTextSize(s, _FONT, 0.45, 1)
        x = int(min(max(int(roi.center) - tw // 2, 2), W - tw - 2))
        cv2.rectangle(out, (x - 2, 4), (x + tw + 2, 8 + th), (0, 0, 0), -1)
        _text(out, s, (x, 6 + th), 0.45, (0, 255, 0))
    for tid, bearing, confirmed in tracks:
        colour = TRACK_COLOURS[(int(tid) - 1) % len(TRACK_COLOURS)]
        x = int(round((bearing + 180.0) * W / 360.0 - 0.5)) % W
        if confirmed:
            cv2.line(out, (x, 0), (x, H - 1), colour, 1)
            _text(out, f"#{tid}", (min(x + 3, W - 24), 30), 0.4, colour)
        else:
            for y in range(0, H, 6):
                out[y: y + 2, x] = colour
    if label:
        (tw, th), _ = cv2.getTextSize(label, _FONT, 0.4, 1)
        cv2.rectangle(out, (0, H - th - 8), (tw + 6, H), (0, 0, 0), -1)
        _text(out, label, (3, H - 4), 0.4, (255, 255, 255))
    return out


def _roi_pieces(roi, W: int) -> list:
    """The ROI's columns as one or two (first, last) pieces (it may wrap at the seam)."""
    a = int(roi.start) % W
    c = a + int(roi.width) - 1
    return [(a, c)] if c < W else [(a, W - 1), (0, c - W)]


def contact_sheet(images: Sequence[np.ndarray], columns: int = 2, gap: int = 6,
                  title: str = "") -> np.ndarray:
    """Images (of one size) in a grid, ``columns`` wide, on white."""
    if not images:
        raise ValueError("contact_sheet needs at least one image")
    h, w = images[0].shape[:2]
    rows = (len(images) + columns - 1) // columns
    head = 26 if title else 0
    out = np.full((head + rows * (h + gap) + gap, columns * (w + gap) + gap, 3), 255, np.uint8)
    if title:
        _text(out, title, (gap + 2, 18), 0.5, (0, 0, 0))
    for i, img in enumerate(images):
        r, c = divmod(i, columns)
        y, x = head + gap + r * (h + gap), gap + c * (w + gap)
        out[y: y + h, x: x + w] = to_bgr(img)[:h, :w]
    return out
