"""`dpsym map build / locate` on a small simulated route (dpsym.simulate.routes):
the map's places against descriptors computed here from the frames (numpy
column sums of H), the locate CSV against the map and the truth, local worker
processes and a Dask LocalCluster giving the same map as one process, exit
codes; and the route's ground truth (positions, headings as the panorama's
circular shift)."""

import csv
import subprocess
import sys

import cv2
import numpy as np
import pytest

import dpsym
from dpsym.simulate import routes
from cli_asserts import assert_usage


def run(*args):
    return subprocess.run([sys.executable, "-m", "dpsym", *map(str, args)], capture_output=True, text=True,
                          timeout=600)


@pytest.fixture(scope="module")
def route_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("route")
    r = routes.Route.generate(places=4, seed=3)
    r.front_end().save(d / "fe.yml")
    r.write_run("map", d / "map")
    r.write_run("lamps", d / "lamps", seed=1)
    # a second recording for the batch path: the same places, every other one
    (d / "map2").mkdir()
    for k in (1, 3):
        img = cv2.imread(str(d / "map" / f"frame_{k:05d}.png"))
        cv2.imwrite(str(d / "map2" / f"frame_{k // 2:05d}.png"), img)
    return d, r


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# --------------------------------------------------------------- routes

def test_route_truth_and_heading_convention(route_dir):
    d, r = route_dir
    rows = read_csv(d / "lamps" / "poses.csv")
    assert [x["label"] for x in rows] == [p.label for p in r.places]
    assert all(float(x["x"]) == p.x and float(x["y"]) == p.y for x, p in zip(rows, r.places))
    xs = [p.x for p in r.places]
    assert all(abs(b - a) == pytest.approx(1.0) for a, b in zip(xs, xs[1:]))  # 1 m apart along the serpentine
    # a heading h rolls the panorama by -h degrees (landmarks at b - h): check with the
    # grey column means of the place seen at heading 0 and at 40 under the same light
    v0 = routes.Visit(r.places[0], 0.0, "map")
    v1 = routes.Visit(r.places[0], 40.0, "map")
    fe = r.front_end()
    g0 = fe(r.render(v0)).astype(float).mean(0)
    g1 = fe(r.render(v1)).astype(float).mean(0)
    W = g0.size
    c = [np.dot(g1 - g1.mean(), np.roll(g0 - g0.mean(), s)) for s in range(W)]
    s = int(np.argmax(c))
    assert ((s - W) if s > W // 2 else s) == -round(40 * W / 360)
    with pytest.raises(ValueError, match="unknown condition"):
        r.visits("fog")


# --------------------------------------------------------------- build and locate

def test_build_and_locate(route_dir, tmp_path):
    d, r = route_dir
    m_path = tmp_path / "m.yml"
    p = run("map", "build", d / "map", "--poses", d / "map" / "poses.csv", "--front-end", d / "fe.yml",
            "-o", m_path, "-q")
    assert p.returncode == 0, p.stderr
    m = dpsym.PlaceMap.load(m_path)
    assert m.labels == [pl.label for pl in r.places]
    assert [m.pose(i) for i in range(len(m))] == [dpsym.PlacePose(pl.x, pl.y, 0.0) for pl in r.places]
    fe = dpsym.OmniFrontEnd.load(d / "fe.yml")
    pipe = dpsym.SignaturePipeline()
    for i in range(len(m)):
        H = pipe.compute(fe(cv2.imread(str(d / "map" / f"frame_{i:05d}.png")))).hysteresis
        np.testing.assert_array_equal(m.descriptor(i)[0], H.astype(np.float64).sum(axis=0))

    out = tmp_path / "out.csv"
    p = run("map", "locate", d / "lamps", "--map", m_path, "--front-end", d / "fe.yml",
            "--truth", d / "lamps" / "poses.csv", "-o", out, "-k", "2")
    assert p.returncode == 0, p.stderr
    assert "recall@1" in p.stderr
    rows = read_csv(out)
    truth = read_csv(d / "lamps" / "poses.csv")
    assert len(rows) == len(truth)
    hits = 0
    for row, t in zip(rows, truth):
        H = pipe.compute(fe(cv2.imread(str(d / "lamps" / f"frame_{int(row['frame']):05d}.png")))).hysteresis
        best = m.locate(H.astype(np.float64).sum(axis=0), 2)
        assert int(row["place"]) == best[0].index and row["label"] == best[0].label
        assert float(row["heading"]) == pytest.approx(best[0].heading, abs=1e-4)
        assert row["truth_label"] == t["label"]
        assert int(row["hit"]) == (row["label"] == t["label"])
        assert int(row["hit_k"]) == any(b.label == t["label"] for b in best)
        err = abs((float(row["heading_estimate"]) - float(t["heading"]) + 180) % 360 - 180)
        assert float(row["heading_error"]) == pytest.approx(err, abs=1e-3)
        hits += int(row["hit"])
    assert hits >= 1


def map_contents(path):
    m = dpsym.PlaceMap.load(path)
    return m.params, m.labels, [m.pose(i) for i in range(len(m))], [m.descriptor(i) for i in range(len(m))]


def assert_same_map(a, b):
    pa, la, qa, da = map_contents(a)
    pb, lb, qb, db = map_contents(b)
    assert pa == pb and la == lb and qa == qb
    assert len(da) == len(db) and all(np.array_equal(x, y) for x, y in zip(da, db))


def test_workers_give_the_same_map_as_one_process(route_dir, tmp_path):
    d, _ = route_dir
    args = ["map", "build", d / "map", d / "map2", "--front-end", d / "fe.yml", "--descriptor", "symmetry",
            "--bands", "2", "-q"]
    assert run(*args, "-j", "1", "-o", tmp_path / "one.yml").returncode == 0
    p = run(*args, "-j", "2", "-o", tmp_path / "two.yml")
    assert p.returncode == 0, p.stderr
    assert_same_map(tmp_path / "one.yml", tmp_path / "two.yml")
    labels = dpsym.PlaceMap.load(tmp_path / "two.yml").labels
    assert labels == ["map:0", "map:1", "map:2", "map:3", "map2:0", "map2:1"]  # input order


def test_dask_cluster_gives_the_same_map(route_dir, tmp_path):
    distributed = pytest.importorskip("dask.distributed", reason="dask[distributed] is not installed")
    from dpsym.cli import main
    d, _ = route_dir
    args = ["map", "build", str(d / "map"), str(d / "map2"), "--front-end", str(d / "fe.yml"), "-q"]
    assert main(args + ["-j", "1", "-o", str(tmp_path / "local.yml")]) == 0
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp", host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        assert main(args + ["--scheduler", cluster.scheduler_address, "-o", str(tmp_path / "dask.yml")]) == 0
    assert_same_map(tmp_path / "local.yml", tmp_path / "dask.yml")


# --------------------------------------------------------------- errors

@pytest.mark.parametrize("j", ["1", "2"])
def test_a_recording_that_fails_is_named_and_no_map_is_written(route_dir, tmp_path, j):
    d, _ = route_dir
    bad = tmp_path / "bad"
    bad.mkdir()
    for k in range(3):  # its third frame has another size: the stream fails at frame 2
        img = cv2.imread(str(d / "map" / f"frame_{k:05d}.png"))
        cv2.imwrite(str(bad / f"frame_{k:05d}.png"), img if k < 2 else cv2.resize(img, (64, 64)))
    p = run("map", "build", d / "map", bad, "--front-end", d / "fe.yml", "-j", j, "-q", "-o", tmp_path / "m.yml")
    assert p.returncode == 1, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"dpsym map: {bad}: ") and "frame 2" in lines[0], p.stderr
    assert not (tmp_path / "m.yml").exists()


