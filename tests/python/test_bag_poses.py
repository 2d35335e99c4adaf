"""Poses from a bag's pose topic (dpsym.bags.read_pose_topic,
interpolate_poses) and `dpsym map build / locate` on bags: bags written with
rosbags' writers (ROS 1, ROS 2 sqlite3 and MCAP) holding an image topic and
a pose topic (nav_msgs/msg/Odometry, geometry_msgs/msg/PoseStamped or
PoseWithCovarianceStamped) at other stamps, the robot moving on a straight
line at constant speed while turning at a constant rate through +-180
degrees: the pose at any time is known in closed form, so the map's place
poses are checked against that formula."""

import math

import cv2
import numpy as np
import pytest

pytest.importorskip("rosbags.highlevel", reason="rosbags is not installed (pip install dpsym[ros])")
pytest.importorskip("rosbags.image", reason="rosbags-image is not installed (pip install dpsym[ros])")

import dpsym  # noqa: E402
from dpsym import bags  # noqa: E402
from dpsym.frames import InputError  # noqa: E402

from synthetic_scene import panoramas  # noqa: E402
from test_bags import (IMAGE, KINDS, STRING, T0, image_msg, read_csv, run, seconds, stamp,  # noqa: E402
                       string_msg, write_bag)
from cli_asserts import assert_usage  # noqa: E402

ODOMETRY = "nav_msgs/msg/Odometry"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
POSE_COV = "geometry_msgs/msg/PoseWithCovarianceStamped"

# the motion, t seconds after T0: x = 1 + 2 t, y = -3 t, yaw = 140 + 100 t degrees (it passes 180 at t = 0.4,
# between the poses at 0.37 and 0.44 s, where image 4 is)
POSE_TIMES = [0.30, 0.37, 0.44, 0.51]  # the pose messages; the images are at 0.25 + 0.04 i (test_bags.seconds)


def truth(t):
    """(x, y, heading in [-180, 180)) at t seconds after T0; dpsym's heading turns as the bearing does,
    clockwise seen from above: minus the yaw."""
    return 1 + 2 * t, -3 * t, (-(140 + 100 * t) + 180) % 360 - 180


def arc(a, b):
    """|a - b| of two headings in degrees, the shorter way round."""
    return abs((a - b + 180) % 360 - 180)


def pose_stamp(store, t):
    Header, Time = store.types["std_msgs/msg/Header"], store.types["builtin_interfaces/msg/Time"]
    ns = round(t * 1e9)
    kw = {"seq": 0} if "seq" in Header.__dataclass_fields__ else {}
    return Header(stamp=Time(sec=T0 + ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id="odom", **kw)


def geometry_pose(store, t):
    """The pose at t; the quaternion of the unwrapped yaw (w < 0 beyond 180 degrees: q and -q are one rotation)."""
    T = store.types
    x, y, _ = truth(t)
    half = math.radians(140 + 100 * t) / 2
    return T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.5),
                                       orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(half),
                                                                                      w=math.cos(half)))


def with_cov(store, pose):
    return store.types["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36))


def pose_msg(msgtype, t):
    def make(store, _i):
        T = store.types
        if msgtype == POSE_STAMPED:
            return T[POSE_STAMPED](header=pose_stamp(store, t), pose=geometry_pose(store, t))
        if msgtype == POSE_COV:
            return T[POSE_COV](header=pose_stamp(store, t), pose=with_cov(store, geometry_pose(store, t)))
        V3 = T["geometry_msgs/msg/Vector3"]
        twist = T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=V3(x=0.0, y=0.0, z=0.0), angular=V3(x=0.0, y=0.0, z=0.0)),
            covariance=np.zeros(36))
        return T[ODOMETRY](header=pose_stamp(store, t), child_frame_id="base_link",
                           pose=with_cov(store, geometry_pose(store, t)), twist=twist)
    return make


def walk_bag(tmp_path, kind, msgtype=ODOMETRY, n=8, name="walk", second_camera=False):
    frames = panoramas(n)
    topics = {
        "/pano": (IMAGE, [lambda s, i, a=a: image_msg(s, i, a, "mono8") for a in frames]),
        "/odom": (msgtype, [pose_msg(msgtype, t) for t in POSE_TIMES]),
        "/chatter": (STRING, [string_msg] * 2),
    }
    if second_camera:
        topics["/other"] = (IMAGE, [lambda s, i: image_msg(s, i, frames[0][:40], "mono8")] * 3)
    return write_bag(tmp_path / name, kind, topics), frames


