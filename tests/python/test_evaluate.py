"""The evaluation's metric code against a hand-made truth (hand-computed
expected values), and `dpsym evaluate` end to end on short simulated runs.
No accuracy threshold is asserted: the evaluation reports the accuracy."""

import subprocess
import sys

import numpy as np
import pytest

import dpsym
from dpsym import evaluate
from dpsym.evaluate import FrameScore, Tally


def roi(bearing, error=1.0):
    # only the bearing and the error matter to the metrics
    return dpsym.MotionROI(0, 10, 0, bearing, error)


def truth(**people):
    row = {"frame": 0, "person0_bearing": None, "person0_width": None, "person1_bearing": None,
           "person1_width": None}
    for k, (b, w) in people.items():
        row[f"{k}_bearing"], row[f"{k}_width"] = b, w
    return row


def test_metrics_against_a_hand_made_truth():
    t = Tally(W=360, roi_width=10, k=3)  # ROI half-width 5 degrees
    # A: person 0 at 0 (10 wide), top ROI at 8: |8| <= 5 + 5, a hit, error 8
    t.observe(FrameScore(np.zeros(360), [roi(8)], True), truth(person0=(0.0, 10.0)))
    # B: person 0 at 170, top ROI at -175 (15 away across the seam): a miss, error 15;
    #    the second ROI at 179 (9 away) puts person 0 among the k
    t.observe(FrameScore(np.zeros(360), [roi(-175), roi(179), roi(0)], True), truth(person0=(170.0, 10.0)))
    # C, D: nobody visible; C fires (a false alarm), D does not
    t.observe(FrameScore(np.zeros(360), [roi(30)], True), truth())
    t.observe(FrameScore(np.zeros(360), [roi(30)], False), truth())
    # E: only person 1, at 90; top ROI at 92 (on them) but the method does not fire
    t.observe(FrameScore(np.zeros(360), [roi(92)], False), truth(person1=(90.0, 6.0)))
    m = t.metrics()
    assert m["person0"] == 1 / 2
    assert m["among_k"] == 2 / 2
    assert m["anyone"] == 2 / 3          # A and E on someone, B not
    assert m["tracked"] == 1 / 3         # A only: B misses, E does not fire
    assert m["false_alarm"] == 1 / 2
    assert m["err_median"] == pytest.approx(11.5)
    assert m["err_p90"] == pytest.approx(8 + 0.9 * 7)


def test_tracks_replace_the_rois_when_given():
    t = Tally(W=360, roi_width=10, k=3)
    # the ROIs are far off, the track is on the person: the track counts
    t.observe(FrameScore(np.zeros(360), [roi(100)], True, bearings=[2.0, 100.0]), truth(person0=(0.0, 4.0)))
    # no confirmed track: nothing to report, a miss that does not fire
    t.observe(FrameScore(np.zeros(360), [roi(0)], False, bearings=[]), truth(person0=(0.0, 4.0)))
    m = t.metrics()
    assert m["person0"] == 1 / 2 and m["tracked"] == 1 / 2 and m["err_median"] == 2.0


def test_the_edge_of_the_overlap():
    # ROI half-width 5, person half-width 3: a hit at exactly 8 degrees, a miss just beyond
    for d, hit in ((8.0, True), (8.001, False), (-8.0, True)):
        t = Tally(W=360, roi_width=10, k=1)
        t.observe(FrameScore(np.zeros(360), [roi(179.0 + d)], True), truth(person0=(179.0, 6.0)))
        assert t.metrics()["person0"] == (1.0 if hit else 0.0), d


def test_unknown_methods_and_scenarios_are_refused():
    with pytest.raises(ValueError, match="unknown scenario"):
        evaluate.run(["nowhere"], ["mog2"], progress=False)
    with pytest.raises(ValueError, match="unknown method"):
        fe = dpsym.simulate.Camera().front_end()
        evaluate.run_sequence([], [], fe, ["nothing"])


def test_every_method_runs_and_reports(tmp_path):
    res = evaluate.run(["walk"], list(evaluate.METHODS), frames=14, progress=False)
    assert {r.method for r in res} == set(evaluate.METHODS)
    for r in res:
        # the first 3 train; the deciding detectors calibrate on their own 8 (docs/decision.md)
        decides = r.method.startswith("fused") or "_decided" in r.method
        assert r.frames == 14 - (8 if decides else 3), r.method
        for name in ("person0", "anyone", "tracked", "false_alarm"):
            v = r.metrics[name]
            assert v is None or 0.0 <= v <= 1.0
    text = evaluate.markdown(res)
    assert text.count("\n") == len(res) + 1