def test_usage_errors(route_dir, tmp_path):
    d, _ = route_dir
    p = run("map")
    assert p.returncode == 2 and "build" in p.stderr and p.stdout == ""
    assert_usage(run("map", "build", d / "map", d / "map2", "--poses", d / "map" / "poses.csv", "-o",
                     tmp_path / "m.yml"), "--poses is given 1 time(s) for 2 input(s)")
    assert_usage(run("map", "build", d / "map", "--every", "0", "-o", tmp_path / "m.yml"), "--every")
    assert_usage(run("map", "build", d / "map", "--bands", "0", "-o", tmp_path / "m.yml"), "bands")
    m = tmp_path / "m.yml"
    assert run("map", "build", d / "map", "--front-end", d / "fe.yml", "-o", m, "-q").returncode == 0
    assert_usage(run("map", "locate", d / "lamps", "--map", m, "--descriptor", "fourier", "-o", tmp_path / "o.csv"),
                 "holds 'axes' descriptors")
    old = tmp_path / "old.yml"
    old.write_text(m.read_text().replace("dpsym_map_format: 2", "dpsym_map_format: 0"))
    assert_usage(run("map", "locate", d / "lamps", "--map", old, "-o", tmp_path / "o.csv"), "dpsym_map_format 0")
    params = tmp_path / "p.yml"
    dpsym.PipelineParams().save(params)
    assert_usage(run("map", "locate", d / "lamps", "--map", params, "-o", tmp_path / "o.csv"),
                 "not a dpsym place map")
    empty = tmp_path / "empty.yml"
    dpsym.PlaceMap().save(empty)
    assert_usage(run("map", "locate", d / "lamps", "--map", empty, "-o", tmp_path / "o.csv"), "no places")
    # another panorama width than the map's: a failure of the run, one line
    p = run("map", "locate", d / "lamps", "--map", m, "--front-end", d / "fe.yml", "--width", "360",
            "-o", tmp_path / "o.csv")
    assert p.returncode == 2 and "geometry comes from the --front-end file" in p.stderr


