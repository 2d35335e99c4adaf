"""Slow, literal pure-Python reference of DPS (spec section 1, /work/shared/spec/DPS.md).

Written only from the spec text, for readability rather than speed, so that it
is an independent check of the C++ kernel.  numpy is used only as an array
container (input conversion and output arrays); all arithmetic is plain Python
float (IEEE float64) arithmetic.

Numeric contract followed here:

* every channel value is converted to float64;
* T(l, r) = sum over channels, in channel order 0, 1, 2, ..., of abs(L_l - R_r);
* C(0, 0) = w3 * T(0, 0);
* C(l, r) = min(C(l-1, r) + w1*T, C(l, r-1) + w2*T, C(l-1, r-1) + w3*T),
  an invalid or absent predecessor being +inf (w*T is computed first, then the
  add);
* the stop comparison is the strict ``Pe > T``.
"""

import math

import numpy as np

INF = math.inf

MASK_KINDS = ("none", "band", "sector", "custom")
BORDERS = ("clip", "wrap")
ORIENTATIONS = ("vertical", "horizontal")


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------

def _as_channels(pixel):
    """A pixel (scalar or sequence of channel values) as a tuple of floats."""
    if isinstance(pixel, (list, tuple)):
        return tuple(float(v) for v in pixel)
    if isinstance(pixel, np.ndarray):
        if pixel.ndim == 0:
            return (float(pixel),)
        return tuple(float(v) for v in pixel.tolist())
    return (float(pixel),)


def transition(a, b):
    """T = sum over channels (in order) of |a_c - b_c|, float64."""
    t = 0.0
    for c in range(len(a)):
        t = t + abs(a[c] - b[c])
    return t


