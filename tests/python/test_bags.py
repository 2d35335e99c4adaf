"""ROS bags as frame sources (dpsym.bags): bags written with rosbags' own
writers (ROS 1 .bag, ROS 2 sqlite3 and MCAP), read back as the frames,
stamps and topic choices written; and `dpsym track BAG --topic T` against
the same frames as an image folder."""

import csv
import re
import shutil
import subprocess
import sys

import cv2
import numpy as np
import pytest

pytest.importorskip("rosbags.highlevel", reason="rosbags is not installed (pip install dpsym[ros]; make python "
                                                "installs it)")
pytest.importorskip("rosbags.image", reason="rosbags-image is not installed (pip install dpsym[ros])")

from rosbags.rosbag1 import Writer as Writer1  # noqa: E402
from rosbags.rosbag2 import StoragePlugin, Writer as Writer2  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from dpsym import bags  # noqa: E402
from dpsym.frames import InputError  # noqa: E402

from synthetic_scene import panoramas  # noqa: E402

ROS2 = get_typestore(Stores.ROS2_HUMBLE)
ROS1 = get_typestore(Stores.ROS1_NOETIC)
KINDS = ["ros1", "sqlite3", "mcap"]
T0 = 1_700_000_000  # the stamps' seconds
BAG_T0 = 5_000_000_000  # the bag times (ns) of the first message; one every 100 ms


def run(*args):
    return subprocess.run([sys.executable, "-m", "dpsym", *map(str, args)], capture_output=True, text=True,
                          timeout=300)


def stamp(i):
    """(sec, nanosec) of message i: 0.25 s and 40 ms a message after T0."""
    ns = 250_000_000 + 40_000_000 * i
    return T0 + ns // 1_000_000_000, ns % 1_000_000_000


def seconds(i):
    sec, nsec = stamp(i)
    return sec + nsec * 1e-9


def header(store, i):
    Header, Time = store.types["std_msgs/msg/Header"], store.types["builtin_interfaces/msg/Time"]
    sec, nsec = stamp(i)
    kw = {"seq": i} if "seq" in Header.__dataclass_fields__ else {}
    return Header(stamp=Time(sec=sec, nanosec=nsec), frame_id="camera", **kw)


def image_msg(store, i, arr, encoding):
    arr = np.ascontiguousarray(arr)
    return store.types["sensor_msgs/msg/Image"](
        header=header(store, i), height=arr.shape[0], width=arr.shape[1], encoding=encoding, is_bigendian=0,
        step=arr.strides[0], data=arr.reshape(-1).view(np.uint8))


def compressed_msg(store, i, arr):
    ok, buf = cv2.imencode(".png", arr)
    assert ok
    return store.types["sensor_msgs/msg/CompressedImage"](header=header(store, i), format="png",
                                                          data=buf.reshape(-1))


def string_msg(store, i):
    return store.types["std_msgs/msg/String"](data=f"hello {i}")


def write_bag(path, kind, topics):
    """A bag at ``path`` (kind: ros1, sqlite3, mcap) with ``topics``: topic ->
    (msgtype, [message(store, i)]); message i of every topic at bag time
    BAG_T0 + i * 100 ms. Returns the path AnyReader opens."""
    store = ROS1 if kind == "ros1" else ROS2
    if kind == "ros1":
        path = path.with_suffix(".bag")
        writer = Writer1(path)
    else:
        writer = Writer2(path, version=9, storage_plugin=StoragePlugin.MCAP if kind == "mcap"
                         else StoragePlugin.SQLITE3)
    with writer as w:
        for topic, (msgtype, makers) in topics.items():
            c = w.add_connection(topic, msgtype, typestore=store)
            for i, make in enumerate(makers):
                msg = make(store, i)
                data = store.serialize_ros1(msg, msgtype) if kind == "ros1" else store.serialize_cdr(msg, msgtype)
                w.write(c, BAG_T0 + i * 100_000_000, data)
    return path


def colour_frames(n=3, h=12, w=16, seed=0):
    rng = np.random.default_rng(seed)
    return [rng.integers(0, 256, (h, w, 3), dtype=np.uint8) for _ in range(n)]


