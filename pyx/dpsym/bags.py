"""ROS bags as frame sources: the images of one topic of a ROS 1 ``.bag``, a
ROS 2 bag folder (sqlite3 or MCAP storage, the folder with its
``metadata.yaml``) or a lone ``.mcap`` file, read with ``rosbags``
(``pip install dpsym[ros]``).

    from dpsym.bags import interpolate_poses, open_source, read_pose_topic
    with open_source("run.bag", topic="/camera/image_raw") as src:
        for index, stamp, frame in src:   # stamp: the header's, in seconds
            ...
    track = read_pose_topic("run.bag", "/odom")            # stamps, x, y, heading (degrees)
    x, y, heading = interpolate_poses(track, [stamp])      # NaN outside the topic's time span

:func:`open_source` opens a bag as a :class:`BagSource` and anything else
with :func:`dpsym.frames.open_frames`. A bag's frames are what the other
sources give: BGR uint8 (grey with ``grey``; as the message holds them,
grey or BGR, with ``color=None``), from ``sensor_msgs/msg/Image`` (mono8,
mono16 scaled to 8 bits, bgr8, rgb8, rgba8/bgra8, the Bayer and YUV
encodings, through ``rosbags.image``) or ``sensor_msgs/msg/CompressedImage``
(JPEG, PNG: ``cv2.imdecode``). Each frame's time is its header stamp,
``sec + nanosec * 1e-9``. ``start`` / ``end`` keep the messages recorded
between those seconds after the bag's first message (bag time, as
``rosbag play -s`` / ``ros2 bag play --start-offset`` count; ``end``
included).

The topic: the one given, else the bag's only image topic. Several image
topics and none given is a :class:`TopicChoiceError`; a topic the bag does
not have, one that is not an image, or a bag without images is a
:class:`BagError`; both are :class:`dpsym.frames.InputError` (the caller's
to fix) naming the bag and its topics with their types. A message that
cannot be read (a corrupt or truncated bag), decoded or converted (an
encoding ``rosbags.image`` does not know; the 32-bit and floating-point
ones, which have no 8-bit scale) once frames flow, or an image of another
size than the first, is a :class:`dpsym.frames.StreamError` naming the bag,
the topic and the message's index (``frame``: that index). A bag cut so
that rosbags cannot open it is an :class:`dpsym.frames.InputError`.

Poses: :func:`read_pose_topic` reads a whole topic of ``POSE_TYPES``
(``nav_msgs/msg/Odometry``, ``geometry_msgs/msg/PoseStamped``,
``PoseWithCovarianceStamped``; a ROS 1 bag's names come as these) into a
:class:`PoseTrack` in stamp order: x, y of the position and the heading,
the quaternion's yaw in degrees in [-180, 180) (:func:`yaw_degrees`, REP
103: counter-clockwise about z), the unit of ``heading`` in a poses CSV.
:func:`interpolate_poses` gives x, y (linear) and heading (along the
shorter arc) at given times; NaN outside [first stamp, last stamp]. A topic
the bag lacks, one that is not a pose or one without messages is a
:class:`BagError`, a message that cannot be read an
:class:`dpsym.frames.InputError` (poses are read before the work).
"""

from __future__ import annotations

import math
import os
from typing import Iterator, NamedTuple, Optional, Sequence

import cv2
import numpy as np

from .angles import wrap_degrees
from .frames import FrameSource, InputError, StreamError, open_frames

__all__ = ["BagError", "TopicChoiceError", "BagSource", "IMAGE_TYPES", "POSE_TYPES", "INSTALL_HINT", "is_bag",
           "open_bag", "open_source", "PoseTrack", "yaw_degrees", "read_pose_topic", "interpolate_poses"]

IMAGE = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
IMAGE_TYPES = (IMAGE, COMPRESSED)
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
POSE_TYPES = ("nav_msgs/msg/Odometry", POSE_STAMPED, "geometry_msgs/msg/PoseWithCovarianceStamped")
INSTALL_HINT = "pip install dpsym[ros]"


class BagError(InputError):
    """A bag whose topic cannot be used: ``path``, the ``topic`` asked for
    (None: none given) and ``topics``, the bag's (topic, type) pairs."""

    def __init__(self, message: str, path: str, topic: Optional[str], topics: Sequence[tuple]):
        super().__init__(message)
        self.path, self.topic, self.topics = path, topic, list(topics)

    def __reduce__(self):  # picklable, as dpsym.frames.StreamError
        return type(self), (str(self), self.path, self.topic, self.topics)


class TopicChoiceError(BagError):
    """Several image topics and none chosen."""


