"""DPS (docs/DPS.md section 1) in plain numpy: the peer a Python user writes first.

Every pixel of the image advances in lockstep over the step k of the growing
square (vectorised over pixels, not over the search space); a pixel leaves
the active set when it stops. One channel, band mask, ``clip`` or ``wrap``
border, any weights. Same semantics as the contract, to the tie:

* patterns ``L_i = I[x - i]``, ``R_i = I[x + i]`` (modulo W under wrap);
  effective radius ``n = min(R, x, W-1-x)`` (clip) or ``min(R, W // 2)`` (wrap);
* ``C(0,0) = w3 * T(0,0)``; ``C(l,r) = min(C(l-1,r) + w1 T, C(l,r-1) + w2 T,
  C(l-1,r-1) + w3 T)`` over the band ``|l - r| <= b``, +inf elsewhere;
* step k computes the border ``B_k = {max(l, r) = k}``; the result of step k is
  its cheapest reachable cell, ties to the first of (k,k), (k,k-1), (k-1,k),
  (k,k-2), (k-2,k), ...; a step with nothing reachable returns the previous
  result; ``Pe > T`` (strict) returns the failing step's cell; after step n
  the result of step n.

As lean as plain numpy allows (issue 24: a peer twice as slow overstates
dpsym's lead): only the band's cells of the previous and current border are
stored, one contiguous array per diagonal (``E[d]``, the cell at distance d
from the corner, d = 0..b, ``(k, k-d)`` on the l-edge and ``(k-d, k)`` on
the r-edge, d = 0 the corner); each step reads two new pattern values per
pixel (``I[x - k]``, ``I[x + k]``, one ``np.take`` each from the image padded
once, no modulo) and keeps the last b+1 of each; the set of pixels is
compacted only when a quarter of it has stopped (stopped pixels in between
compute and are ignored), not at every step.
Costs are float64 like the C++ kernel (each product rounded before it is
added, which numpy does anyway), so costs agree exactly with ``dpsym``.

``numpy_symmetry(img, ...)`` returns ``(PL, PR, cost, steps)``: uint16,
uint16, float32 (the C++ output type) and the last step each pixel computed
(int32, for checking the cell count of ``bench/cells.py``).
"""

import numpy as np

INF = np.inf