def grey_frames(n=3, h=12, w=16, seed=1):
    rng = np.random.default_rng(seed)
    return [rng.integers(0, 256, (h, w), dtype=np.uint8) for _ in range(n)]


IMAGE = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
STRING = "std_msgs/msg/String"


def every_encoding(tmp_path, kind):
    bgr, rgb, mono, png = colour_frames(seed=0), colour_frames(seed=2), grey_frames(), colour_frames(seed=3)
    path = write_bag(tmp_path / "all", kind, {
        "/bgr": (IMAGE, [lambda s, i, a=a: image_msg(s, i, a, "bgr8") for a in bgr]),
        "/rgb": (IMAGE, [lambda s, i, a=a: image_msg(s, i, a, "rgb8") for a in rgb]),
        "/mono": (IMAGE, [lambda s, i, a=a: image_msg(s, i, a, "mono8") for a in mono]),
        "/png": (COMPRESSED, [lambda s, i, a=a: compressed_msg(s, i, a) for a in png]),
        "/chatter": (STRING, [string_msg] * 3),
    })
    return path, {"bgr": bgr, "rgb": rgb, "mono": mono, "png": png}


def read(path, **kw):
    with bags.open_bag(path, **kw) as src:
        return [(i, t, f) for i, t, f in src], src


@pytest.mark.parametrize("kind", KINDS)
def test_frames_and_stamps_are_what_was_written(tmp_path, kind):
    path, want = every_encoding(tmp_path, kind)
    assert bags.is_bag(str(path))
    got, src = read(path, topic="/bgr")
    assert src.kind == "bag" and src.count == 3 and src.msgtype == IMAGE
    assert [i for i, _, _ in got] == [0, 1, 2]
    assert [t for _, t, _ in got] == [seconds(i) for i in range(3)]
    assert got[0][1] == pytest.approx(T0 + 0.25, abs=1e-6)
    for (_, _, f), a in zip(got, want["bgr"]):
        assert f.dtype == np.uint8 and f.shape == a.shape and np.array_equal(f, a)
    got, _ = read(path, topic="/rgb")  # RGB comes out BGR
    for (_, _, f), a in zip(got, want["rgb"]):
        assert np.array_equal(f, a[:, :, ::-1])
    got, _ = read(path, topic="/png")
    assert [t for _, t, _ in got] == [seconds(i) for i in range(3)]
    for (_, _, f), a in zip(got, want["png"]):
        assert np.array_equal(f, a)
    got, _ = read(path, topic="/mono", color=None)  # as it is: grey
    for (_, _, f), a in zip(got, want["mono"]):
        assert f.ndim == 2 and np.array_equal(f, a)
    got, _ = read(path, topic="/mono")  # BGR like a folder's cv2.imread(IMREAD_COLOR)
    for (_, _, f), a in zip(got, want["mono"]):
        assert f.shape == a.shape + (3,) and np.array_equal(f, cv2.cvtColor(a, cv2.COLOR_GRAY2BGR))
    got, _ = read(path, topic="/bgr", grey=True)
    for (_, _, f), a in zip(got, want["bgr"]):
        assert np.array_equal(f, cv2.cvtColor(a, cv2.COLOR_BGR2GRAY))


def test_a_lone_mcap_file(tmp_path):
    path, want = every_encoding(tmp_path, "mcap")
    lone = tmp_path / "lone.mcap"
    shutil.copy(next(path.glob("*.mcap")), lone)
    got, _ = read(lone, topic="/bgr")
    assert len(got) == 3 and all(np.array_equal(f, a) for (_, _, f), a in zip(got, want["bgr"]))


@pytest.mark.parametrize("kind", KINDS)
def test_the_only_image_topic_is_chosen(tmp_path, kind):
    frames = grey_frames(4)
    path = write_bag(tmp_path / "one", kind, {
        "/chatter": (STRING, [string_msg] * 2),
        "/cam": (IMAGE, [lambda s, i, a=a: image_msg(s, i, a, "mono8") for a in frames]),
    })
    got, src = read(path, color=None)
    assert src.topic == "/cam" and len(got) == 4
    assert all(np.array_equal(f, a) for (_, _, f), a in zip(got, frames))