def test_cli_evaluate_writes_the_report_and_the_plot(tmp_path):
    p = subprocess.run([sys.executable, "-m", "dpsym", "evaluate", "--scenarios", "walk,empty", "--methods",
                        "paper,mog2,framediff", "--frames", "12", "-o", str(tmp_path / "E.md"), "--plot",
                        str(tmp_path / "E.png"), "-q"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    md = (tmp_path / "E.md").read_text()
    assert md.startswith("# Motion evaluation") and md.count("| walk ") == 3 and md.count("| empty ") == 3
    import cv2
    assert cv2.imread(str(tmp_path / "E.png")) is not None


def test_cli_evaluate_heldout_seed_reports_the_other_renderings(tmp_path):
    p = subprocess.run([sys.executable, "-m", "dpsym", "evaluate", "--scenarios", "walk", "--methods",
                        "paper,mog2", "--frames", "10", "--heldout-seed", "1", "-o", str(tmp_path / "E.md"), "-q"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    md = (tmp_path / "E.md").read_text()
    main, held = md.split("## Held-out check: the same scenarios rendered from seed 1")
    # the held-out table is the run on seed 1, the main one the run on seed 0 (ms left out: timing differs)
    names = ("person0", "anyone", "among_k", "tracked", "false_alarm", "detection", "on_person", "err_median")
    tables = []
    for seed, part in ((0, main), (1, held)):
        rows = evaluate.markdown(evaluate.run(["walk"], ["paper", "mog2"], frames=10, seed=seed, progress=False),
                                 names).splitlines()[2:]
        got = [" | ".join(c.strip() for c in line.split("|")[1:-2]) for line in part.splitlines()
               if line.startswith("| walk ")]
        assert got == [" | ".join(c.strip() for c in r.split("|")[1:-1]) for r in rows]
        tables.append(got)
    assert tables[0] != tables[1]  # the two seeds render different scenes
    assert "load average" in md
    bad = subprocess.run([sys.executable, "-m", "dpsym", "evaluate", "--scenarios", "walk", "--seed", "1",
                          "--heldout-seed", "1", "-q"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "--heldout-seed" in bad.stderr


def test_cli_evaluate_on_a_users_sequence(tmp_path):
    sim = dpsym.simulate.scenario("walk", frames=10)
    sim.write_frames(tmp_path / "seq")
    sim.camera.front_end().save(str(tmp_path / "fe.yml"))
    p = subprocess.run([sys.executable, "-m", "dpsym", "evaluate", str(tmp_path / "seq"), "--truth",
                        str(tmp_path / "seq" / "truth.csv"), "--front-end", str(tmp_path / "fe.yml"),
                        "--methods", "mog2", "-q", "-o", str(tmp_path / "E.md")],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "| seq " in (tmp_path / "E.md").read_text()
    bad = subprocess.run([sys.executable, "-m", "dpsym", "evaluate", str(tmp_path / "seq"), "-q"],
                         capture_output=True, text=True, timeout=600)
    assert bad.returncode == 2 and "--truth" in bad.stderr


def test_the_firing_threshold_is_calibrated_on_the_reference_frames():
    from dpsym.evaluate.motion import FIRE_FACTOR, _Symmetry
    s = [np.array([1.0, 2.0, 3.0, 4.0, 5.0]), np.array([1.0, 5.0, 3.0, 4.0, 5.0]),
         np.array([2.0, 5.0, 3.0, 4.0, 4.0])]
    d = _Symmetry(5, 3, error="signature_difference", roi_width=1)
    d.sigs = s
    # consecutive reference frames: peaks (5-2)^2 = 9 and (2-1)^2 = 1
    assert d._calibrate() == FIRE_FACTOR * 9
    p = _Symmetry(5, 3, roi_width=1)
    p.sigs = s
    # leave-one-out: frame 0 against the mean of 1 and 2: column 1: (5 - 2)^2 = 9, the largest of the three
    loo = [max((np.mean([x for j, x in enumerate(s) if j != i], axis=0) - s[i]) ** 2) for i in range(3)]
    assert max(loo) == 9 and p._calibrate() == FIRE_FACTOR * 9