# ------------------------------------------------------------------ the library

@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("msgtype", [ODOMETRY, POSE_STAMPED, POSE_COV])
def test_read_pose_topic_gives_the_poses_written(tmp_path, kind, msgtype):
    path, _ = walk_bag(tmp_path, kind, msgtype)
    track = bags.read_pose_topic(str(path), "/odom")
    assert isinstance(track, bags.PoseTrack)
    np.testing.assert_allclose(track.stamps, [T0 + t for t in POSE_TIMES], rtol=0, atol=1e-6)
    for k, t in enumerate(POSE_TIMES):
        x, y, h = truth(t)
        assert track.x[k] == pytest.approx(x, abs=1e-12) and track.y[k] == pytest.approx(y, abs=1e-12)
        assert arc(track.heading[k], h) < 1e-9 and -180 <= track.heading[k] < 180
    assert track.heading[2] == pytest.approx(176.0, abs=1e-9)  # the yaw 184 degrees, wrapped: -176; negated


def test_yaw_of_a_quaternion():
    for deg in (0.0, 30.0, 90.0, 179.0, -179.0, -90.0):
        r = math.radians(deg) / 2
        assert bags.yaw_degrees(0.0, 0.0, math.sin(r), math.cos(r)) == pytest.approx(deg, abs=1e-9)
        assert bags.yaw_degrees(0.0, 0.0, -math.sin(r), -math.cos(r)) == pytest.approx(deg, abs=1e-9)
    # a rotation of 40 degrees about z after a tilt of 10 degrees about x: the yaw stays 40
    a, b = math.radians(40) / 2, math.radians(10) / 2
    qz, qx = (0.0, 0.0, math.sin(a), math.cos(a)), (math.sin(b), 0.0, 0.0, math.cos(b))
    x1, y1, z1, w1 = qz
    x2, y2, z2, w2 = qx
    q = (w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2, w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
         w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2, w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2)
    assert bags.yaw_degrees(*q) == pytest.approx(40.0, abs=1e-9)


def test_interpolation_is_linear_the_heading_along_the_shorter_arc_and_nan_outside():
    track = bags.PoseTrack(np.array([10.0, 11.0, 13.0]), np.array([0.0, 2.0, 2.0]), np.array([5.0, 5.0, -1.0]),
                           np.array([170.0, -170.0, -150.0]))
    x, y, h = bags.interpolate_poses(track, [9.99, 10.0, 10.25, 10.5, 12.0, 13.0, 13.01])
    nan = float("nan")
    np.testing.assert_allclose(x, [nan, 0.0, 0.5, 1.0, 2.0, 2.0, nan])
    np.testing.assert_allclose(y, [nan, 5.0, 5.0, 5.0, 2.0, -1.0, nan])
    # 170 -> -170 is 20 degrees through 180, not 340 back through 0
    np.testing.assert_allclose(h, [nan, 170.0, 175.0, -180.0, -160.0, -150.0, nan])


@pytest.mark.parametrize("kind", ["ros1", "sqlite3"])
def test_pose_topic_errors_name_the_bag_and_its_topics(tmp_path, kind):
    path, _ = walk_bag(tmp_path, kind)
    with pytest.raises(bags.BagError) as e:
        bags.read_pose_topic(str(path), "/nope")
    msg = str(e.value)
    assert str(path) in msg and "no pose topic /nope" in msg and f"/odom ({ODOMETRY})" in msg \
        and f"/chatter ({STRING})" in msg and isinstance(e.value, InputError)
    with pytest.raises(bags.BagError) as e:
        bags.read_pose_topic(str(path), "/pano")
    assert f"topic /pano is {IMAGE}, not a pose" in str(e.value) and f"/odom ({ODOMETRY})" in str(e.value)
    empty = write_bag(tmp_path / "empty", kind, {"/odom": (ODOMETRY, [])})
    with pytest.raises(bags.BagError, match="the pose topic /odom has no messages"):
        bags.read_pose_topic(str(empty), "/odom")


# ------------------------------------------------------------------ the command line