def test_mono16_is_scaled_to_8_bits(tmp_path):
    a = (np.arange(12 * 16, dtype=np.uint16).reshape(12, 16) * 300)
    path = write_bag(tmp_path / "m16", "sqlite3", {"/depth": (IMAGE, [lambda s, i: image_msg(s, i, a, "mono16")])})
    (_, _, f), = read(path, color=None)[0]
    assert f.dtype == np.uint8 and f.ndim == 2
    assert np.array_equal(f, (a * (255.0 / 65535.0)).astype(np.uint8))


def test_bayer_is_demosaiced_to_bgr(tmp_path):
    raw = grey_frames(1, 12, 16)[0]
    path = write_bag(tmp_path / "bayer", "mcap", {"/raw": (IMAGE, [lambda s, i: image_msg(s, i, raw, "bayer_rggb8")])})
    (_, _, f), = read(path)[0]
    assert f.shape == (12, 16, 3) and np.array_equal(f, cv2.cvtColor(raw, cv2.COLOR_BayerBG2BGR))  # OpenCV's BG: RGGB


def test_a_16_bit_png_is_scaled_to_8_bits(tmp_path):
    a = (np.arange(12 * 16, dtype=np.uint16).reshape(12, 16) * 300)
    path = write_bag(tmp_path / "p16", "sqlite3", {"/png": (COMPRESSED, [lambda s, i: compressed_msg(s, i, a)])})
    (_, _, f), = read(path, color=None)[0]
    assert f.dtype == np.uint8 and np.array_equal(f, (a * (255.0 / 65535.0)).astype(np.uint8))


@pytest.mark.parametrize("kind", KINDS)
def test_several_image_topics_unknown_and_non_image_topics_are_typed_errors(tmp_path, kind):
    path, _ = every_encoding(tmp_path, kind)
    with pytest.raises(bags.TopicChoiceError) as e:
        bags.open_bag(path)
    msg = str(e.value)
    assert str(path) in msg
    for topic, ty in (("/bgr", IMAGE), ("/rgb", IMAGE), ("/mono", IMAGE), ("/png", COMPRESSED)):
        assert f"{topic} ({ty})" in msg
    assert "/chatter" not in msg and isinstance(e.value, InputError)
    with pytest.raises(bags.BagError) as e:
        bags.open_bag(path, topic="/nope")
    assert not isinstance(e.value, bags.TopicChoiceError)
    assert str(path) in str(e.value) and "no topic /nope" in str(e.value) and f"/chatter ({STRING})" in str(e.value)
    with pytest.raises(bags.BagError) as e:
        bags.open_bag(path, topic="/chatter")
    assert str(path) in str(e.value) and f"topic /chatter is {STRING}, not an image" in str(e.value)


def test_a_bag_without_images(tmp_path):
    path = write_bag(tmp_path / "none", "sqlite3", {"/chatter": (STRING, [string_msg])})
    with pytest.raises(bags.BagError, match=r"no image topic.*/chatter \(std_msgs/msg/String\)"):
        bags.open_bag(path)


def test_start_and_end_in_bag_time(tmp_path):
    frames = grey_frames(6)
    path = write_bag(tmp_path / "t", "mcap", {"/cam": (IMAGE, [lambda s, i, a=a: image_msg(s, i, a, "mono8")
                                                               for a in frames])})
    got, src = read(path, start=0.15, end=0.4, color=None)  # bag times 0.2, 0.3, 0.4 s after the first
    assert [t for _, t, _ in got] == [seconds(i) for i in (2, 3, 4)]
    assert all(np.array_equal(f, frames[k]) for (_, _, f), k in zip(got, (2, 3, 4)))
    got, _ = read(path, end=0.1)
    assert len(got) == 2
    got, _ = read(path, limit=2, start=0.3)
    assert [t for _, t, _ in got] == [seconds(3), seconds(4)]
    with pytest.raises(InputError, match="before the start"):
        bags.open_bag(path, start=0.5, end=0.2)