def is_bag(spec: str) -> bool:
    """Whether ``spec`` names a ROS bag: a ``.bag`` or ``.mcap`` file, or a
    folder with a ``metadata.yaml`` (a ROS 2 bag)."""
    spec = os.fspath(spec)
    if os.path.isdir(spec):
        return os.path.isfile(os.path.join(spec, "metadata.yaml"))
    return spec.lower().endswith((".bag", ".mcap"))


def _listing(topics: Sequence[tuple]) -> str:
    return ", ".join(f"{t} ({ty})" for t, ty in topics) or "none"


def _rosbags(spec: str):
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError as e:
        raise InputError(f"{spec}: reading a ROS bag needs the rosbags packages ({INSTALL_HINT}): {e}") from None
    return AnyReader, get_typestore(Stores.ROS2_HUMBLE)


def _topics(connections) -> dict:
    """topic -> its message type."""
    types: dict = {}
    for c in connections:
        types.setdefault(c.topic, c.msgtype)
    return types


def _choose(spec: str, connections, topic: Optional[str]) -> tuple:
    """(topic, its connections) of the image topic to read."""
    types = _topics(connections)
    topics = sorted(types.items())
    images = [(t, ty) for t, ty in topics if ty in IMAGE_TYPES]
    if topic is None:
        if not images:
            raise BagError(f"{spec}: no image topic ({' or '.join(IMAGE_TYPES)}); its topics: {_listing(topics)}",
                           spec, None, topics)
        if len(images) > 1:
            raise TopicChoiceError(f"{spec}: {len(images)} image topics, choose one (dpsym: --topic): "
                                   f"{_listing(images)}", spec, None, topics)
        topic = images[0][0]
    elif topic not in types:
        raise BagError(f"{spec}: no topic {topic}; its topics: {_listing(topics)}", spec, topic, topics)
    elif types[topic] not in IMAGE_TYPES:
        raise BagError(f"{spec}: topic {topic} is {types[topic]}, not an image ({' or '.join(IMAGE_TYPES)}); "
                       f"its image topics: {_listing(images)}", spec, topic, topics)
    return topic, [c for c in connections if c.topic == topic and c.msgtype in IMAGE_TYPES]


def _frame(msg, msgtype: str, grey: bool, color: Optional[bool]) -> np.ndarray:
    """The message's image: BGR or grey uint8 (``FrameSource`` greys it)."""
    if msgtype == COMPRESSED:
        flag = cv2.IMREAD_GRAYSCALE if grey else cv2.IMREAD_COLOR if color else cv2.IMREAD_UNCHANGED
        img = cv2.imdecode(np.frombuffer(bytes(msg.data), np.uint8), flag)
        if img is None:
            raise ValueError(f"cannot decode its {msg.format or 'compressed'} data")
        if img.dtype == np.uint16:  # a 16-bit PNG: scaled as mono16 is
            img = np.multiply(img, 255.0 / 65535.0).astype(np.uint8)
        elif img.dtype != np.uint8:
            raise ValueError(f"its {msg.format or 'compressed'} data decodes to {img.dtype}, not 8 or 16 bits")
        if img.ndim == 3 and img.shape[2] == 4:
            img = cv2.cvtColor(img, cv2.COLOR_BGRA2BGR)  # no alpha in DPS
    else:
        from rosbags.image import message_to_cvimage
        enc = msg.encoding.lower()
        if enc.startswith(("32s", "32f", "64f")):  # no 8-bit scale to read them with
            raise ValueError(f"its encoding {msg.encoding} is not supported (8- or 16-bit integer images only)")
        native = message_to_cvimage(msg)
        img = message_to_cvimage(msg, "bgr8" if native.ndim == 3 or enc.startswith(("bayer", "yuv", "uyvy",
                                                                                       "yuyv", "nv"))
                                 else "mono8")
        img = np.array(img, dtype=np.uint8, copy=True)  # its own memory, not the message's
        if img.ndim == 3 and img.shape[2] == 4:
            img = cv2.cvtColor(img, cv2.COLOR_BGRA2BGR)
    if color and not grey and img.ndim == 2:
        img = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)  # as cv2.imread(IMREAD_COLOR) gives a grey image
    return img