def numpy_symmetry(img, threshold=100.0, weights=(1.0, 1.0, 1.0), band=2, max_radius=64, border="clip"):
    img = np.asarray(img)
    if img.ndim != 2:
        raise TypeError("numpy_symmetry: one channel (H, W) only")
    if border not in ("clip", "wrap"):
        raise ValueError("border must be 'clip' or 'wrap'")
    H, W = img.shape
    w1, w2, w3 = (float(w) for w in weights)
    T = float(threshold)
    b = int(band)
    I = img.astype(np.float64)

    xs = np.arange(W)
    if border == "wrap":
        ncol = np.full(W, min(max_radius, W // 2), np.int64)
    else:
        ncol = np.minimum(np.minimum(xs, W - 1 - xs), max_radius)
    pad = int(ncol.max()) if W else 0
    # the image padded by `pad` columns (circular copies under wrap, zeros under clip, read only by pixels whose
    # radius does not reach them), flattened: pixel (y, x) at offset o is flat[base + o]
    padded = I[:, np.arange(-pad, W + pad) % W] if border == "wrap" else np.pad(I, ((0, 0), (pad, pad)))
    flat = np.ascontiguousarray(padded).ravel()
    Wp = W + 2 * pad

    PL = np.zeros(H * W, np.int64)
    PR = np.zeros(H * W, np.int64)
    cost = np.zeros(H * W, np.float64)
    steps = np.zeros(H * W, np.int64)
    c00 = w3 * np.abs(I - I).ravel()
    cost[:] = c00

    # the current set: the pixels still active, compacted when a quarter of them have stopped
    cur = np.flatnonzero(~((c00 > T) | (np.tile(ncol, H) == 0)))
    ys, xc = np.divmod(cur, W)
    base = ys * Wp + xc + pad
    n = ncol[xc]
    A = cur.size
    # E[d] of the previous and current l-edge (k, k-d) and r-edge (k-d, k), d = 0..b (b+1: absent, +inf)
    Lp = np.full((b + 2, A), INF)
    Up = np.full((b + 2, A), INF)
    Lc = np.full((b + 2, A), INF)
    Uc = np.full((b + 2, A), INF)
    Lp[0] = Up[0] = c00[cur]
    # the patterns of the last b+1 steps: left[j] = I[x - (k - j)], right[j] = I[x + (k - j)] (ring by step)
    left = [np.take(flat, base)] + [None] * b
    right = [left[0]] + [None] * b
    active = np.ones(A, bool)
    pl = np.zeros(A, np.int64)
    pr = np.zeros(A, np.int64)
    cs = c00[cur].copy()
    last = np.zeros(A, np.int64)  # the last step each pixel computed

    k = 0
    while A:
        k += 1
        m = min(b, k)
        left = [np.take(flat, base - k)] + left[:b]
        right = [np.take(flat, base + k)] + right[:b]
        Lk, Rk = left[0], right[0]
        for d in range(m, 0, -1):
            tl = np.abs(Lk - right[d])           # T(k, k-d)
            np.minimum(np.minimum(Lp[d - 1] + w1 * tl, Lc[d + 1] + w2 * tl), Lp[d] + w3 * tl, out=Lc[d])
            tu = np.abs(left[d] - Rk)            # T(k-d, k)
            np.minimum(np.minimum(Uc[d + 1] + w1 * tu, Up[d - 1] + w2 * tu), Up[d] + w3 * tu, out=Uc[d])
        tc = np.abs(Lk - Rk)
        np.minimum(np.minimum(Uc[1] + w1 * tc, Lc[1] + w2 * tc), Lp[0] + w3 * tc, out=Lc[0])
        Uc[0] = Lc[0]

        # the cheapest border cell, ties to the first of (k,k), (k,k-1), (k-1,k), (k,k-2), ...
        best = Lc[0].copy()
        j = np.zeros(A, np.int64)  # 0: (k, k); 2d - 1: (k, k-d); 2d: (k-d, k)
        for d in range(1, m + 1):
            a = Lc[d] < best
            np.copyto(best, Lc[d], where=a)
            np.copyto(j, 2 * d - 1, where=a)
            a = Uc[d] < best
            np.copyto(best, Uc[d], where=a)
            np.copyto(j, 2 * d, where=a)
        np.copyto(last, k, where=active)
        take = active & (best < INF)  # nothing reachable: step k-1's result stands
        dd = (j + 1) // 2
        odd = (j & 1) == 1
        np.copyto(pl, np.where(odd | (j == 0), k, k - dd), where=take)
        np.copyto(pr, np.where(odd, k - dd, k), where=take)
        np.copyto(cs, best, where=take)
        active = take & ~(best > T) & (k < n)
        Lp, Lc = Lc, Lp
        Up, Uc = Uc, Up
        alive = int(np.count_nonzero(active))
        if alive < A - A // 4:  # compact: results of the stopped pixels out, the others' state kept
            stopped = ~active
            idx = cur[stopped]
            PL[idx], PR[idx], cost[idx], steps[idx] = pl[stopped], pr[stopped], cs[stopped], last[stopped]
            cur, base, n, last = cur[active], base[active], n[active], last[active]
            pl, pr, cs = pl[active], pr[active], cs[active]
            Lp, Up = Lp[:, active], Up[:, active]
            Lc, Uc = Lc[:, active], Uc[:, active]
            left = [v[active] if v is not None else None for v in left]
            right = [v[active] if v is not None else None for v in right]
            A = alive
            active = np.ones(A, bool)
    shape = (H, W)
    return (PL.reshape(shape).astype(np.uint16), PR.reshape(shape).astype(np.uint16),
            cost.reshape(shape).astype(np.float32), steps.reshape(shape).astype(np.int32))