def test_open_source_dispatches_and_topic_needs_a_bag(tmp_path):
    folder = tmp_path / "imgs"
    folder.mkdir()
    cv2.imwrite(str(folder / "a.png"), grey_frames(1)[0])
    with bags.open_source(str(folder)) as src:
        assert src.kind == "folder"
    with pytest.raises(InputError, match="not a ROS bag.*topic goes with a bag alone"):
        bags.open_source(str(folder), topic="/cam")
    with pytest.raises(InputError, match="no such file"):
        bags.open_source(str(tmp_path / "missing.bag"))


def test_without_rosbags_the_error_says_how_to_install(tmp_path, monkeypatch):
    path = write_bag(tmp_path / "x", "sqlite3", {"/cam": (IMAGE, [lambda s, i: image_msg(s, i, grey_frames(1)[0],
                                                                                         "mono8")])})
    monkeypatch.setitem(sys.modules, "rosbags.highlevel", None)  # import fails
    with pytest.raises(InputError, match=r"pip install dpsym\[ros\]"):
        bags.open_bag(path)


# ------------------------------------------------------------------ the command line

def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("kind", ["ros1", "mcap"])
def test_track_a_bag_equals_the_same_frames_as_a_folder(tmp_path, kind):
    frames = panoramas(8)
    path = write_bag(tmp_path / "walk", kind, {
        "/pano": (IMAGE, [lambda s, i, a=a: image_msg(s, i, a, "mono8") for a in frames]),
        "/other": (COMPRESSED, [lambda s, i: compressed_msg(s, i, frames[0])]),
    })
    (tmp_path / "p").mkdir()
    for i, f in enumerate(frames):
        cv2.imwrite(str(tmp_path / "p" / f"{i:03d}.png"), f)
    common = ["--panorama", "--method", "symmetry", "--reference", 3, "--no-video", "-q"]
    p = run("track", path, "--topic", "/pano", "-o", tmp_path / "bag", *common)
    assert p.returncode == 0, p.stderr
    q = run("track", tmp_path / "p", "-o", tmp_path / "folder", *common)
    assert q.returncode == 0, q.stderr
    rows, ref = read_csv(tmp_path / "bag" / "track.csv"), read_csv(tmp_path / "folder" / "track.csv")
    assert len(rows) == 8 and list(rows[0]) == list(ref[0])
    assert [float(r["time"]) for r in rows] == [seconds(i) for i in range(8)]
    assert [r["time"] for r in ref] == [""] * 8  # a folder has no times
    for r, s in zip(rows, ref):
        assert {k: v for k, v in r.items() if k != "time"} == {k: v for k, v in s.items() if k != "time"}
    assert any(r["roi_column"] for r in rows[3:])  # the figure was found: the rows are not empty
    # --start / --end: the frames recorded from 0.25 s to 0.55 s after the first
    p = run("track", path, "--topic", "/pano", "--start", 0.25, "--end", 0.55, "-o", tmp_path / "cut", *common)
    assert p.returncode == 0, p.stderr
    assert [float(r["time"]) for r in read_csv(tmp_path / "cut" / "track.csv")] == [seconds(i) for i in (3, 4, 5)]


def test_track_cli_topic_errors_exit_2_naming_the_topics(tmp_path):
    path, _ = every_encoding(tmp_path, "sqlite3")
    for args, words in (([], ["4 image topics", "/bgr (sensor_msgs/msg/Image)", "/png (sensor_msgs/msg/"
                                                                                  "CompressedImage)", "--topic"]),
                        (["--topic", "/nope"], ["no topic /nope", str(path)]),
                        (["--topic", "/chatter"], ["/chatter is std_msgs/msg/String, not an image", str(path)])):
        p = run("track", path, *args, "--panorama", "-o", tmp_path / "out", "--no-video", "-q")
        assert p.returncode == 2, p.stderr
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
        for w in words:
            assert w in lines[0], lines[0]
    folder = tmp_path / "imgs"
    folder.mkdir()
    cv2.imwrite(str(folder / "a.png"), grey_frames(1)[0])
    p = run("track", folder, "--topic", "/cam", "--panorama", "-o", tmp_path / "o2", "-q")
    assert p.returncode == 2 and "not a ROS bag" in p.stderr, p.stderr


