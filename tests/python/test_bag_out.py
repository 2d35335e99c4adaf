"""Results as ROS 2 bags (dpsym.bags.BagSink, `--bag-out` of `dpsym track` and
`dpsym map locate`): the bags written are read back with rosbags' AnyReader
and compared with the CSV rows of the same run, parsed here with the csv
module, and with the stamps of the input bags the tests write themselves."""

import csv
import math
import pickle
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

pytest.importorskip("rosbags.highlevel", reason="rosbags is not installed (pip install dpsym[ros]; make python "
                                                "installs it)")
pytest.importorskip("rosbags.image", reason="rosbags-image is not installed (pip install dpsym[ros])")

from rosbags.highlevel import AnyReader  # noqa: E402

from dpsym import bags  # noqa: E402
from dpsym.frames import InputError, StreamError, close_all  # noqa: E402

from synthetic_scene import panoramas  # noqa: E402
from test_bags import IMAGE, image_msg, run, stamp, write_bag  # noqa: E402
from cli_asserts import assert_one_line

POSE = "geometry_msgs/msg/PoseStamped"
MARKERS = "visualization_msgs/msg/MarkerArray"
STRING = "std_msgs/msg/String"


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_bag(path):
    """{topic: (msgtype, [(log time ns, message)])} of a bag folder."""
    out: dict = {}
    with AnyReader([Path(path)]) as r:
        for c in r.connections:
            out.setdefault(c.topic, (c.msgtype, []))
        for c, t, raw in r.messages():
            out[c.topic][1].append((t, r.deserialize(raw, c.msgtype)))
    return out


def ns(header):
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def stamp_ns(i):
    sec, nsec = stamp(i)
    return sec * 1_000_000_000 + nsec


def yaw_degrees(q):
    """The rotation about z of a quaternion with x = y = 0, degrees in [-180, 180)."""
    assert q.x == 0 and q.y == 0
    return (math.degrees(2 * math.atan2(q.z, q.w)) + 180) % 360 - 180


def wrap(a):
    return (a + 180) % 360 - 180


def panorama_bag(tmp_path, n=8, kind="mcap"):
    frames = panoramas(n)
    return write_bag(tmp_path / "walk", kind, {
        "/pano": (IMAGE, [lambda s, i, a=a: image_msg(s, i, a, "mono8") for a in frames])}), frames


TRACK = ["--panorama", "--method", "symmetry", "--reference", 3, "--no-video", "-q"]


# ------------------------------------------------------------------ dpsym track --bag-out

def test_track_bag_out_round_trips_a_bag(tmp_path):
    src, frames = panorama_bag(tmp_path)
    out = tmp_path / "result"
    p = run("track", src, "--topic", "/pano", "--tracker", "-o", tmp_path / "o", "--bag-out", out, *TRACK)
    assert p.returncode == 0, p.stderr
    rows = read_csv(tmp_path / "o" / "track.csv")
    assert len(rows) == 8
    bag = read_bag(out)
    assert {t: ty for t, (ty, _) in bag.items()} == {"/dpsym/roi": POSE, "/dpsym/annotated": IMAGE,
                                                      "/dpsym/tracks": MARKERS}
    # one annotated image per frame, stamped (header and log time) with the input's stamp to the nanosecond
    images = bag["/dpsym/annotated"][1]
    assert [t for t, _ in images] == [stamp_ns(i) for i in range(8)]
    assert [ns(m.header) for _, m in images] == [stamp_ns(i) for i in range(8)]
    for _, m in images:
        assert m.encoding == "bgr8" and m.header.frame_id == "camera" and m.step == 3 * m.width
        assert m.width >= frames[0].shape[1] and m.height >= frames[0].shape[0] and len(m.data) == m.step * m.height
    # the ROI bearings: those of the CSV rows with a bearing that did not decide "nothing moved"
    shown = [(k, r) for k, r in enumerate(rows) if r["bearing"] and r.get("detected") != "0"]
    assert shown, rows  # the figure is seen: the test is not empty
    assert any(r["bearing"] and r["detected"] == "0" for r in rows)  # a frame with a bearing and no motion
    rois = bag["/dpsym/roi"][1]
    assert [t for t, _ in rois] == [stamp_ns(k) for k, _ in shown]
    for (t, m), (k, r) in zip(rois, shown):
        assert ns(m.header) == t and m.header.frame_id == "camera"
        assert (m.pose.position.x, m.pose.position.y, m.pose.position.z) == (0, 0, 0)
        assert wrap(-yaw_degrees(m.pose.orientation) - float(r["bearing"])) == pytest.approx(0, abs=1e-9)
    # the tracks: one MarkerArray per frame, a DELETEALL first, then an arrow per track
    arrays = bag["/dpsym/tracks"][1]
    assert [t for t, _ in arrays] == [stamp_ns(i) for i in range(8)]
    best_seen = 0
    for (t, m), r in zip(arrays, rows):
        first, *arrows = m.markers
        assert first.action == 3  # DELETEALL
        assert all(a.action == 0 and a.type == 0 and ns(a.header) == t for a in arrows)  # ADD, ARROW
        confirmed = [a for a in arrows if (a.color.r, a.color.g, a.color.b, a.color.a) == pytest.approx(
            (0.1, 0.9, 0.2, 1.0))]
        tentative = [a for a in arrows if a.color.a == pytest.approx(0.4)]
        assert len(confirmed) + len(tentative) == len(arrows)
        assert len(confirmed) == int(r["tracks"] or 0)
        if r["track_id"]:
            best, = [a for a in confirmed if a.id == int(r["track_id"])]
            assert wrap(-yaw_degrees(best.pose.orientation) - float(r["track_bearing"])) == \
                pytest.approx(0, abs=1e-9)
            best_seen += 1
    assert best_seen >= 1  # some frame has a confirmed track
    # the result bag is itself an input: its annotated topic reads as frames with the same stamps
    with bags.open_source(str(out), topic="/dpsym/annotated") as again:
        got = [(t.ns, f.shape) for _, t, f in again]
    assert [t for t, _ in got] == [stamp_ns(i) for i in range(8)]
    assert got[0][1] == (images[0][1].height, images[0][1].width, 3)
    summary = (tmp_path / "o" / "summary.md").read_text()
    assert str(out) in summary


