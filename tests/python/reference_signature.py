"""Slow, literal pure-Python references of spec sections 2 to 5
(/work/shared/spec/DPS.md): symmetry axes (row non-maxima suppression), the
hysteresis threshold, the signature and the motion region of interest.

Written only from the spec text, with plain loops over nested lists, so that
they are an independent check of the C++ code. numpy is used only to convert
inputs and outputs. (choice) marks a choice of the project, not of the spec.
"""

import math
from collections import deque

import numpy as np


def _rows(image):
    """A 2-D image as a list of rows of Python floats."""
    a = np.asarray(image)
    if a.ndim != 2:
        raise ValueError("expected a 2-D image")
    return [[float(a[y, x]) for x in range(a.shape[1])] for y in range(a.shape[0])]


# --------------------------------------------------------------------------
# section 2: row maxima
# --------------------------------------------------------------------------

def is_axis(row, x, q, border):
    """Is pixel x of `row` kept by section 2?"""
    W = len(row)
    v = row[x]
    if not v > 0:                       # "S(y,x) > 0"
        return False
    for d in range(-q, q + 1):          # "S(y,x) >= every S(y,x') with |x'-x| <= q"
        xp = x + d
        if border == "wrap":
            xp %= W
        elif xp < 0 or xp >= W:
            continue
        if row[xp] > v:
            return False
    # the maximal run [a, b] of equal values through x (unwrapped coordinates)
    a = b = x
    if border == "wrap":
        while b - a + 1 < W and row[(a - 1) % W] == v:
            a -= 1
        while b - a + 1 < W and row[(b + 1) % W] == v:
            b += 1
        if b - a + 1 == W:              # "a row that is one constant run has no maximum"
            return False
        if not (row[(a - 1) % W] < v and row[(b + 1) % W] < v):
            return False
    else:
        while a - 1 >= 0 and row[a - 1] == v:
            a -= 1
        while b + 1 < W and row[b + 1] == v:
            b += 1
        if a == 0 and b == W - 1:
            return False
        # "off-image counts as smaller under clip"
        if a - 1 >= 0 and not row[a - 1] < v:
            return False
        if b + 1 < W and not row[b + 1] < v:
            return False
    centre = a + (b - a) // 2           # "a + floor((b-a)/2)"
    if border == "wrap":
        centre %= W
    return centre == x


def row_maxima(S, radius=1, border="clip"):
    """N of section 2, same dtype as S."""
    rows = _rows(S)
    out = np.zeros(np.shape(S), np.asarray(S).dtype)
    for y, row in enumerate(rows):
        for x in range(len(row)):
            if is_axis(row, x, radius, border):
                out[y, x] = row[x]
    return out


# --------------------------------------------------------------------------
# section 3: hysteresis
# --------------------------------------------------------------------------

def hysteresis_kept(N, low, high, border="clip"):
    """Boolean list of lists: a flood fill from every pixel >= high through
    8-neighbours >= low; under wrap the neighbour columns are taken mod W."""
    rows = _rows(N)
    H = len(rows)
    W = len(rows[0]) if H else 0
    kept = [[False] * W for _ in range(H)]
    queue = deque()
    for y in range(H):
        for x in range(W):
            if rows[y][x] >= high:
                kept[y][x] = True
                queue.append((y, x))
    while queue:
        y, x = queue.popleft()
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                if dy == 0 and dx == 0:
                    continue
                yy, xx = y + dy, x + dx
                if yy < 0 or yy >= H:
                    continue
                if border == "wrap":
                    xx %= W
                elif xx < 0 or xx >= W:
                    continue
                if not kept[yy][xx] and rows[yy][xx] >= low:
                    kept[yy][xx] = True
                    queue.append((yy, xx))
    return kept


def hysteresis(N, low, high, border="clip", binary=False):
    """H of section 3: N's values (or 255, uint8, when binary) where kept, else 0."""
    kept = hysteresis_kept(N, low, high, border)
    a = np.asarray(N)
    out = np.zeros(a.shape, np.uint8 if binary else a.dtype)
    for y in range(a.shape[0]):
        for x in range(a.shape[1]):
            if kept[y][x]:
                out[y, x] = 255 if binary else a[y, x]
    return out


# --------------------------------------------------------------------------
# sections 4 and 5
# --------------------------------------------------------------------------

def signature(H):
    """s_x = sum over rows y of H(y,x), summed from row 0 down."""
    rows = _rows(H)
    W = len(rows[0]) if rows else 0
    s = [0.0] * W
    for x in range(W):
        for row in rows:
            s[x] = s[x] + row[x]
    return s


def mean(signatures):
    """The column sums of the signatures, in order, divided by their number."""
    n = len(signatures)
    W = len(signatures[0])
    total = [0.0] * W
    for s in signatures:
        for x in range(W):
            total[x] = total[x] + float(s[x])
    return [t / n for t in total]


def error(reference, s):
    """e_x = (s_ref_x - s_x)^2, as d * d."""
    out = []
    for r, v in zip(reference, s):
        d = float(r) - float(v)
        out.append(d * d)
    return out