class BagSource(FrameSource):
    """The frames of one image topic of a bag (``kind`` "bag", ``topic``,
    ``msgtype``); ``count`` is the topic's message count without ``start`` /
    ``end``."""

    def __init__(self, name: str, reader, topic: str, connections: list, *, start_ns: Optional[int] = None,
                 stop_ns: Optional[int] = None, count: Optional[int] = None, fps: Optional[float] = None,
                 grey: bool = False, color: Optional[bool] = True, limit: Optional[int] = None):
        super().__init__("bag", name, fps=fps, count=count, grey=grey, color=color, limit=limit)
        self.topic, self.msgtype = topic, connections[0].msgtype
        self._reader, self._connections = reader, connections
        self._start, self._stop = start_ns, stop_ns

    def close(self) -> None:
        if self._reader is not None:
            self._reader.close()
            self._reader = None

    def __iter__(self) -> Iterator[tuple]:
        if self._reader is None:
            raise RuntimeError(f"{self.name}: the source is closed")
        i = 0
        messages = self._reader.messages(connections=self._connections, start=self._start, stop=self._stop)
        while self._limit is None or i < self._limit:
            try:
                c, _, raw = next(messages)
            except StopIteration:
                return
            except Exception as e:  # a truncated or corrupt bag
                raise StreamError(f"{self.name}: cannot read message {i} of {self.topic} (a truncated or corrupt "
                                  f"bag): {' '.join(str(e).split())}", i) from None
            try:
                msg = self._reader.deserialize(raw, c.msgtype)
                stamp = msg.header.stamp
                t = stamp.sec + stamp.nanosec * 1e-9
                frame = _frame(msg, c.msgtype, self.grey, self.color)
            except Exception as e:
                raise StreamError(f"{self.name}: message {i} of {self.topic} ({c.msgtype}): {e}", i) from None
            try:
                frame = self._checked(i, frame)
            except StreamError as e:  # the size changed: FrameSource's words, and the topic's
                raise StreamError(f"{e} (message {i} of {self.topic})", i) from None
            yield i, t, frame
            i += 1


def _open_reader(spec: str):
    """An open ``rosbags`` AnyReader of the bag ``spec``."""
    if "\0" in spec:
        raise InputError("the input path contains a NUL byte")
    if not os.path.exists(spec):
        raise InputError(f"{spec}: no such file or folder")
    AnyReader, typestore = _rosbags(spec)
    from pathlib import Path
    try:
        reader = AnyReader([Path(spec)], default_typestore=typestore)
        reader.open()
    except Exception as e:  # not a bag, or a broken one
        raise InputError(f"{spec}: cannot read it as a ROS bag: {' '.join(str(e).split())}") from None
    return reader


def open_bag(spec: str, topic: Optional[str] = None, *, start: Optional[float] = None, end: Optional[float] = None,
             grey: bool = False, color: Optional[bool] = True, fps: Optional[float] = None,
             limit: Optional[int] = None) -> BagSource:
    """A :class:`BagSource` for the bag ``spec`` (see the module's contract).
    ``fps`` is the source's frame rate for what needs one (a video's, a
    tracker's time step); the frames' times are their stamps all the same."""
    spec = os.fspath(spec)
    if limit is not None and limit < 1:
        raise InputError(f"the frame limit must be at least 1, got {limit}")
    for name, v in (("start", start), ("end", end)):
        if v is not None and not (v >= 0 and np.isfinite(v)):
            raise InputError(f"{spec}: the {name} must be a number of seconds >= 0, got {v}")
    if start is not None and end is not None and end < start:
        raise InputError(f"{spec}: the end ({end} s) is before the start ({start} s)")
    reader = _open_reader(spec)
    try:
        topic, conns = _choose(spec, reader.connections, topic)
        t0 = reader.start_time
        start_ns = t0 + int(round(start * 1e9)) if start is not None else None
        stop_ns = t0 + int(round(end * 1e9)) + 1 if end is not None else None
        count = sum(c.msgcount for c in conns) if start is None and end is None else None
        return BagSource(spec, reader, topic, conns, start_ns=start_ns, stop_ns=stop_ns, count=count, fps=fps,
                         grey=grey, color=color, limit=limit)
    except BaseException:
        reader.close()
        raise


def open_source(spec: str, *, topic: Optional[str] = None, start: Optional[float] = None,
                end: Optional[float] = None, grey: bool = False, color: Optional[bool] = True,
                fps: Optional[float] = None, limit: Optional[int] = None) -> FrameSource:
    """:func:`open_bag` for a bag (:func:`is_bag`), else
    :func:`dpsym.frames.open_frames`; ``topic``, ``start`` and ``end`` go
    with a bag alone."""
    spec = os.fspath(spec)
    if is_bag(spec):
        return open_bag(spec, topic, start=start, end=end, grey=grey, color=color, fps=fps, limit=limit)
    given = [n for n, v in (("topic", topic), ("start", start), ("end", end)) if v is not None]
    if given:
        raise InputError(f"{spec}: not a ROS bag (a .bag or .mcap file, or a folder with metadata.yaml), and "
                         f"{', '.join(given)} go{'es' if len(given) == 1 else ''} with a bag alone")
    return open_frames(spec, grey=grey, color=color, fps=fps, limit=limit)


