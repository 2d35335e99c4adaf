"""ROS bags: the images of one topic of a bag as frames, and a ROS 2 bag
(MCAP) as a sink of a job's results, both with ``rosbags``
(``pip install dpsym[ros]``).

    from dpsym.bags import interpolate_poses, open_source, read_pose_topic
    with open_source("run.bag", topic="/camera/image_raw") as src:
        for index, stamp, frame in src:   # stamp: the header's, in seconds
            ...
    track = read_pose_topic("run.bag", "/odom")            # stamps, x, y, heading (degrees)
    x, y, heading = interpolate_poses(track, [stamp])      # NaN outside the topic's time span

    from dpsym.bags import BagSink
    with BagSink("out_bag", ["roi", "annotated"]) as bag:   # a new folder: metadata.yaml + out_bag_0.mcap
        bag.roi(0, 12.5, bearing=30.0)                      # frame 0 at 12.5 s: a PoseStamped, yaw -30 deg
        bag.image(0, 12.5, annotated_bgr)

**Sources.** :func:`open_source` opens a bag as a :class:`BagSource` and
anything else with :func:`dpsym.frames.open_frames`. A bag is a ROS 1
``.bag``, a ROS 2 bag folder (sqlite3 or MCAP storage, the folder with its
``metadata.yaml``) or a lone ``.mcap`` file. Its frames are what the other
sources give: BGR uint8 (grey with ``grey``; as the message holds them,
grey or BGR, with ``color=None``), from ``sensor_msgs/msg/Image`` (mono8,
mono16 scaled to 8 bits, bgr8, rgb8, rgba8/bgra8, the Bayer and YUV
encodings, through ``rosbags.image``) or ``sensor_msgs/msg/CompressedImage``
(JPEG, PNG: ``cv2.imdecode``). Each frame's time is its header stamp,
``sec + nanosec * 1e-9``, a :class:`Stamp` (a float that keeps the exact
nanoseconds, so a sink stamps its results with the input's stamp to the
nanosecond). ``start`` / ``end`` keep the messages recorded between those
seconds after the bag's first message (bag time, as ``rosbag play -s`` /
``ros2 bag play --start-offset`` count; ``end`` included).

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
:class:`PoseTrack` in stamp order: x, y of the position and the heading
in dpsym's sense, the ``heading`` of a poses CSV: minus the quaternion's
yaw (:func:`yaw_degrees`, REP 103: counter-clockwise about z), in degrees
in [-180, 180), since a heading turns as the bearing does, clockwise seen
from above (the convention below; the sink's ``-heading`` gives the yaw
back).
:func:`interpolate_poses` gives x, y (linear) and heading (along the
shorter arc) at given times; NaN outside [first stamp, last stamp]. A topic
the bag lacks, one that is not a pose or one without messages is a
:class:`BagError`, a message that cannot be read an
:class:`dpsym.frames.InputError` (poses are read before the work).

**The sink.** :class:`BagSink` writes a new ROS 2 bag folder (MCAP storage,
rosbag2 format version 9, the ROS 2 Humble message types) with the topics
asked for (``TOPICS``), each registered at the start so that a topic
without a message is still in the bag:

- ``roi``: ``/dpsym/roi``, geometry_msgs/msg/PoseStamped in frame
  ``camera``: the ROI's bearing as a direction, position 0 and yaw
  ``-radians(bearing)``;
- ``tracks``: ``/dpsym/tracks``, visualization_msgs/msg/MarkerArray in
  frame ``camera``: a DELETEALL (the tracks of the frame before vanish),
  then one ARROW per track of the frame (namespace ``dpsym/tracks``, ``id``
  the track's, yaw ``-radians(bearing)``, 1 m long; a confirmed track opaque
  green, ``CONFIRMED_RGBA``, a tentative one translucent grey,
  ``TENTATIVE_RGBA``);
- ``annotated``: ``/dpsym/annotated``, sensor_msgs/msg/Image in frame
  ``camera``: a BGR image as bgr8 (a grey one as mono8);
- ``pose``: ``/dpsym/pose``, geometry_msgs/msg/PoseStamped in frame
  ``map``: position (x, y, 0) and yaw ``-radians(heading)``;
- ``place``: ``/dpsym/place``, std_msgs/msg/String: a place's label.

The bearing convention: dpsym's bearing of panorama column u is
``(u + 0.5) * 360 / W - 180`` degrees (:func:`dpsym.column_bearing`,
wrapped as :mod:`dpsym.angles` wraps), and with the front ends' default
``flip`` it grows clockwise seen from above (docs/omnidirectional.md,
"Handedness"); ROS's yaw grows counter-clockwise about z up (REP 103). So
the ``camera`` frame has x along bearing 0, y along bearing -90 and z up,
and yaw is ``-radians(bearing)`` (a panorama input keeps the
handedness it was made with). Headings (``dpsym map locate``'s, which turn in
the bearing's sense) map to yaw the same way. Every message of a frame has
its header stamp and its bag log time equal: the frame's time (a
:class:`Stamp` to the nanosecond; another time rounded to the nanosecond),
else, for a frame without a time (an image folder without a frame rate),
``index / rate`` seconds (``rate``: ``DEFAULT_RATE``, 15 frames/s, unless
given).

Its contract is the one of :class:`dpsym.frames.CsvSink` and
:class:`dpsym.frames.VideoSink` (usable with
:func:`dpsym.frames.close_all`): an existing path (a bag is never
overwritten), a folder that does not exist or rosbags not installed is an
:class:`dpsym.frames.InputError` before anything is written
(:func:`check_bag_out`); a message that cannot be written is a
:class:`dpsym.frames.StreamError` with the frame index; ``close()`` (also
through ``with``, and after a failure) finishes the bag, so that it holds
every message written before and reads back.
"""