def expected_place_poses():
    """The pose at each image's stamp from the closed form; None outside the pose topic's span. The map's
    are interpolated between stamps held as float64 seconds (2.4e-7 s apart at 1.7e9 s): tolerances 1e-6 in
    x, y (3 m/s) and 1e-4 degrees in the heading (100 degrees/s)."""
    out = []
    for i in range(8):
        sec, nsec = stamp(i)
        t = (sec - T0) + nsec * 1e-9  # exact to 1e-16 s, unlike the stamp as a float (2.4e-7 s at 1.7e9 s)
        out.append(truth(t) if POSE_TIMES[0] <= t <= POSE_TIMES[-1] else None)
    return out


@pytest.mark.parametrize("kind,msgtype", [("ros1", ODOMETRY), ("sqlite3", POSE_STAMPED), ("mcap", ODOMETRY)])
def test_map_build_poses_from_a_pose_topic(tmp_path, kind, msgtype):
    path, _ = walk_bag(tmp_path, kind, msgtype)
    out = tmp_path / "m.yml"
    p = run("map", "build", path, "--topic", "/pano", "--pose-topic", "/odom", "--panorama", "-o", out)
    assert p.returncode == 0, p.stderr
    assert "3 place(s) outside the time span of /odom have no pose" in p.stderr, p.stderr
    m = dpsym.PlaceMap.load(out)
    assert m.labels == [f"walk:{i}" for i in range(8)]
    want = expected_place_poses()
    assert [w is None for w in want] == [True, True, False, False, False, False, False, True]
    for i, w in enumerate(want):
        got = m.pose(i)
        if w is None:
            assert got is None, (i, got)
        else:
            assert got is not None, i
            assert got.x == pytest.approx(w[0], abs=1e-6) and got.y == pytest.approx(w[1], abs=1e-6), (i, got, w)
            assert arc(got.heading, w[2]) < 1e-4, (i, got, w)
    # image 4 is between poses at headings -177 and 176 degrees: 179 along the shorter arc, not 24.7 the long way
    assert m.pose(3).heading < -170 and m.pose(4).heading > 170


def test_map_build_and_locate_bags_with_start_end_workers_and_truth_topic(tmp_path):
    a, _ = walk_bag(tmp_path, "ros1", name="a")
    b, _ = walk_bag(tmp_path, "mcap", name="b", second_camera=True)  # the workers need to be told the topic
    out = tmp_path / "m.yml"
    p = run("map", "build", a, b, "--topic", "/pano", "--pose-topic", "/odom", "--start", 0.2, "--end", 0.6,
            "--panorama", "-j", 2, "-o", out, "-q")  # bag times 0.2 .. 0.6 s: images 2 .. 6
    assert p.returncode == 0, p.stderr
    m = dpsym.PlaceMap.load(out)
    assert m.labels == [f"{s}:{i}" for s in "ab" for i in range(5)]
    want = expected_place_poses()[2:7]
    for i in range(10):
        w, got = want[i % 5], m.pose(i)
        assert got.x == pytest.approx(w[0], abs=1e-6) and got.y == pytest.approx(w[1], abs=1e-6)
    loc = tmp_path / "loc.csv"
    p = run("map", "locate", a, "--map", out, "--panorama", "--truth-topic", "/odom", "-o", loc)
    assert p.returncode == 0, p.stderr
    rows = read_csv(loc)
    assert len(rows) == 8
    full = expected_place_poses()
    for i, r in enumerate(rows):
        assert float(r["time"]) == seconds(i)
        if full[i] is None:
            assert r["truth_x"] == "" and r["position_error"] == ""
        else:
            assert float(r["truth_x"]) == pytest.approx(full[i][0], abs=1e-6)
            assert arc(float(r["truth_heading"]), full[i][2]) < 1e-4
            assert r["hit"] == ""  # a pose topic has no labels
    for i in range(2, 7):  # a frame of the map is its own best place, at its own pose
        assert rows[i]["label"] == f"a:{i - 2}" and float(rows[i]["position_error"]) == pytest.approx(0, abs=1e-6)