def test_track_bag_out_of_a_folder_is_stamped_by_the_frame_rate(tmp_path):
    folder = tmp_path / "p"
    folder.mkdir()
    for i, f in enumerate(panoramas(6)):
        cv2.imwrite(str(folder / f"{i:03d}.png"), f)
    p = run("track", folder, "-o", tmp_path / "o", "--bag-out", tmp_path / "b", *TRACK)
    assert p.returncode == 0, p.stderr
    bag = read_bag(tmp_path / "b")
    assert set(bag) == {"/dpsym/roi", "/dpsym/annotated"}  # no tracker, no tracks topic
    images = bag["/dpsym/annotated"][1]
    # no time in a folder: frame / 15 s (the tracker's default rate); the CSV's time stays empty
    want = [round(i * 1e9 / 15) for i in range(6)]
    assert [t for t, _ in images] == want and [ns(m.header) for _, m in images] == want
    assert [r["time"] for r in read_csv(tmp_path / "o" / "track.csv")] == [""] * 6
    p = run("track", folder, "-o", tmp_path / "o2", "--fps", 4, "--bag-out", tmp_path / "b2", *TRACK)
    assert p.returncode == 0, p.stderr
    rows = read_csv(tmp_path / "o2" / "track.csv")
    assert [float(r["time"]) for r in rows] == [i / 4 for i in range(6)]
    assert [t for t, _ in read_bag(tmp_path / "b2")["/dpsym/annotated"][1]] == [i * 250_000_000 for i in range(6)]
    rois = read_bag(tmp_path / "b2")["/dpsym/roi"][1]
    shown = [r for r in rows if r["bearing"] and r.get("detected") != "0"]
    assert len(rois) == len(shown) > 0
    assert [t for t, _ in rois] == [int(r["frame"]) * 250_000_000 for r in shown]


def test_track_bag_out_usage_errors_exit_2_before_the_work(tmp_path):
    src, _ = panorama_bag(tmp_path, n=4)
    taken = tmp_path / "taken"
    taken.mkdir()
    p = run("track", src, "-o", tmp_path / "o", "--bag-out", taken, *TRACK)
    assert_one_line(p, 2, "--bag-out", str(taken), "exists already")
    assert list(taken.iterdir()) == [] and not (tmp_path / "o" / "track.csv").exists()
    (tmp_path / "file").write_text("x")
    assert_one_line(run("track", src, "-o", tmp_path / "o", "--bag-out", tmp_path / "file", *TRACK), 2,
                    "exists already")
    missing = tmp_path / "no" / "such" / "bag"
    p = run("track", src, "-o", tmp_path / "o", "--bag-out", missing, *TRACK)
    assert_one_line(p, 2, "--bag-out", str(missing), "does not exist")
    assert not (tmp_path / "no").exists()