def effective_radius(width, x, max_radius, border):
    """n = min(R, x, W-1-x) for clip, n = min(R, floor(W/2)) for wrap."""
    if border == "clip":
        return min(max_radius, x, width - 1 - x)
    if border == "wrap":
        return min(max_radius, width // 2)
    raise ValueError("unknown border %r" % (border,))


def cell_is_valid(l, r, mask_kind, band, sector, custom_mask):
    """Mask rule of the spec; cell (0, 0) is always valid."""
    if l == 0 and r == 0:
        return True
    if mask_kind == "none":
        return True
    if mask_kind == "band":
        return abs(l - r) <= band
    if mask_kind == "sector":
        return float(abs(l - r)) <= float(sector) * float(max(l, r))
    if mask_kind == "custom":
        rows = len(custom_mask)
        if l >= rows:
            return False
        row = custom_mask[l]
        if r >= len(row):
            return False
        return int(row[r]) != 0
    raise ValueError("unknown mask %r" % (mask_kind,))


def border_order(k):
    """Cells of B_k in the tie-break order
    (k,k), (k,k-1), (k-1,k), (k,k-2), (k-2,k), ..., (k,0), (0,k)."""
    order = [(k, k)]
    for r in range(k - 1, -1, -1):
        order.append((k, r))
        order.append((r, k))
    return order


# --------------------------------------------------------------------------
# DPS of one pixel
# --------------------------------------------------------------------------

def dps_pixel(row, x, threshold, w1, w2, w3, mask_kind="band", band=2,
              sector=0.5, custom_mask=None, max_radius=64, border="clip",
              transition_fn=None, radius=None):
    """DPS of pixel ``x`` of ``row``.  Returns (PL, PR, cost).

    ``row`` is a sequence of pixels, each a scalar or a tuple of channel
    values.  ``cost`` is a Python float (float64).  ``transition_fn(a, b)``
    replaces the L1 transition and ``radius`` the effective radius (matching
    costs and the saturation cut, reference_costs.py).
    """
    if transition_fn is None:
        transition_fn = transition
    pixels = [_as_channels(p) for p in row]
    width = len(pixels)
    threshold = float(threshold)
    w1 = float(w1)
    w2 = float(w2)
    w3 = float(w3)
    if mask_kind == "custom":
        if custom_mask is None:
            raise ValueError("custom mask needs custom_mask")
        custom_mask = np.asarray(custom_mask).tolist()

    # patterns L_i = I[x - i], R_i = I[x + i] (modulo W for wrap)
    def left(i):
        j = x - i
        if border == "wrap":
            j = j % width
        return pixels[j]

    def right(i):
        j = x + i
        if border == "wrap":
            j = j % width
        return pixels[j]

    n = effective_radius(width, x, max_radius, border) if radius is None else radius

    # C[(l, r)] for every cell computed so far; missing key = absent
    cost = {}

    def get(l, r):
        if l < 0 or r < 0:
            return INF
        return cost.get((l, r), INF)

    def compute_cell(l, r):
        if not cell_is_valid(l, r, mask_kind, band, sector, custom_mask):
            cost[(l, r)] = INF  # invalid: contributes +inf
            return
        t = transition_fn(left(l), right(r))
        a = get(l - 1, r) + w1 * t
        b = get(l, r - 1) + w2 * t
        c = get(l - 1, r - 1) + w3 * t
        cost[(l, r)] = min(a, b, c)

    # step 0
    cost[(0, 0)] = w3 * transition_fn(left(0), right(0))
    result = (0, 0, cost[(0, 0)])
    if cost[(0, 0)] > threshold or n == 0:
        return result

    for k in range(1, n + 1):
        # compute B_k: (k, r) and (r, k) for r < k in increasing r, then (k, k)
        for r in range(0, k):
            compute_cell(k, r)
        for r in range(0, k):
            compute_cell(r, k)
        compute_cell(k, k)

        best = None
        for (l, r) in border_order(k):
            c = cost[(l, r)]
            if c == INF:
                continue  # unreachable (or invalid)
            if best is None or c < best[2]:
                best = (l, r, c)
        if best is None:
            return result  # nothing of B_k reachable: previous result
        result = best
        if best[2] > threshold:
            return result  # failed step: its path end is returned
    return result


# --------------------------------------------------------------------------
# DPS of a full image
# --------------------------------------------------------------------------

def _image_rows(image):
    """The image as nested lists: rows of pixels, each a tuple of floats."""
    a = np.asarray(image)
    if a.ndim == 2:
        return [[(float(a[y, x]),) for x in range(a.shape[1])]
                for y in range(a.shape[0])]
    if a.ndim == 3:
        return [[tuple(float(a[y, x, c]) for c in range(a.shape[2]))
                 for x in range(a.shape[1])]
                for y in range(a.shape[0])]
    raise ValueError("image must have shape (H, W) or (H, W, C)")


def dps_image(image, threshold, weights=(1.0, 1.0, 1.0), mask="band", band=2,
              sector=0.5, custom_mask=None, max_radius=64, border="clip",
              orientation="vertical"):
    """DPS of every pixel.  Same keyword names as ``dpsym.symmetry``.

    Returns (S, PL, PR, cost): S, PL, PR uint16 arrays and cost float32,
    each of shape (H, W).  ``vertical`` applies the row operator to every row;
    ``horizontal`` applies it to every column (the transposed image), the
    results being transposed back.
    """
    w1, w2, w3 = (float(w) for w in weights)
    rows = _image_rows(image)
    height = len(rows)
    width = len(rows[0]) if height else 0
    if orientation == "vertical":
        lines = rows
    elif orientation == "horizontal":
        lines = [[rows[y][x] for y in range(height)] for x in range(width)]
    else:
        raise ValueError("unknown orientation %r" % (orientation,))

    pl = np.zeros((height, width), dtype=np.uint16)
    pr = np.zeros((height, width), dtype=np.uint16)
    cost = np.zeros((height, width), dtype=np.float32)
    for i, line in enumerate(lines):
        for j in range(len(line)):
            l, r, c = dps_pixel(line, j, threshold, w1, w2, w3, mask, band,
                                sector, custom_mask, max_radius, border)
            if orientation == "vertical":
                y, x = i, j
            else:
                y, x = j, i
            pl[y, x] = l
            pr[y, x] = r
            cost[y, x] = np.float32(c)
    s = (pl.astype(np.int64) + pr.astype(np.int64)).astype(np.uint16)
    return s, pl, pr, cost