def test_map_pose_topic_usage_errors(tmp_path):
    path, frames = walk_bag(tmp_path, "sqlite3")
    out = tmp_path / "m.yml"
    assert_usage(run("map", "build", path, "--pose-topic", "/nope", "--panorama", "-o", out),
                 str(path), "no pose topic /nope", f"/odom ({ODOMETRY})", f"/pano ({IMAGE})")
    assert_usage(run("map", "build", path, "--pose-topic", "/chatter", "--panorama", "-o", out),
                 str(path), f"/chatter is {STRING}, not a pose", f"/odom ({ODOMETRY})")
    csv_path = tmp_path / "p.csv"
    csv_path.write_text("frame,x,y,heading\n0,0,0,0\n")
    assert_usage(run("map", "build", path, "--pose-topic", "/odom", "--poses", csv_path, "--panorama", "-o", out),
                 "--pose-topic", "--poses", "not both")
    folder = tmp_path / "imgs"
    folder.mkdir()
    cv2.imwrite(str(folder / "a.png"), frames[0])
    assert_usage(run("map", "build", path, folder, "--pose-topic", "/odom", "--panorama", "-o", out),
                 str(folder), "not a ROS bag", "--pose-topic")
    assert_usage(run("map", "build", path, "--topic", "/odom", "--panorama", "-o", out),
                 str(path), f"topic /odom is {ODOMETRY}, not an image")
    assert not out.exists()
    two, _ = walk_bag(tmp_path, "mcap", name="two", second_camera=True)
    assert_usage(run("map", "build", two, "--pose-topic", "/odom", "--panorama", "-o", out),
                 str(two), "2 image topics", "--topic")
    m = tmp_path / "ok.yml"
    assert run("map", "build", path, "--panorama", "-o", m, "-q").returncode == 0
    assert_usage(run("map", "locate", folder, "--map", m, "--truth-topic", "/odom", "--panorama", "-o",
                     tmp_path / "l.csv"), str(folder), "--truth-topic", "not a ROS bag")
    assert_usage(run("map", "locate", path, "--map", m, "--truth-topic", "/odom", "--truth", csv_path,
                     "--panorama", "-o", tmp_path / "l.csv"), "--truth or --truth-topic")
    assert_usage(run("map", "locate", path, "--map", m, "--truth-topic", "/chatter", "--panorama", "-o",
                     tmp_path / "l.csv"), str(path), "not a pose")


def test_a_maps_bag_poses_come_back_out_of_locate_bag_out_with_the_odometrys_yaw(tmp_path):
    """The heading's sense end to end: odometry yaw -> map build --pose-topic -> map locate --bag-out ->
    /dpsym/pose. Each frame of the map's own recording is its own best place at heading offset 0, so the
    PoseStamped written for it must hold the odometry's yaw at its stamp (REP 103 in, REP 103 out), and
    x, y its position: a sign lost on either side would show as yaw -y."""
    from rosbags.highlevel import AnyReader
    from pathlib import Path
    path, _ = walk_bag(tmp_path, "mcap")
    out = tmp_path / "m.yml"
    p = run("map", "build", path, "--topic", "/pano", "--pose-topic", "/odom", "--panorama", "-o", out, "-q")
    assert p.returncode == 0, p.stderr
    loc, bag_out = tmp_path / "loc.csv", tmp_path / "located"
    p = run("map", "locate", path, "--topic", "/pano", "--map", out, "--panorama", "-o", loc, "--bag-out", bag_out)
    assert p.returncode == 0, p.stderr
    rows = read_csv(loc)
    poses = []
    with AnyReader([Path(bag_out)]) as r:
        conns = [c for c in r.connections if c.topic == "/dpsym/pose"]
        for c, _, raw in r.messages(connections=conns):
            poses.append(r.deserialize(raw, c.msgtype))
    inside = [i for i, w in enumerate(expected_place_poses()) if w is not None]
    assert [int(r["frame"]) for r in rows if r["heading_estimate"] != ""] == inside
    assert len(poses) == len(inside) == 5
    for i, msg in zip(inside, poses):
        assert rows[i]["label"] == f"walk:{i}" and float(rows[i]["heading"]) == 0.0, rows[i]
        sec, nsec = stamp(i)
        t = (sec - T0) + nsec * 1e-9
        yaw = (140 + 100 * t + 180) % 360 - 180  # the odometry's yaw at the image's stamp (closed form)
        q = msg.pose.orientation
        got = math.degrees(math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z)))
        assert arc(got, yaw) < 1e-3, (i, got, yaw)
        assert msg.pose.position.x == pytest.approx(1 + 2 * t, abs=1e-5)
        assert msg.pose.position.y == pytest.approx(-3 * t, abs=1e-5)
