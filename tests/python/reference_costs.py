"""Plain-Python reference of the matching costs and the saturation cut
(docs/costs.md), written from the document, not from the library.

The pattern image is the image itself (orientation vertical) or its columns
as rows (horizontal); "along" is the pattern direction, "across" the other.
The DPS itself is reference.dps_pixel with the cost's transition and radius.
``normalized_image`` is a float64 numpy reference of the illumination
-normalised image: OpenCV's float32 blur can differ from it by rounding, so
tests compare it within a tolerance and run the exact DPS check on the
library's own cost image (``dps_image_cost(..., cost_image=...)``).
"""

import math

import numpy as np

from reference import dps_pixel, effective_radius

DEFAULTS = dict(threshold=100.0, weights=(1.0, 1.0, 1.0), mask="band", band=2, sector=0.5,
                custom_mask=None, max_radius=64, border="clip", orientation="vertical",
                cost="absolute", log_epsilon=4.0, log_scale=32.0, normalize_sigma=6.0,
                census_radius=1, end_at_saturation=False, saturation_level=255.0)


def log_level(value, e, scale):
    """q = floor(scale * (ln(max(I, 0) + e) - ln(e)) + 0.5), clamped to [0, 255]."""
    v = math.floor(scale * (math.log(max(float(value), 0.0) + e) - math.log(e)) + 0.5)
    return float(min(max(v, 0), 255))


def census_offsets(h):
    """(a, b) = (along, across) in bit order: b = -h..h, then a = -h..h, without (0, 0)."""
    return [(a, b) for b in range(-h, h + 1) for a in range(-h, h + 1) if (a, b) != (0, 0)]


def census_transition(h, channels):
    """t(L, R): bits where census(L) at (a, b) differs from census(R) at (-a, b)."""
    offsets = census_offsets(h)
    index = {o: k for k, o in enumerate(offsets)}
    K = len(offsets)

    def t(left, right):
        n = 0.0
        for c in range(channels):
            for (a, b) in offsets:
                if left[c * K + index[(a, b)]] != right[c * K + index[(-a, b)]]:
                    n += 1.0
        return n
    return t


def _lines(image, orientation):
    """The pattern image as a list of lines of pixels (tuples of floats)."""
    a = np.asarray(image, dtype=np.float64)
    if a.ndim == 2:
        a = a[:, :, None]
    if orientation == "horizontal":
        a = a.transpose(1, 0, 2)
    return [[tuple(float(v) for v in a[i, j]) for j in range(a.shape[1])] for i in range(a.shape[0])]


def _census_lines(lines, h, wrap):
    count, length = len(lines), len(lines[0])
    out = []
    for i in range(count):
        line = []
        for j in range(length):
            bits = []
            for c in range(len(lines[i][j])):
                for (a, b) in census_offsets(h):
                    i2 = min(max(i + b, 0), count - 1)  # across: clamped
                    j2 = (j + a) % length if wrap else min(max(j + a, 0), length - 1)
                    bits.append(1.0 if lines[i2][j2][c] < lines[i][j][c] else 0.0)
            line.append(tuple(bits))
        out.append(line)
    return out


def saturation_radius(line, x, level, max_radius, border):
    """0 where a channel of pixel x is >= level, else the border's radius cut
    before the first i >= 1 with L_i or R_i clipped."""
    W = len(line)
    clipped = [any(v >= level for v in px) for px in line]
    if clipped[x]:
        return 0
    n = effective_radius(W, x, max_radius, border)
    for i in range(1, n + 1):
        a, b = x - i, x + i
        if border == "wrap":
            a, b = a % W, b % W
        if clipped[a] or clipped[b]:
            return i - 1
    return n


def dps_image_cost(image, cost_image=None, **params):
    """DPS of every pixel under the matching cost; returns (S, PL, PR, cost)
    as dpsym.symmetry does (uint16, float32). For cost "normalized",
    ``cost_image`` is the library's cost image (dpsym.cost_image)."""
    p = dict(DEFAULTS, **params)
    w1, w2, w3 = (float(w) for w in p["weights"])
    orient, border = p["orientation"], p["border"]
    lines = _lines(image, orient)
    channels = len(lines[0][0])
    features, t_fn = lines, None
    if p["cost"] == "log":
        features = [[tuple(log_level(v, p["log_epsilon"], p["log_scale"]) for v in px) for px in line]
                    for line in lines]
    elif p["cost"] == "normalized":
        if cost_image is None:
            raise ValueError("normalized needs the library's cost image")
        features = _lines(cost_image, orient)
    elif p["cost"] == "census":
        features = _census_lines(lines, p["census_radius"], border == "wrap")
        t_fn = census_transition(p["census_radius"], channels)
    elif p["cost"] != "absolute":
        raise ValueError(p["cost"])
    a = np.asarray(image)
    H, W = a.shape[:2]
    S = np.zeros((H, W), np.uint16)
    PL = np.zeros((H, W), np.uint16)
    PR = np.zeros((H, W), np.uint16)
    C = np.zeros((H, W), np.float32)
    for i, line in enumerate(features):
        for j in range(len(line)):
            radius = None
            if p["end_at_saturation"]:
                radius = saturation_radius(lines[i], j, p["saturation_level"], p["max_radius"], border)
            l, r, c = dps_pixel(line, j, p["threshold"], w1, w2, w3, p["mask"], p["band"], p["sector"],
                                p["custom_mask"], p["max_radius"], border, transition_fn=t_fn, radius=radius)
            y, x = (i, j) if orient == "vertical" else (j, i)
            PL[y, x], PR[y, x], S[y, x], C[y, x] = l, r, l + r, np.float32(c)
    return S, PL, PR, C


def gaussian_weights(sigma):
    """exp(-i^2 / (2 sigma^2)), i = -r..r with r = ceil(3 sigma), summing to 1."""
    r = int(math.ceil(3 * sigma))
    w = np.exp(-np.arange(-r, r + 1, dtype=np.float64) ** 2 / (2 * sigma * sigma))
    return w / w.sum(), r


def normalized_image(image, log_epsilon=4.0, log_scale=32.0, normalize_sigma=6.0, border="clip",
                     orientation="vertical", **_):
    """float64 reference of the normalized cost image: 128 + scale * (g - mean(g)),
    g = ln(max(I, 0) + e), the mean a Gaussian blur (along the pattern: wrap
    under border wrap, else reflect-101; across: reflect-101); rounded half to
    even and clamped to [0, 255]. Returns float64 (H, W[, C])."""
    a = np.asarray(image, dtype=np.float64)
    squeeze = a.ndim == 2
    if squeeze:
        a = a[:, :, None]
    if orientation == "horizontal":
        a = a.transpose(1, 0, 2)
    g = np.log(np.maximum(a, 0.0) + log_epsilon)
    w, r = gaussian_weights(normalize_sigma)
    along = np.pad(g, ((0, 0), (r, r), (0, 0)), mode="wrap" if border == "wrap" else "reflect")
    m = sum(w[k] * along[:, k:k + g.shape[1]] for k in range(2 * r + 1))
    across = np.pad(m, ((r, r), (0, 0), (0, 0)), mode="reflect")
    m = sum(w[k] * across[k:k + g.shape[0]] for k in range(2 * r + 1))
    q = np.clip(np.round(128 + log_scale * (g - m)), 0, 255)
    if orientation == "horizontal":
        q = q.transpose(1, 0, 2)
    return q[:, :, 0] if squeeze else q