from __future__ import annotations

import math
import os
from typing import Callable, Iterator, NamedTuple, Optional, Sequence

import cv2
import numpy as np

from .angles import wrap_degrees
from .frames import FrameSource, InputError, StreamError, close_all, need_folder, open_frames

__all__ = ["BagError", "TopicChoiceError", "BagSource", "IMAGE_TYPES", "POSE_TYPES", "INSTALL_HINT", "is_bag",
           "open_bag", "open_source", "Stamp", "PoseTrack", "yaw_degrees", "read_pose_topic", "interpolate_poses",
           "BagSink", "check_bag_out", "TOPICS", "CAMERA_FRAME", "MAP_FRAME", "DEFAULT_RATE", "CONFIRMED_RGBA",
           "TENTATIVE_RGBA"]

IMAGE = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
IMAGE_TYPES = (IMAGE, COMPRESSED)
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
POSE_TYPES = ("nav_msgs/msg/Odometry", POSE_STAMPED, "geometry_msgs/msg/PoseWithCovarianceStamped")
INSTALL_HINT = "pip install dpsym[ros]"


class Stamp(float):
    """A header stamp: its time in seconds (``sec + nanosec * 1e-9``, a
    float like any frame time) that keeps the exact nanoseconds (``ns``)."""

    __slots__ = ("ns",)
    ns: int

    def __new__(cls, sec: int, nanosec: int) -> "Stamp":
        t = super().__new__(cls, sec + nanosec * 1e-9)
        t.ns = int(sec) * 1_000_000_000 + int(nanosec)
        return t

    def __reduce__(self):
        return Stamp, divmod(self.ns, 1_000_000_000)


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


