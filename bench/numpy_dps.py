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

Only the band cells of the two previous/current border edges are stored:
``E[d]`` is the cost of the cell at distance d from the corner, d = 0..b,
``(k, k-d)`` on the l-edge and ``(k-d, k)`` on the r-edge (d = 0 the corner).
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

    # Per pixel (flattened y * W + x): row offset, column, effective radius.
    ys, xs = np.divmod(np.arange(H * W), W)
    rowbase = ys * W
    if border == "wrap":
        n = np.full(H * W, min(max_radius, W // 2), np.int64)
    else:
        n = np.minimum(np.minimum(xs, W - 1 - xs), max_radius)
    flat = I.ravel()

    def pix(idx, off):
        """I[y, x + off] for the active pixels idx (wrapped or in range)."""
        col = xs[idx] + off
        if border == "wrap":
            col %= W
        return flat[rowbase[idx] + col]

    PL = np.zeros(H * W, np.int64)
    PR = np.zeros(H * W, np.int64)
    cost = np.zeros(H * W, np.float64)
    steps = np.zeros(H * W, np.int64)

    # Step 0: C(0,0) = w3 * |I[x] - I[x]|.
    c00 = w3 * np.abs(flat - flat)
    cost[:] = c00
    active = np.flatnonzero(~((c00 > T) | (n == 0)))
    # Previous step's edges, shape (active, b+1); step 0 has only the corner.
    Lp = np.full((active.size, b + 1), INF)
    Up = np.full((active.size, b + 1), INF)
    Lp[:, 0] = Up[:, 0] = c00[active]

    k = 0
    while active.size:
        k += 1
        m = min(b, k)  # offsets 0..m exist and are in the band
        A = active.size
        Lc = np.full((A, b + 2), INF)  # column b+1: the absent neighbour of d = b
        Uc = np.full((A, b + 2), INF)
        Lpp = np.concatenate([Lp, np.full((A, 1), INF)], axis=1)
        Upp = np.concatenate([Up, np.full((A, 1), INF)], axis=1)
        # l-edge (k, k-d), r ascending = d descending; predecessors
        # left (k-1, k-d) = Lp[d-1], up (k, k-d-1) = Lc[d+1], diag (k-1, k-1-d) = Lp[d].
        # r-edge (k-d, k): left (k-d-1, k) = Uc[d+1], up (k-d, k-1) = Up[d-1], diag Up[d].
        # Offsets d > k-1 of step k-1 are absent (+inf in Lp/Up already).
        for d in range(m, 0, -1):
            tl = np.abs(pix(active, -k) - pix(active, k - d))      # T(k, k-d)
            tu = np.abs(pix(active, -(k - d)) - pix(active, k))    # T(k-d, k)
            Lc[:, d] = np.minimum(np.minimum(Lpp[:, d - 1] + w1 * tl, Lc[:, d + 1] + w2 * tl),
                                  Lpp[:, d] + w3 * tl)
            Uc[:, d] = np.minimum(np.minimum(Uc[:, d + 1] + w1 * tu, Upp[:, d - 1] + w2 * tu),
                                  Upp[:, d] + w3 * tu)
        tc = np.abs(pix(active, -k) - pix(active, k))              # T(k, k)
        corner = np.minimum(np.minimum(Uc[:, 1] + w1 * tc, Lc[:, 1] + w2 * tc), Lpp[:, 0] + w3 * tc)
        Lc[:, 0] = Uc[:, 0] = corner

        # Candidates in tie order (k,k), (k,k-1), (k-1,k), (k,k-2), (k-2,k), ...
        cand = np.empty((A, 2 * m + 1))
        cand[:, 0] = corner
        cand[:, 1::2] = Lc[:, 1:m + 1]
        cand[:, 2::2] = Uc[:, 1:m + 1]
        j = np.argmin(cand, axis=1)  # first minimum
        best = cand[np.arange(A), j]
        dd = (j + 1) // 2
        bl = np.where((j % 2 == 1) | (j == 0), k, k - dd)
        br = np.where((j % 2 == 0), k, k - dd)

        steps[active] = k
        reach = best < INF
        done = ~reach  # nothing reachable: keep step k-1's result
        upd = active[reach]
        PL[upd] = bl[reach]
        PR[upd] = br[reach]
        cost[upd] = best[reach]
        done |= reach & (best > T)          # Pe > T: the failing step's cell
        done |= n[active] <= k              # step n was the last
        keep = ~done
        active = active[keep]
        Lp = Lc[keep, :b + 1]
        Up = Uc[keep, :b + 1]

    shape = (H, W)
    return (PL.reshape(shape).astype(np.uint16), PR.reshape(shape).astype(np.uint16),
            cost.reshape(shape).astype(np.float32), steps.reshape(shape).astype(np.int32))
