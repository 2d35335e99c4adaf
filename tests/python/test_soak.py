"""The short soak inside `make test` (the long one is `make soak`,
scripts/soak.py): frames through the whole pipeline (front end, DPS, axes,
hysteresis, signature, motion, tracker) sequentially, by 4 threads sharing one
detector under a lock, and by 4 threads with a detector each; the results
identical to a fresh run on the same frames, resident memory flat after the
warm-up."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "scripts"))

import soak  # noqa: E402


def test_short_soak_is_repeatable_and_flat():
    report = soak.soak(300, every=25, warmup_fraction=0.3)
    assert report["distinct_results"] > 250  # the frames differ, so equal digests mean equal results
    assert report["fresh_identical"]
    assert report["shared_identical"]
    assert report["per_thread_identical"]
    for name, mb in report["growth_mb"].items():
        assert mb < 8.0, (name, mb, report["memory"][name])