def test_track_failing_mid_way_keeps_the_frames_before_in_a_readable_bag(tmp_path):
    src, _ = panorama_bag(tmp_path)
    truth = tmp_path / "truth.csv"
    with open(truth, "w") as f:  # 5 rows for 8 frames: the run fails at frame 5
        f.write("frame,people,person0_bearing,person0_width\n")
        for i in range(5):
            f.write(f"{i},1,10.0,20.0\n")
    out = tmp_path / "result"
    # --start: the frames to read are not known before the work, so the truth's end is found at frame 5
    # (a whole topic's count is: then a short truth is a usage error before the work)
    p = run("track", src, "--truth", truth, "-o", tmp_path / "o", "--bag-out", out, "--start", 0, *TRACK)
    assert_one_line(p, 1, "no row for frame 5", "bag")
    assert len(read_csv(tmp_path / "o" / "track.csv")) == 5
    bag = read_bag(out)
    assert [t for t, _ in bag["/dpsym/annotated"][1]] == [stamp_ns(i) for i in range(5)]
    assert all(t < stamp_ns(5) for t, _ in bag["/dpsym/roi"][1])


# ------------------------------------------------------------------ dpsym map locate --bag-out

def test_map_locate_bag_out_poses_are_the_csv_rows(tmp_path):
    frames = panoramas(4)
    folder = tmp_path / "mapping"
    folder.mkdir()
    for i, f in enumerate(frames):
        cv2.imwrite(str(folder / f"{i:03d}.png"), f)
    poses = tmp_path / "poses.csv"
    poses.write_text("frame,x,y,heading,label\n0,0.5,1.0,10,a\n1,1.5,1.0,-30,b\n2,2.5,-1.25,170,c\n"
                     "3,3.5,2.0,0,d\n")
    m = tmp_path / "m.yml"
    p = run("map", "build", folder, "--panorama", "--poses", poses, "-o", m, "-q")
    assert p.returncode == 0, p.stderr
    query = [np.roll(f, 37, axis=1) for f in frames[::-1]]  # turned, in another order
    src = write_bag(tmp_path / "query", "mcap", {"/pano": (IMAGE, [lambda s, i, a=a: image_msg(s, i, a, "mono8")
                                                                    for a in query])})
    out = tmp_path / "located"
    p = run("map", "locate", src, "--map", m, "--panorama", "-o", tmp_path / "l.csv", "--bag-out", out, "-q")
    assert p.returncode == 0, p.stderr
    rows = read_csv(tmp_path / "l.csv")
    assert [float(r["time"]) for r in rows] == [s + n * 1e-9 for s, n in map(stamp, range(4))]
    bag = read_bag(out)
    assert {t: ty for t, (ty, _) in bag.items()} == {"/dpsym/pose": POSE, "/dpsym/place": STRING}
    places = bag["/dpsym/place"][1]
    assert [(t, msg.data) for t, msg in places] == [(stamp_ns(i), r["label"]) for i, r in enumerate(rows)]
    assert [r["label"] for r in rows] == ["d", "c", "b", "a"]  # located: the poses below are those of the places
    got = bag["/dpsym/pose"][1]
    assert len(got) == 4
    for i, ((t, msg), r) in enumerate(zip(got, rows)):
        assert t == ns(msg.header) == stamp_ns(i) and msg.header.frame_id == "map"
        pos = msg.pose.position
        assert (pos.x, pos.y, pos.z) == (float(r["place_x"]), float(r["place_y"]), 0.0)
        assert wrap(-yaw_degrees(msg.pose.orientation) - float(r["heading_estimate"])) == pytest.approx(0, abs=1e-9)
        assert float(r["heading_estimate"]) == pytest.approx(wrap(float(r["place_heading"]) + float(r["heading"])),
                                                             abs=1e-3)
    # a map without poses: the place labels alone
    m2 = tmp_path / "m2.yml"
    assert run("map", "build", folder, "--panorama", "-o", m2, "-q").returncode == 0
    p = run("map", "locate", src, "--map", m2, "--panorama", "-o", tmp_path / "l2.csv", "--bag-out",
            tmp_path / "b2", "-q")
    assert p.returncode == 0, p.stderr
    bag = read_bag(tmp_path / "b2")
    assert bag["/dpsym/pose"][1] == [] and len(bag["/dpsym/place"][1]) == 4
    # errors before the work, one line, exit 2
    p = run("map", "locate", src, "--map", m, "--panorama", "-o", tmp_path / "l3.csv", "--bag-out", out, "-q")
    assert_one_line(p, 2, "--bag-out", "exists already")
    assert not (tmp_path / "l3.csv").exists()


# ------------------------------------------------------------------ the sink itself