# ------------------------------------------------------------------ poses

class PoseTrack(NamedTuple):
    """The poses of a pose topic in stamp order: ``stamps`` (header stamps,
    seconds), ``x``, ``y`` (the position's, in the message's frame) and
    ``heading`` (the yaw in degrees, in [-180, 180)), float64 arrays."""
    stamps: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray


def _pose_of(msg, msgtype: str):
    """The geometry_msgs/msg/Pose of a pose message."""
    return msg.pose if msgtype == POSE_STAMPED else msg.pose.pose  # Odometry, PoseWithCovarianceStamped


def yaw_degrees(x: float, y: float, z: float, w: float) -> float:
    """The yaw (rotation about z, counter-clockwise seen from above: REP 103)
    of the quaternion (x, y, z, w), in degrees in [-180, 180)."""
    return wrap_degrees(math.degrees(math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))))


def read_pose_topic(spec: str, topic: str) -> PoseTrack:
    """Every message of the pose topic ``topic`` of the bag ``spec``
    (``POSE_TYPES``; the whole topic, whatever ``start`` / ``end`` the
    images take) as a :class:`PoseTrack`. A topic the bag does not have, one
    that is not a pose, one without messages (a :class:`BagError`) or a
    message that cannot be read (an :class:`dpsym.frames.InputError` naming
    its index) is the caller's to fix: the poses are read before the work."""
    spec = os.fspath(spec)
    reader = _open_reader(spec)
    try:
        types = _topics(reader.connections)
        topics = sorted(types.items())
        poses = [(t, ty) for t, ty in topics if ty in POSE_TYPES]
        if topic not in types:
            raise BagError(f"{spec}: no pose topic {topic}; its topics: {_listing(topics)}", spec, topic, topics)
        if types[topic] not in POSE_TYPES:
            raise BagError(f"{spec}: topic {topic} is {types[topic]}, not a pose ({', '.join(POSE_TYPES)}); its "
                           f"pose topics: {_listing(poses)}", spec, topic, topics)
        conns = [c for c in reader.connections if c.topic == topic and c.msgtype in POSE_TYPES]
        rows = []
        messages = reader.messages(connections=conns)
        i = 0
        while True:
            try:
                c, _, raw = next(messages)
            except StopIteration:
                break
            except Exception as e:  # a truncated or corrupt bag
                raise InputError(f"{spec}: cannot read message {i} of {topic} (a truncated or corrupt bag): "
                                 f"{' '.join(str(e).split())}") from None
            try:
                msg = reader.deserialize(raw, c.msgtype)
                p, st = _pose_of(msg, c.msgtype), msg.header.stamp
                q = p.orientation
                rows.append((st.sec + st.nanosec * 1e-9, p.position.x, p.position.y,
                             yaw_degrees(q.x, q.y, q.z, q.w)))
            except Exception as e:
                raise InputError(f"{spec}: message {i} of {topic} ({c.msgtype}): {' '.join(str(e).split())}") \
                    from None
            i += 1
    finally:
        reader.close()
    if not rows:
        raise BagError(f"{spec}: the pose topic {topic} has no messages", spec, topic, topics)
    a = np.array(sorted(rows, key=lambda r: r[0]), dtype=np.float64)
    if not np.isfinite(a).all():
        bad = int(np.flatnonzero(~np.isfinite(a).all(axis=1))[0])
        raise InputError(f"{spec}: the pose at {a[bad, 0]} s of {topic} is not finite")
    return PoseTrack(a[:, 0], a[:, 1], a[:, 2], a[:, 3])


def interpolate_poses(track: PoseTrack, times) -> tuple:
    """(x, y, heading) float64 arrays at ``times`` (seconds, as the stamps):
    linear in x and y, the heading along the shorter arc between the two
    poses around each time (``np.unwrap``), wrapped to [-180, 180); NaN for a
    time outside [first stamp, last stamp] (no pose there)."""
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    s = track.stamps
    x, y = np.interp(t, s, track.x), np.interp(t, s, track.y)
    h = wrap_degrees(np.degrees(np.interp(t, s, np.unwrap(np.radians(track.heading)))))
    out = ~((t >= s[0]) & (t <= s[-1]))
    for v in (x, y, h):
        v[out] = np.nan
    return x, y, h