def test_signature_and_panorama_read_a_bag_too(tmp_path):
    frames = panoramas(3)
    path = write_bag(tmp_path / "walk", "sqlite3", {"/pano": (IMAGE, [lambda s, i, a=a: image_msg(s, i, a, "mono8")
                                                                      for a in frames])})
    (tmp_path / "p").mkdir()
    for i, f in enumerate(frames):
        cv2.imwrite(str(tmp_path / "p" / f"{i:03d}.png"), f)
    p = run("signature", path, "-o", tmp_path / "bag.csv", "-q")
    assert p.returncode == 0, p.stderr
    q = run("signature", tmp_path / "p", "-o", tmp_path / "folder.csv", "-q")
    assert q.returncode == 0, q.stderr
    rows, ref = read_csv(tmp_path / "bag.csv"), read_csv(tmp_path / "folder.csv")
    assert [float(r["time"]) for r in rows] == [seconds(i) for i in range(3)]
    assert [{k: v for k, v in r.items() if k != "time"} for r in rows] == \
        [{k: v for k, v in r.items() if k != "time"} for r in ref]
    p = run("panorama", path, "--topic", "/pano", "--end", 0.15, "-o", tmp_path / "panos", "--annulus",
            "180,40,5,39", "--width", 90, "-q")
    assert p.returncode == 0, p.stderr
    assert sorted(x.name for x in (tmp_path / "panos").iterdir()) == ["panorama_00000.png", "panorama_00001.png"]


# ------------------------------------------------------------------ bad bags through the command line

TRACK = ["--panorama", "--method", "symmetry", "--reference", 2, "--no-video", "-q"]


def track_bag(tmp_path, path, *args):
    out = tmp_path / "out"
    p = run("track", path, *args, "-o", out, *TRACK)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    csv_path = out / "track.csv"
    return p, lines[0], read_csv(csv_path) if csv_path.exists() else None


@pytest.mark.parametrize("encoding", ["nv24", "32FC1"])
def test_an_unsupported_encoding_is_one_line_naming_the_bag_topic_and_message(tmp_path, encoding):
    # nv24 is a ROS encoding rosbags.image does not know; 32FC1 has no 8-bit scale dpsym could read it with
    a = np.zeros((80, 360), np.float32) if encoding == "32FC1" else np.zeros((80 * 3, 360), np.uint8)
    path = write_bag(tmp_path / "enc", "sqlite3", {"/cam": (IMAGE, [lambda s, i: image_msg(s, i, a, encoding)] * 2)})
    p, line, _ = track_bag(tmp_path, path)
    assert p.returncode in (1, 2), p.stderr
    for w in (str(path), "message 0 of /cam", encoding):
        assert w in line, line


@pytest.mark.parametrize("kind", ["ros1", "mcap"])
def test_track_cli_unknown_and_non_image_topics_of_every_kind(tmp_path, kind):
    path, _ = every_encoding(tmp_path, kind)
    for topic, words in (("/nope", ["no topic /nope", "/chatter (std_msgs/msg/String)"]),
                         ("/chatter", ["/chatter is std_msgs/msg/String, not an image"])):
        p, line, _ = track_bag(tmp_path, path, "--topic", topic)
        assert p.returncode == 2, p.stderr
        assert str(path) in line and all(w in line for w in words), line


def test_a_corrupt_compressed_image_mid_way_exits_1_keeping_the_rows_before(tmp_path):
    frames = panoramas(6)

    def message(s, i):
        if i != 4:
            return compressed_msg(s, i, frames[i])
        m = compressed_msg(s, i, frames[i])
        m.data = np.frombuffer(b"not a png at all" * 20, np.uint8)
        return m
    path = write_bag(tmp_path / "bad", "mcap", {"/pano": (COMPRESSED, [message] * 6)})
    p, line, rows = track_bag(tmp_path, path)
    assert p.returncode == 1, p.stderr
    for w in (str(path), "message 4 of /pano", "cannot decode"):
        assert w in line, line
    assert [int(r["frame"]) for r in rows] == [0, 1, 2, 3]
    assert [float(r["time"]) for r in rows] == [seconds(i) for i in range(4)]