def test_a_sink_failure_keeps_the_messages_before_and_the_bag_reads_back(tmp_path):
    path = tmp_path / "b"
    sink = bags.BagSink(path, ["roi", "place"], rate=10.0)
    sink.roi(0, None, 45.0)
    sink.place(1, bags.Stamp(12, 5), "x")
    with pytest.raises(ValueError, match="without the annotated stream"):
        sink.image(2, None, np.zeros((2, 2, 3), np.uint8))
    err = RuntimeError("the job failed")
    close_all([sink], err)  # finished, not replacing the job's error
    assert not getattr(err, "__notes__", None)
    bag = read_bag(path)
    (t0, roi), = bag["/dpsym/roi"][1]
    assert t0 == 0 and yaw_degrees(roi.pose.orientation) == pytest.approx(-45.0)
    assert [(t, m.data) for t, m in bag["/dpsym/place"][1]] == [(12_000_000_005, "x")]
    with pytest.raises(StreamError, match="closed before frame 3") as e:
        sink.roi(3, None, 0.0)
    assert e.value.frame == 3
    with pytest.raises(InputError, match="exists already"):
        bags.BagSink(path, ["roi"])
    with pytest.raises(ValueError, match="unknown bag stream"):
        bags.BagSink(tmp_path / "c", ["nope"])
    assert not (tmp_path / "c").exists()


def test_stamps_keep_their_nanoseconds():
    t = bags.Stamp(1_700_000_000, 290_000_001)
    assert t == 1_700_000_000 + 290_000_001 * 1e-9 and t.ns == 1_700_000_000_290_000_001
    assert round(float(t) * 1e9) != t.ns  # what a float alone would lose
    u = pickle.loads(pickle.dumps(t))
    assert isinstance(u, bags.Stamp) and u.ns == t.ns and u == t


def test_without_rosbags_a_bag_out_says_how_to_install(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "rosbags.rosbag2", None)  # import fails
    with pytest.raises(InputError, match=r"pip install dpsym\[ros\]"):
        bags.check_bag_out(str(tmp_path / "b"), "--bag-out")
    assert not (tmp_path / "b").exists()


# ------------------------------------------------------------------ several inputs

def bag_contents(path):
    """Every message of a bag as (topic, log time, header stamp, the message's bytes) in log-time order: two
    bags with equal contents give equal lists."""
    out = []
    with AnyReader([Path(path)]) as r:
        for c, t, raw in r.messages():
            msg = r.deserialize(raw, c.msgtype)
            out.append((c.topic, t, ns(msg.header) if hasattr(msg, "header") else None, bytes(raw)))
    return sorted(out, key=lambda m: (m[1], m[0]))


@pytest.mark.parametrize("j", [1, 2])
def test_track_several_bags_with_bag_out_gives_each_the_bag_of_one_input(tmp_path, j):
    for d in ("x", "y"):
        (tmp_path / d).mkdir()
    a, _ = panorama_bag(tmp_path / "x")
    b = write_bag(tmp_path / "y" / "walk2", "ros1", {
        "/pano": (IMAGE, [lambda s, i, f=f: image_msg(s, i, f, "mono8") for f in panoramas(7, start=150)])})
    want = {}
    for x in (a, b):
        out = tmp_path / f"alone-{x.name}"
        p = run("track", x, "--tracker", "-o", out, "--bag-out", out / "res", *TRACK)
        assert p.returncode == 0, p.stderr
        want[x.stem] = bag_contents(out / "res")
    p = run("track", a, b, "--tracker", "-o", tmp_path / "many", "--bag-out", "res", "-j", j, *TRACK)
    assert p.returncode == 0, p.stderr
    for x in (a, b):
        got = bag_contents(tmp_path / "many" / f"{x.stem}.track" / "res")
        assert len(got) > 14 and got == want[x.stem]
        assert "res" in (tmp_path / "many" / f"{x.stem}.track" / "summary.md").read_text()
    assert len(want[b.stem]) != len(want[a.stem])  # two bags, not one written twice


def test_track_several_inputs_bag_out_is_a_name_and_never_over_a_bag(tmp_path):
    for d in ("x", "y"):
        (tmp_path / d).mkdir()
    a, _ = panorama_bag(tmp_path / "x")
    b, _ = panorama_bag(tmp_path / "y")
    b = b.rename(tmp_path / "y" / "other")
    assert_one_line(run("track", a, b, "-o", tmp_path / "many", "--bag-out", tmp_path / "res", *TRACK), 2,
                    "--bag-out", "a name (no folder)")
    (tmp_path / "many" / "other.track" / "res").mkdir(parents=True)
    p = run("track", a, b, "-o", tmp_path / "many", "--bag-out", "res", *TRACK)
    assert_one_line(p, 2, "other.track", "exists already")
    assert not (tmp_path / "many" / "walk.track").exists()  # checked before any folder or file is written