def smooth(e, k):
    """(choice) the circular mean over |d| <= k: the exactly rounded sum of
    the window (math.fsum, whatever the order) divided by 2k+1."""
    W = len(e)
    out = []
    for x in range(W):
        window = [float(e[(x + d) % W]) for d in range(-k, k + 1)]
        out.append(math.fsum(window) / (2 * k + 1))
    return out


def argmax(v):
    """argmax, ties to the smallest index."""
    best = 0
    for x in range(len(v)):
        if v[x] > v[best]:
            best = x
    return best


def bearing(u, W):
    """theta(u) = (u + 0.5) * 360 / W - 180 degrees, left to right."""
    return (u + 0.5) * 360 / W - 180


def roi(e, width, smoothing=0):
    """(centre, width, start, bearing, error at the centre); (choice) start =
    (c - floor(width/2)) mod W; with smoothing the argmax of smooth(e)."""
    score = smooth(e, smoothing) if smoothing else list(e)
    c = argmax(score)
    W = len(e)
    return (c, width, (c - width // 2) % W, bearing(c, W), score[c])


def angle_difference(a, b):
    """Absolute difference of two bearings in degrees, in [0, 180]."""
    d = math.fmod(abs(a - b), 360.0)
    return min(d, 360.0 - d)


# --------------------------------------------------------------------------
# noise-aware error options and several ROIs (docs/signatures.md)
# --------------------------------------------------------------------------

def welford_variance(signatures):
    """(choice) The reference variance of added signatures, as the contract
    states it: per column sum += s, mean_new = sum / n, m2 += (s - mean_old) *
    (s - mean_new) (a result below 0 is 0), variance = m2 / n."""
    W = len(signatures[0])
    total = [0.0] * W
    mean_ = [0.0] * W
    m2 = [0.0] * W
    for n, s in enumerate(signatures, start=1):
        for x in range(W):
            v = float(s[x])
            total[x] = total[x] + v
            new = total[x] / n
            if n > 1:
                t = m2[x] + (v - mean_[x]) * (v - new)
                m2[x] = 0.0 if t < 0 else t
            mean_[x] = new
    return [m / len(signatures) for m in m2]


def population_variance(signatures):
    """The textbook two-pass population variance: mean first, then the mean
    of the squared deviations."""
    m = mean(signatures)
    n = len(signatures)
    return [sum((float(s[x]) - m[x]) ** 2 for s in signatures) / n for x in range(len(m))]


def blend(mean_, var, s, rate):
    """One running update: var <- (1 - rate) * (var + rate * d^2) with d = s -
    mean (the mean before), mean <- (1 - rate) * mean + rate * s."""
    new_var = [(1 - rate) * (v + rate * (float(si) - m) ** 2) for m, v, si in zip(mean_, var, s)]
    new_mean = [(1 - rate) * m + rate * float(si) for m, si in zip(mean_, s)]
    return new_mean, new_var


def zscore(reference, var, s, floor):
    """e_x = (ref_x - s_x)^2 / max(var_x, floor), the numerator as d * d."""
    return [e / max(float(v), floor) for e, v in zip(error(reference, s), var)]


def symmetry_difference(S_prev, S):
    """e_x = sum over rows of |S(y,x) - S_prev(y,x)|, summed from row 0 down."""
    a, b = _rows(S_prev), _rows(S)
    W = len(b[0])
    out = [0.0] * W
    for x in range(W):
        for y in range(len(b)):
            out[x] = out[x] + abs(b[y][x] - a[y][x])
    return out


def circular_distance(a, b, W):
    d = abs(a - b)
    return min(d, W - d)


def extent(score, c):
    """(choice) The peak's extent by brute force: the longest circular arc
    through c whose other columns all have score >= score[c] / 2, as (first,
    last) column, reading rightwards; the whole circle is (0, W - 1)."""
    W = len(score)
    half = score[c] * 0.5
    best = (c, 1)
    for length in range(1, W + 1):
        for off in range(length):
            cols = [(c - off + j) % W for j in range(length)]
            if all(x == c or score[x] >= half for x in cols) and length > best[1]:
                best = ((c - off) % W, length)
    if best[1] == W:
        return 0, W - 1
    return best[0], (best[0] + best[1] - 1) % W


def peaks(score, k, separation):
    """(choice) The greedy peaks: the largest score (ties: the smallest column)
    among the columns at circular distance >= separation from every centre
    chosen so far, until k are chosen or none is left."""
    W = len(score)
    chosen = []
    while len(chosen) < k:
        best = None
        for x in range(W):
            if all(circular_distance(x, c, W) >= separation for c in chosen):
                if best is None or score[x] > score[best]:
                    best = x
        if best is None:
            break
        chosen.append(best)
    return chosen


def motion_rois(score, width, k, separation):
    """Up to k ROIs as 7-tuples (centre, width, start, bearing, score at the
    centre, extent first, extent last); separation 0 is the width."""
    score = [float(v) for v in score]
    W = len(score)
    sep = width if separation == 0 else separation
    return [(c, width, (c - width // 2) % W, bearing(c, W), score[c], *extent(score, c))
            for c in peaks(score, k, sep)]