@pytest.mark.parametrize("kind", ["ros1", "sqlite3"])
def test_images_that_change_size_mid_way_exit_1_naming_the_message_and_both_sizes(tmp_path, kind):
    frames = panoramas(6)
    frames[3] = cv2.resize(frames[3], (180, 40))
    path = write_bag(tmp_path / "sizes", kind, {"/pano": (IMAGE, [lambda s, i, a=a: image_msg(s, i, a, "mono8")
                                                                  for a in frames])})
    p, line, rows = track_bag(tmp_path, path)
    assert p.returncode == 1, p.stderr
    for w in (str(path), "message 3 of /pano", "180x40", "360x80"):
        assert w in line, line
    assert [int(r["frame"]) for r in rows] == [0, 1, 2]


def bag_file(path, kind):
    """The file of a bag that holds its messages."""
    files = [path] if kind == "ros1" else [f for f in path.iterdir() if f.suffix in (".db3", ".mcap")]
    assert len(files) == 1
    return files[0]


def twelve_panoramas(tmp_path, kind, name="cut"):
    frames = panoramas(12)
    return write_bag(tmp_path / name, kind, {"/pano": (IMAGE, [lambda s, i, a=a: image_msg(s, i, a, "mono8")
                                                               for a in frames])})


@pytest.mark.parametrize("kind", KINDS)
def test_a_truncated_bag_is_exit_2_naming_it(tmp_path, kind):
    # cut in half, each kind loses what rosbags opens it by (ROS 1: the index at its end; sqlite3: pages the
    # database needs; MCAP: the summary and end magic): it is not a bag any more, before any frame
    path = twelve_panoramas(tmp_path, kind)
    f = bag_file(path, kind)
    data = f.read_bytes()
    f.write_bytes(data[: len(data) // 2])
    p, line, rows = track_bag(tmp_path, path)
    assert p.returncode == 2, p.stderr
    assert f"{path}: cannot read it as a ROS bag" in line, line
    assert rows is None


@pytest.mark.parametrize("kind", KINDS)
def test_a_bag_damaged_mid_way_exits_1_naming_the_message_and_keeps_the_rows_before(tmp_path, kind):
    path = twelve_panoramas(tmp_path, kind)
    f = bag_file(path, kind)
    data = bytearray(f.read_bytes())
    k = int(len(data) * 0.6)
    data[k:k + 30000] = b"\xff" * 30000  # messages 7 or 8 on (MCAP: its one chunk, so from message 0)
    f.write_bytes(bytes(data))
    p, line, rows = track_bag(tmp_path, path)
    m = re.search(r"cannot read message (\d+) of /pano \(a truncated or corrupt bag\)", line)
    assert m and line.startswith(f"dpsym track: {path}: "), line
    n = int(m.group(1))
    assert n > 5 or kind == "mcap", line
    if n == 0:  # the first message (MCAP: its one chunk): read before the work, so exit 2 and nothing written
        assert p.returncode == 2 and rows is None, p.stderr
        return
    assert p.returncode == 1, p.stderr
    assert [int(r["frame"]) for r in rows] == list(range(n))
    assert [float(r["time"]) for r in rows] == [seconds(i) for i in range(n)]
    assert f"{tmp_path / 'out' / 'track.csv'} keeps the frames before it" in line, line


def test_map_build_on_a_damaged_bag_in_a_worker_exits_1_naming_it(tmp_path):
    good = twelve_panoramas(tmp_path, "sqlite3", "good")
    bad = twelve_panoramas(tmp_path, "ros1", "bad")
    data = bytearray(bad.read_bytes())
    k = int(len(data) * 0.6)
    data[k:k + 30000] = b"\xff" * 30000
    bad.write_bytes(bytes(data))
    p = run("map", "build", good, bad, "--panorama", "-j", 2, "-o", tmp_path / "m.yml", "-q")
    assert p.returncode == 1, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert re.search(rf"{re.escape(str(bad))}: cannot read message \d+ of /pano", lines[0]), lines[0]
    assert not (tmp_path / "m.yml").exists()
