"""`dpsym map evaluate --map M --queries REC --truth CSV` (dpsym.evaluate.recorded):
the metrics of a recorded route against numbers worked out by hand on
made-up rows, and, on a small simulated route written as image folders, the
report's numbers against the per-frame CSV recomputed here, the plot, and the
usage errors (exit 2 before the work)."""

import csv
import math

import cv2
import numpy as np
import pytest

from dpsym.evaluate import recorded

from test_localisation_cli import assert_usage, read_csv, route_dir, run  # noqa: F401  (route_dir: a fixture)


def row(frame, score, truth, place, heading_error=1.0):
    """A locate row: the true (x, y), the best place's (x, y) or None, and the error between them."""
    err = math.hypot(place[0] - truth[0], place[1] - truth[1]) if place else None
    return {"frame": frame, "score": score, "truth_x": truth[0], "truth_y": truth[1],
            "place_x": place[0] if place else None, "place_y": place[1] if place else None,
            "position_error": err, "heading_error": heading_error if place else None}


PLACES = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [np.nan, np.nan]])  # the last place has no pose


def test_metrics_by_hand():
    rows = [row(0, 0.9, (0.1, 0.0), (0.0, 0.0), 2.0),    # 0.1 m: correct
            row(1, 0.8, (1.0, 0.3), (2.0, 0.0), 50.0),   # 1.04 m: wrong, a place within 0.3 m exists
            row(2, 0.7, (2.0, 0.0), (2.0, 0.0), 4.0),    # 0: correct
            row(3, 0.6, (5.0, 5.0), (2.0, 0.0), 9.0),    # an unknown place: nothing within 5 m
            row(4, 0.5, (1.2, 0.0), None),               # a best place without a pose: a miss
            {"frame": 5, "score": 0.99, "truth_x": "", "truth_y": ""}]  # no truth: not counted
    res = recorded.route_metrics(rows, PLACES, within=(0.25, 0.5, 2.0), tolerance=0.5)
    assert res["counted"] == 5 and res["skipped"] == 1 and res["posed_places"] == 3
    assert res["recall"] == {0.25: 2 / 5, 0.5: 2 / 5, 2.0: 3 / 5}
    # nearest places: 0.1, 0.3, 0, 5.83, 0.2
    assert res["reachable"] == {0.25: 3 / 5, 0.5: 4 / 5, 2.0: 4 / 5}
    assert res["heading_median"] == 3.0 and res["heading_frames"] == 2  # frames 0 and 2
    # by score: 0 (correct), 1 (wrong), 2 (correct), 3 (wrong), 4 (wrong); 4 frames can be placed within 0.5 m
    assert res["possible"] == 4
    assert res["average_precision"] == pytest.approx(1 * 0.25 + (2 / 3) * 0.25)
    assert res["recall_at_full_precision"] == 0.25 and res["threshold_at_full_precision"] == 0.9
    precision, recall, scores = res["pr_curve"]
    assert precision == pytest.approx([1, 1 / 2, 2 / 3, 2 / 4, 2 / 5]) and scores == [0.9, 0.8, 0.7, 0.6, 0.5]
    assert recall == pytest.approx([0.25, 0.25, 0.5, 0.5, 0.5])


def test_a_wrong_best_frame_has_no_recall_at_full_precision():
    rows = [row(0, 0.9, (1.0, 0.3), (2.0, 0.0)), row(1, 0.8, (0.0, 0.0), (0.0, 0.0))]
    res = recorded.route_metrics(rows, PLACES)
    assert res["recall_at_full_precision"] == 0.0 and math.isnan(res["threshold_at_full_precision"])
    assert res["average_precision"] == pytest.approx(0.5 * 0.5)


