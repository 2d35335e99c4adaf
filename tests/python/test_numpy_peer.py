"""The benchmark's numpy peer (bench/numpy_dps.py) gives what dpsym.symmetry
gives, to the tie: the worked example of docs/DPS.md (values written by hand
in the spec) and random images over both borders, bands, thresholds and
weights, including rows where most pixels stop early and a few run long
(the peer compacts its set of pixels only now and then, so stopped pixels
must never take a later step's result)."""

import os
import sys

import numpy as np
import pytest

import dpsym

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
from numpy_dps import numpy_symmetry  # noqa: E402


def test_the_worked_example_of_the_spec():
    row = np.array([[5, 3, 1, 4, 9, 4, 1, 3, 5, 7, 0, 0, 2]], np.uint8)
    PL, PR, cost, steps = numpy_symmetry(row, threshold=5, band=2, max_radius=64, border="clip")
    assert PL[0].tolist() == [0, 1, 2, 1, 4, 5, 4, 4, 2, 3, 0, 1, 0]
    assert PR[0].tolist() == [0, 0, 1, 3, 4, 3, 4, 2, 3, 2, 2, 0, 0]
    np.testing.assert_array_equal(steps, np.maximum(PL, PR))


@pytest.mark.parametrize("seed", range(12))
def test_random_images_equal_dpsym(seed):
    rng = np.random.default_rng(seed)
    H, W = int(rng.integers(1, 10)), int(rng.integers(1, 90))
    levels = int(rng.integers(2, 9))
    img = (rng.integers(0, levels, (H, W)) * (255 // levels)).astype(np.uint8)
    if seed % 3 == 0:  # a flat stripe: a few pixels run to the radius while their neighbours stop
        img[:, W // 3:W // 3 + 9] = 128
    kw = dict(threshold=float(rng.choice([0.0, 7.0, 40.0, 300.0])),
              weights=tuple(float(w) for w in rng.choice([0.5, 1.0, 2.0], 3)),
              band=int(rng.integers(0, 4)), max_radius=int(rng.integers(0, 30)),
              border=str(rng.choice(["clip", "wrap"])))
    ref = dpsym.symmetry(img, **kw)
    PL, PR, cost, steps = numpy_symmetry(img, **kw)
    np.testing.assert_array_equal(PL, ref.PL)
    np.testing.assert_array_equal(PR, ref.PR)
    np.testing.assert_array_equal(cost, ref.cost)
    np.testing.assert_array_equal(steps, np.maximum(PL, PR))