def _raw_messages(reader, connections: list, name: str, topic: str, fail: Callable[[str, int], Exception],
                  **window) -> Iterator[tuple]:
    """(index, connection, raw bytes) of the messages of ``connections`` in
    log-time order (``window``: start / stop in ns); a message that cannot be
    read (a truncated or corrupt bag) raises ``fail(message, index)``."""
    messages = reader.messages(connections=connections, **window)
    i = 0
    while True:
        try:
            c, _, raw = next(messages)
        except StopIteration:
            return
        except Exception as e:
            raise fail(f"{name}: cannot read message {i} of {topic} (a truncated or corrupt bag): "
                       f"{' '.join(str(e).split())}", i) from None
        yield i, c, raw
        i += 1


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
        for i, c, raw in _raw_messages(self._reader, self._connections, self.name, self.topic, StreamError,
                                       start=self._start, stop=self._stop):
            try:
                msg = self._reader.deserialize(raw, c.msgtype)
                t = Stamp(msg.header.stamp.sec, msg.header.stamp.nanosec)
                frame = _frame(msg, c.msgtype, self.grey, self.color)
            except Exception as e:
                raise StreamError(f"{self.name}: message {i} of {self.topic} ({c.msgtype}): {e}", i) from None
            try:
                frame = self._checked(i, frame)
            except StreamError as e:  # the size changed: FrameSource's words, and the topic's
                raise StreamError(f"{e} (message {i} of {self.topic})", i) from None
            yield i, t, frame
            if self._limit is not None and i + 1 >= self._limit:
                return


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
    ``fps`` is the source's nominal frame rate for what needs one (the
    annotated video's rate, a tracker's time step where two stamps do not
    give it); None: the topic's message rate over the bag (its messages less
    one over the bag's duration). The frames' times are their stamps all the
    same."""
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
        total = sum(c.msgcount for c in conns)
        count = total if start is None and end is None else None
        if fps is None and total > 1 and reader.end_time > reader.start_time:
            fps = (total - 1) / ((reader.end_time - reader.start_time) * 1e-9)  # the topic's rate over the bag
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


# ------------------------------------------------------------------ the sink

POSE = POSE_STAMPED
MARKERS = "visualization_msgs/msg/MarkerArray"
STRING = "std_msgs/msg/String"
TOPICS = {"roi": ("/dpsym/roi", POSE), "tracks": ("/dpsym/tracks", MARKERS), "annotated": ("/dpsym/annotated", IMAGE),
          "pose": ("/dpsym/pose", POSE), "place": ("/dpsym/place", STRING)}
CAMERA_FRAME = "camera"
MAP_FRAME = "map"
DEFAULT_RATE = 15.0
CONFIRMED_RGBA = (0.1, 0.9, 0.2, 1.0)
TENTATIVE_RGBA = (0.6, 0.6, 0.6, 0.4)
TRACKS_NS = "dpsym/tracks"
ARROW_SCALE = (1.0, 0.04, 0.08)  # length, shaft and head diameter (m)


def _writer_modules(what: str):
    try:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError as e:
        raise InputError(f"{what}: writing a ROS bag needs the rosbags packages ({INSTALL_HINT}): {e}") from None
    return Writer, StoragePlugin, get_typestore(Stores.ROS2_HUMBLE)


def check_bag_out(path: str, what: str = "the bag") -> None:
    """:class:`dpsym.frames.InputError` unless a new bag can be written at
    ``path``: rosbags installed, its folder existing, the path not (``what``
    names it in the message)."""
    path = os.fspath(path)
    need_folder(path, what)
    if os.path.lexists(path):
        raise InputError(f"{what} {path}: exists already (a bag is written to a new path, never over one)")
    _writer_modules(f"{what} {path}")


class BagSink:
    """A new ROS 2 bag (MCAP) of the streams ``streams`` (keys of
    ``TOPICS``), written message by message and finished by ``close()``
    (see the module's contract). ``rate`` stamps a frame without a time
    (``index / rate`` seconds); ``frame_id`` is the camera's frame."""

    def __init__(self, path: str, streams: Sequence[str], *, rate: float = DEFAULT_RATE,
                 frame_id: str = CAMERA_FRAME):
        self.path = os.fspath(path)
        unknown = [x for x in streams if x not in TOPICS]
        if unknown:
            raise ValueError(f"unknown bag stream(s) {', '.join(unknown)}; one of {', '.join(TOPICS)}")
        if not (rate > 0 and math.isfinite(rate)):
            raise ValueError(f"the bag's frame rate must be > 0, got {rate}")
        check_bag_out(self.path)
        Writer, StoragePlugin, self._store = _writer_modules(self.path)
        self.rate, self.frame_id = float(rate), frame_id
        self.messages, self.frames = 0, 0  # frames: one past the last frame index written
        self._failed = False
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        try:
            self._writer.open()
            self._connections = {k: self._writer.add_connection(TOPICS[k][0], TOPICS[k][1], typestore=self._store)
                                 for k in dict.fromkeys(streams)}
        except Exception as e:
            self._writer = None
            raise InputError(f"{self.path}: cannot create the bag: {e}") from None
        t = self._store.types
        self._Header, self._Time, self._Pose = t["std_msgs/msg/Header"], t["builtin_interfaces/msg/Time"], \
            t["geometry_msgs/msg/Pose"]
        self._Point, self._Quaternion = t["geometry_msgs/msg/Point"], t["geometry_msgs/msg/Quaternion"]

    # -- stamps and messages

    def stamp(self, index: int, time: Optional[float]) -> int:
        """The nanoseconds a frame's messages are stamped and logged with."""
        if isinstance(time, Stamp):
            return time.ns
        return int(round((time if time is not None else index / self.rate) * 1e9))

    def _header(self, ns: int, frame_id: str):
        sec, nanosec = divmod(ns, 1_000_000_000)
        return self._Header(stamp=self._Time(sec=sec, nanosec=nanosec), frame_id=frame_id)

    def _pose(self, x: float, y: float, degrees: float):
        """A pose at (x, y, 0) turned by -degrees about z (dpsym's clockwise to ROS's yaw)."""
        half = -math.radians(degrees) / 2
        return self._Pose(position=self._Point(x=float(x), y=float(y), z=0.0),
                          orientation=self._Quaternion(x=0.0, y=0.0, z=math.sin(half), w=math.cos(half)))

    def _write(self, stream: str, index: int, ns: int, msg) -> None:
        if self._writer is None or self._failed:
            raise StreamError(f"{self.path}: the bag was {'stopped' if self._failed else 'closed'} before "
                              f"frame {index}", index)
        c = self._connections.get(stream)
        if c is None:
            raise ValueError(f"{self.path}: the bag was opened without the {stream} stream")
        try:
            self._writer.write(c, ns, self._store.serialize_cdr(msg, c.msgtype))
        except Exception as e:  # a full disk or a file size limit: the bag is finished with what it holds
            self._failed = True
            raise StreamError(f"{self.path}: cannot write {c.topic} of frame {index}: {e}", index) from None
        self.messages += 1
        self.frames = max(self.frames, index + 1)

    def roi(self, index: int, time: Optional[float], bearing: float) -> None:
        """The ROI's bearing (degrees) as a direction in the camera frame."""
        ns = self.stamp(index, time)
        self._write("roi", index, ns, self._store.types[POSE](header=self._header(ns, self.frame_id),
                                                             pose=self._pose(0.0, 0.0, bearing)))

    def tracks(self, index: int, time: Optional[float], tracks: Sequence[tuple]) -> None:
        """The tracks of a frame, (id, bearing in degrees, confirmed) each."""
        ns = self.stamp(index, time)
        t = self._store.types
        Marker, Color = t["visualization_msgs/msg/Marker"], t["std_msgs/msg/ColorRGBA"]

        def marker(action: int, ns_: str = "", id_: int = 0, bearing: float = 0.0, rgba=(0.0, 0.0, 0.0, 0.0)):
            return Marker(header=self._header(ns, self.frame_id), ns=ns_, id=int(id_), type=Marker.ARROW,
                          action=action, pose=self._pose(0.0, 0.0, bearing),
                          scale=t["geometry_msgs/msg/Vector3"](*ARROW_SCALE), color=Color(*rgba),
                          lifetime=t["builtin_interfaces/msg/Duration"](sec=0, nanosec=0), frame_locked=False,
                          points=[], colors=[], texture_resource="",
                          texture=t[COMPRESSED](header=self._header(0, ""), format="", data=np.zeros(0, np.uint8)),
                          uv_coordinates=[], text="", mesh_resource="",
                          mesh_file=t["visualization_msgs/msg/MeshFile"](filename="", data=np.zeros(0, np.uint8)),
                          mesh_use_embedded_materials=False)

        markers = [marker(Marker.DELETEALL)] + [
            marker(Marker.ADD, TRACKS_NS, i, b, CONFIRMED_RGBA if confirmed else TENTATIVE_RGBA)
            for i, b, confirmed in tracks]
        self._write("tracks", index, ns, t[MARKERS](markers=markers))

    def image(self, index: int, time: Optional[float], img: np.ndarray) -> None:
        """A BGR (bgr8) or grey (mono8) uint8 image."""
        ns = self.stamp(index, time)
        if img.dtype != np.uint8 or img.ndim not in (2, 3) or (img.ndim == 3 and img.shape[2] != 3):
            raise ValueError(f"{self.path}: an image to write is BGR or grey uint8, got {img.dtype} {img.shape}")
        a = np.ascontiguousarray(img)
        msg = self._store.types[IMAGE](header=self._header(ns, self.frame_id), height=a.shape[0], width=a.shape[1],
                                       encoding="bgr8" if a.ndim == 3 else "mono8", is_bigendian=0,
                                       step=a.strides[0], data=a.reshape(-1))
        self._write("annotated", index, ns, msg)

    def pose(self, index: int, time: Optional[float], x: float, y: float, heading: float) -> None:
        """A pose in the map frame: (x, y) and the heading (degrees, dpsym's sense)."""
        ns = self.stamp(index, time)
        self._write("pose", index, ns, self._store.types[POSE](header=self._header(ns, MAP_FRAME),
                                                              pose=self._pose(x, y, heading)))

    def place(self, index: int, time: Optional[float], label: str) -> None:
        """A place's label (std_msgs/msg/String: no header; logged at the frame's stamp)."""
        self._write("place", index, self.stamp(index, time), self._store.types[STRING](data=str(label)))

    # -- the end

    def close(self) -> None:
        """Finish the bag (its MCAP index and metadata.yaml); :class:`StreamError`
        when it cannot be finished."""
        w, self._writer = self._writer, None
        if w is None:
            return
        try:
            w.close()
        except Exception as e:
            try:
                w.abort()
            except Exception:
                pass
            raise StreamError(f"{self.path}: cannot finish the bag after {self.messages} messages: {e}",
                              self.frames) from None

    def __enter__(self) -> "BagSink":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        close_all([self], exc)


# ------------------------------------------------------------------ poses

class PoseTrack(NamedTuple):
    """The poses of a pose topic in stamp order: ``stamps`` (header stamps,
    seconds), ``x``, ``y`` (the position's, in the message's frame) and
    ``heading`` (dpsym's heading, which turns in the bearing's sense:
    ``-yaw`` in degrees, in [-180, 180)), float64 arrays."""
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
        for i, c, raw in _raw_messages(reader, conns, spec, topic, lambda text, _: InputError(text)):
            try:
                msg = reader.deserialize(raw, c.msgtype)
                p, st = _pose_of(msg, c.msgtype), msg.header.stamp
                q = p.orientation
                rows.append((st.sec + st.nanosec * 1e-9, p.position.x, p.position.y,
                             wrap_degrees(-yaw_degrees(q.x, q.y, q.z, q.w))))  # dpsym's heading: -yaw
            except Exception as e:
                raise InputError(f"{spec}: message {i} of {topic} ({c.msgtype}): {' '.join(str(e).split())}") \
                    from None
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