def test_no_dask_is_a_usage_error(route_dir, tmp_path, monkeypatch):
    from dpsym.cli import main
    d, _ = route_dir
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # import fails
    code = main(["map", "build", str(d / "map"), "--scheduler", "tcp://127.0.0.1:1", "-o", str(tmp_path / "m.yml")])
    assert code == 2


# --------------------------------------------------------------- evaluation

def test_evaluation_report_on_a_tiny_route():
    from dpsym.evaluate import localisation as loc_eval
    res = loc_eval.evaluate(places=3, seed=5, conditions=["dimmed"], jobs=1)
    names = [n for n, _ in loc_eval.EVAL_DESCRIPTORS]
    for n in names:
        m = res["metrics"][("dimmed", n)]
        assert m["recall1"] in (0, 1 / 3, 2 / 3, 1) and m["recall1"] <= m["recall5"] == 1  # 3 places: all in the top 5
    timing = loc_eval.time_queries(sizes=(20,), queries=5)
    assert all(v["found"] == 1.0 for v in timing.values())
    text = loc_eval.report(res, timing, 1.0, "test")
    for section in ("## Recall@1", "## Recall@5", "## Median heading error", "## Query time", "## Targets"):
        assert section in text
    assert text.count("| dimmed |") == 4  # the four tables


@pytest.mark.parametrize("cmd", ["build", "locate", "evaluate"])
def test_map_subcommands_have_help(cmd):
    p = run("map", cmd, "--help")
    assert p.returncode == 0 and p.stdout.startswith("usage: dpsym map " + cmd), p.stdout + p.stderr


def test_locate_summary_recall_is_over_the_labelled_frames(route_dir, tmp_path):
    """A truth whose last frames have no label: their hit is empty, and the printed recall counts only the
    frames that have one (it once divided by every frame)."""
    d, r = route_dir
    m_path = tmp_path / "m.yml"
    assert run("map", "build", d / "map", "--poses", d / "map" / "poses.csv", "--front-end", d / "fe.yml", "-o",
               m_path, "-q").returncode == 0
    rows = read_csv(d / "lamps" / "poses.csv")
    for x in rows[2:]:
        x["label"] = ""
    truth = tmp_path / "truth.csv"
    with open(truth, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    out = tmp_path / "out.csv"
    p = run("map", "locate", d / "lamps", "--map", m_path, "--front-end", d / "fe.yml", "--truth", truth, "-o",
            out, "-k", "2")
    assert p.returncode == 0, p.stderr
    got = read_csv(out)
    assert [x["hit"] != "" for x in got] == [True, True, False, False]
    hits = sum(int(x["hit"]) for x in got[:2])
    hits_k = sum(int(x["hit_k"]) for x in got[:2])
    assert f"recall@1 {hits / 2:.0%}, recall@2 {hits_k / 2:.0%} of the 2 labelled frame(s)" in p.stderr, p.stderr
