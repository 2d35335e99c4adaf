"""The number of DP cells DPS computed, counted exactly from its result.

Contract (docs/DPS.md section 1): a pixel computes the cell (0,0), then the
borders B_k = {(l, r) : max(l, r) = k} for k = 1, 2, ... until it stops; the
cells of B_k it evaluates are the *valid* ones under the mask. Which step was
the last one follows from the result (PL, PR):

* the result of step k (stop on Pe > T, or after step n) is a cell of B_k,
  so the last step is max(PL, PR);
* a step with no reachable cell returns the previous result, so its own
  step k = max(PL, PR) + 1 was computed too and does not show in the result.

Under ``none``, ``band(b)`` and ``sector(s)`` masks the diagonal (k, k) is
always valid, and every valid cell has a finite cost (all costs are finite),
so (k, k) is reachable from (k-1, k-1) and the second case never happens:
the count below is **exact** for those masks. For a ``custom`` mask a step
can be unreachable; the count is then a **lower bound** (by at most the cells
of one step per pixel), and ``dp_cells`` says so through ``exact=False``.

Valid cells of B_k (k >= 1), d = k - min(l, r) the distance from the corner,
the corner counted once and every d >= 1 twice ((k, k-d) and (k-d, k)):

    none       2k + 1
    band(b)    2 min(b, k) + 1
    sector(s)  2 #{d = 1..k : d <= s k} + 1   (the same double comparison as the C++ mask)
    custom     sum over B_k of M[l][r] != 0   (the corner counted valid, as in the C++ mask)
"""

import numpy as np


def _per_step_band(b, K):
    """Cumulative cells of steps 1..K under band(b), K an int array."""
    K = K.astype(np.int64)
    small = np.minimum(K, b)
    # sum_{k=1}^{K} (2 min(b, k) + 1) = sum_{k<=min(K,b)} (2k+1) + (K - b)^+ (2b + 1)
    return small * small + 2 * small + np.maximum(K - b, 0) * (2 * b + 1)


def dp_cells(PL, PR, mask="band", band=2, sector=0.5, custom_mask=None, return_exact=False):
    """Total DP cells that DPS evaluated for the pixels whose results are PL, PR.

    PL, PR: integer arrays of any (equal) shape, as returned by dpsym.symmetry.
    mask: "none", "band" (with ``band``), "sector" (with ``sector``) or
    "custom" (with ``custom_mask``, the (R+1) x (R+1) matrix). Returns an int
    (and, with return_exact=True, whether the count is exact: True for none,
    band and sector, False for custom, where it is a lower bound).
    """
    PL = np.asarray(PL, np.int64)
    PR = np.asarray(PR, np.int64)
    if PL.shape != PR.shape:
        raise ValueError("PL and PR must have the same shape")
    K = np.maximum(PL, PR).ravel()  # last step computed
    exact = True
    if mask == "band":
        per_pixel = _per_step_band(int(band), K)
    elif mask == "none":
        per_pixel = K * K + 2 * K
    elif mask in ("sector", "custom"):
        kmax = int(K.max()) if K.size else 0
        step = np.zeros(kmax + 1, np.int64)  # valid cells of B_k
        for k in range(1, kmax + 1):
            if mask == "sector":
                d = np.arange(1, k + 1)
                step[k] = 2 * int(np.count_nonzero(d <= float(sector) * k)) + 1
            else:
                M = np.asarray(custom_mask) != 0
                if k < M.shape[0]:
                    step[k] = int(M[k, :k + 1].sum() + M[:k, k].sum())
        exact = mask == "sector"
        per_pixel = np.cumsum(step)[K]
    else:
        raise ValueError(f"unknown mask {mask!r}")
    total = int(per_pixel.sum()) + K.size  # + the cell (0,0) of every pixel
    return (total, exact) if return_exact else total


EXACT_FOR = ("none", "band", "sector")