def test_metrics_refuse_what_cannot_be_measured():
    with pytest.raises(ValueError, match="no place with a pose"):
        recorded.route_metrics([row(0, 1, (0, 0), None)], np.full((2, 2), np.nan))
    with pytest.raises(ValueError, match="none of the 1 frame"):
        recorded.route_metrics([{"frame": 0, "score": 1, "truth_x": None, "truth_y": None}], PLACES)
    with pytest.raises(ValueError, match="distances"):
        recorded.route_metrics([row(0, 1, (0, 0), (0, 0))], PLACES, within=(0.5, -1))
    with pytest.raises(ValueError, match="tolerance"):
        recorded.route_metrics([row(0, 1, (0, 0), (0, 0))], PLACES, tolerance=float("nan"))


@pytest.fixture(scope="module")
def posed_map(route_dir, tmp_path_factory):
    d, r = route_dir
    m = tmp_path_factory.mktemp("recorded") / "m.yml"
    p = run("map", "build", d / "map", "--poses", d / "map" / "poses.csv", "--front-end", d / "fe.yml", "-o", m,
            "-q")
    assert p.returncode == 0, p.stderr
    return m


def test_map_evaluate_of_a_recorded_route(route_dir, posed_map, tmp_path):
    d, r = route_dir
    out, plot, rows_csv = tmp_path / "r.md", tmp_path / "route.png", tmp_path / "rows.csv"
    p = run("map", "evaluate", "--map", posed_map, "--queries", d / "lamps", "--truth", d / "lamps" / "poses.csv",
            "--front-end", d / "fe.yml", "--within", "0.5,2", "-o", out, "--plot", plot, "--csv", rows_csv, "-q")
    assert p.returncode == 0, p.stderr
    rows = read_csv(rows_csv)
    assert len(rows) == len(r.places) == 4
    truth = read_csv(d / "lamps" / "poses.csv")
    places = [(float(x["x"]), float(x["y"])) for x in read_csv(d / "map" / "poses.csv")]
    text = out.read_text()
    for dist in (0.5, 2.0):
        placed = sum(1 for x in rows if x["position_error"] != "" and float(x["position_error"]) <= dist)
        reach = sum(1 for t in truth if min(math.hypot(float(t["x"]) - px, float(t["y"]) - py)
                                            for px, py in places) <= dist)
        assert f"| {dist:g} m | {placed / 4:.1%} | {reach / 4:.1%} |" in text, text
    assert "4 frame(s) with a true position" in text and "average precision" in text
    img = cv2.imread(str(plot))
    assert img is not None and img.shape[1] >= 600 and (img != 255).any()


def test_map_evaluate_usage_errors(route_dir, posed_map, tmp_path):
    d, r = route_dir
    q = ["--queries", d / "lamps", "--front-end", d / "fe.yml"]
    truth = ["--truth", d / "lamps" / "poses.csv"]
    assert_usage(run("map", "evaluate", "--map", posed_map, *truth), "--queries")
    assert_usage(run("map", "evaluate", "--map", posed_map, *q), "true poses")
    assert_usage(run("map", "evaluate", "--map", posed_map, *q, *truth, "--places", 5), "--places", "simulated")
    assert_usage(run("map", "evaluate", *q, *truth), "--queries", "with --map")
    assert_usage(run("map", "evaluate", "--map", posed_map, *q, *truth, "--within", "0.5,x"), "--within")
    assert_usage(run("map", "evaluate", "--map", posed_map, *q, *truth, "--within", "0.5,-1"), "--within")
    assert_usage(run("map", "evaluate", "--map", posed_map, *q, *truth, "--tolerance", 0), "--tolerance")
    assert_usage(run("map", "evaluate", "--map", posed_map, *q, *truth, "--plot", tmp_path / "r.xyz"), "--plot")
    unposed = tmp_path / "u.yml"
    assert run("map", "build", d / "map", "--front-end", d / "fe.yml", "-o", unposed, "-q").returncode == 0
    assert_usage(run("map", "evaluate", "--map", unposed, *q, *truth), "no place has a pose")
    labels = tmp_path / "labels.csv"
    labels.write_text("frame,label\n0,a\n")
    assert_usage(run("map", "evaluate", "--map", posed_map, *q, "--truth", labels), "no row has a pose")
