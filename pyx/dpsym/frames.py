"""Frame sources and sinks of the command line: one image, an image folder, a
video file or a camera, read as numpy arrays with cv2; videos and CSV files
written so that what was done before a failure is kept.

    from dpsym.frames import open_frames
    with open_frames("walk.mp4") as src:
        for index, time, frame in src:   # frame: HxWx3 uint8 BGR (grey with grey=True)
            ...

Every file is written whole or not at all: :func:`atomic_path` gives a
temporary name beside the file (the same folder, the same extension) that
is renamed over it once written, so a write that fails (a full disk, a file
size limit) keeps the old file; :func:`write_text` and :func:`write_image` write a text file and an image that
way. :class:`CsvSink` and :class:`VideoSink` write to such a name and rename
it into place at ``close()``, also after an error: what was written before
it replaces the old file (a video that got no frame leaves it alone).

    from dpsym.frames import atomic_path, write_image, write_text
    write_text("summary.md", text)
    write_image("plot.png", image)               # cv2.imwrite, whole or not at all
    with atomic_path("poses.csv") as tmp:         # any other writer: at tmp, renamed into place
        numpy.savetxt(tmp, poses, delimiter=",")

Errors: :class:`InputError` for an input that cannot be opened at all (a bad
path, an unreadable first frame: the caller's mistake), :class:`StreamError`
for a stream that fails after it started (a truncated or corrupt video, a
frame of another size, a camera that stops delivering, a disk that fills up
under a video), with the frame index.
"""

from __future__ import annotations

import csv
import os
from typing import Iterable, Iterator, Optional, Sequence

try:
    import resource
except ImportError:  # not on Windows: no file size limit to check
    resource = None  # type: ignore[assignment]

import cv2
import numpy as np

from ._files import atomic_path, put_in_place as _put_in_place, remove_quietly as _remove, \
    temporary_beside as _temporary_beside, write_bytes, write_image, write_text

__all__ = ["InputError", "StreamError", "FrameSource", "open_frames", "VideoSink", "CsvSink", "close_all",
           "atomic_path", "write_text", "write_bytes", "write_image", "IMAGE_EXTENSIONS", "VIDEO_EXTENSIONS"]

IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm", ".webp")
VIDEO_EXTENSIONS = (".mp4", ".avi", ".mov", ".mkv", ".m4v", ".webm", ".mpg", ".mpeg", ".wmv")


class InputError(ValueError):
    """The input cannot be used at all (bad path, nothing decodable)."""


class StreamError(RuntimeError):
    """The stream failed after it started; ``frame`` is the index that failed."""

    def __init__(self, message: str, frame: int):
        super().__init__(message)
        self.frame = frame

    def __reduce__(self):  # pickles (a worker's error, dpsym.jobs) with its frame
        return (type(self), (str(self), self.frame), self.__dict__)


class FrameSource:
    """Frames with their index and time (seconds, or None when unknown).

    ``kind`` is "image", "folder", "video" or "camera"; ``count`` the number
    of frames when known (the container's declared count for a video);
    ``fps`` the frame rate when known. Every frame has the size and channel
    count of the first; another size raises :class:`StreamError`.
    """

    def __init__(self, kind: str, name: str, *, paths: Sequence[str] = (), capture=None,
                 fps: Optional[float] = None, count: Optional[int] = None, grey: bool = False,
                 color: Optional[bool] = True, limit: Optional[int] = None):
        self.kind, self.name, self.grey, self.color = kind, name, grey, color
        self._paths, self._cap = list(paths), capture
        self.fps = fps if fps and fps > 0 else None
        self.count = count if count and count > 0 else None
        if limit is not None:
            self.count = min(self.count, limit) if self.count is not None else limit
        self._limit = limit
        self.shape: Optional[tuple] = None

    def __enter__(self) -> "FrameSource":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self._cap is not None:
            self._cap.release()
            self._cap = None

    def __len__(self) -> int:
        if self.count is None:
            raise TypeError(f"{self.name}: the number of frames is not known")
        return self.count

    def _time(self, index: int) -> Optional[float]:
        return index / self.fps if self.fps else None

    def _checked(self, index: int, frame: np.ndarray) -> np.ndarray:
        if self.grey and frame.ndim == 3:
            frame = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
        if self.shape is None:
            self.shape = frame.shape
        elif frame.shape != self.shape:
            raise StreamError(f"{self.name}: frame {index} is {_size(frame.shape)}, the frames before it "
                              f"{_size(self.shape)}", index)
        return frame

    def __iter__(self) -> Iterator[tuple]:
        if self._cap is None and not self._paths:
            raise RuntimeError(f"{self.name}: the source is closed")
        if self._paths:
            for i, p in enumerate(self._paths[: self._limit]):
                img = cv2.imread(p, cv2.IMREAD_GRAYSCALE if self.grey else cv2.IMREAD_COLOR if self.color
                                 else cv2.IMREAD_UNCHANGED)
                if img is not None and img.ndim == 3 and img.shape[2] == 4:
                    img = cv2.cvtColor(img, cv2.COLOR_BGRA2BGR)  # no alpha in DPS
                if img is None:
                    raise StreamError(f"{p}: cannot decode frame {i} of the folder {self.name}", i)
                yield i, self._time(i), self._checked(i, img)
            return
        i = 0
        while self._limit is None or i < self._limit:
            ok, frame = self._cap.read()
            if not ok or frame is None:
                if self.kind == "camera":  # a camera has no end: a failed or timed-out read is a fault
                    if i == 0:
                        raise StreamError(f"camera {self.name}: delivered no frame", 0)
                    raise StreamError(f"camera {self.name}: stopped delivering at frame {i} (the read failed "
                                      f"or timed out)", i)
                if self.count is not None and i < self.count:
                    raise StreamError(f"{self.name}: stopped at frame {i} of {self.count} "
                                      f"(truncated or corrupt video)", i)
                return
            yield i, self._time(i), self._checked(i, frame)
            i += 1


def _mb(n: int) -> str:
    return f"{n / 1e6:.2f} MB"


def _size(shape) -> str:
    return f"{shape[1]}x{shape[0]}" + (f"x{shape[2]}" if len(shape) > 2 else "")


def open_frames(spec: str, *, grey: bool = False, color: Optional[bool] = True, fps: Optional[float] = None,
                limit: Optional[int] = None) -> FrameSource:
    """A :class:`FrameSource` for ``spec``: an image file, a folder of images
    (sorted by name), a video file, or a camera index (digits only).
    Frames are BGR; grey with ``grey``; image files as they are (grey or
    colour) with ``color=None``.
    ``fps`` overrides the video's frame rate (images and folders have none);
    ``limit`` stops after that many frames."""
    spec = os.fspath(spec)
    if "\0" in spec:
        raise InputError("the input path contains a NUL byte")
    if limit is not None and limit < 1:
        raise InputError(f"the frame limit must be at least 1, got {limit}")
    if spec.isdigit() and not os.path.exists(spec):
        cap = cv2.VideoCapture(int(spec))
        if not cap.isOpened():
            raise InputError(f"cannot open camera {spec}")
        if hasattr(cv2, "CAP_PROP_READ_TIMEOUT_MSEC"):  # a camera that hangs fails its read instead
            cap.set(cv2.CAP_PROP_READ_TIMEOUT_MSEC, 10000)
        return FrameSource("camera", spec, capture=cap, fps=fps or cap.get(cv2.CAP_PROP_FPS), grey=grey, color=color,
                           limit=limit)
    if os.path.isdir(spec):
        paths = sorted(os.path.join(spec, f) for f in os.listdir(spec)
                       if f.lower().endswith(IMAGE_EXTENSIONS) and os.path.isfile(os.path.join(spec, f)))
        if not paths:
            raise InputError(f"{spec}: a folder with no images ({', '.join(IMAGE_EXTENSIONS)})")
        return FrameSource("folder", spec, paths=paths, fps=fps, count=len(paths), grey=grey, color=color, limit=limit)
    if not os.path.exists(spec):
        raise InputError(f"{spec}: no such file or folder")
    if not os.path.isfile(spec) or not os.access(spec, os.R_OK):
        raise InputError(f"{spec}: not a readable file")
    if spec.lower().endswith(IMAGE_EXTENSIONS):
        if cv2.haveImageReader(spec):
            return FrameSource("image", spec, paths=[spec], fps=fps, count=1, grey=grey, color=color, limit=limit)
        raise InputError(f"{spec}: not an image OpenCV can decode")
    cap = cv2.VideoCapture(spec)
    if not cap.isOpened():
        raise InputError(f"{spec}: not a video or image OpenCV can decode")
    count = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    return FrameSource("video", spec, capture=cap, fps=fps or cap.get(cv2.CAP_PROP_FPS), count=count,
                       grey=grey, color=color, limit=limit)


# The room a video needs to take one more frame and still be finalised (its
# index is written at release): the bytes FFmpeg's muxer holds before writing
# them (it writes in 256 KiB blocks: up to 260 KB were pending at release in
# every case measured), the frame itself and one more in the encoder (each at
# most its raw size; compressed they took 1-25 % of it), the index (16-20
# bytes a frame in .mp4 and .avi; 64 counted), and a reserve for the CSV
# written beside it and the file system's own blocks.
VIDEO_BUFFER_BYTES = 256 << 10
VIDEO_RESERVE_BYTES = 256 << 10
VIDEO_INDEX_BYTES = 64


class VideoSink:
    """A video written frame by frame; opened at the first frame (its size),
    finalised by ``close()`` (also on errors, through ``with``): a run that
    fails half-way leaves a playable video of the frames before.

    OpenCV's writer reports no write error, so the sink checks for itself.
    Before each frame, the free space of the folder's file system
    (``os.statvfs``, the space an unprivileged user may take) and the room
    left under the process's file size limit (``RLIMIT_FSIZE``): when either
    is below :meth:`margin`, the frame is not written, the video is finalised
    with the frames before it and :class:`StreamError` names the frame.
    ``close()`` then reads the file back (its frame count, and the last frame
    decoded) and raises :class:`StreamError` when it does not hold every
    frame written: a quota, a network file system or another writer that
    took the space can still cut it short. ``reserve`` is the bytes kept free
    beyond what the video itself needs; ``fourcc`` the codec (default
    'MJPG' for ``.avi``, else 'mp4v')."""

    def __init__(self, path: str, fps: Optional[float] = None, *, reserve: int = VIDEO_RESERVE_BYTES,
                 fourcc: Optional[str] = None):
        self.path, self.fps = os.fspath(path), fps or 15.0
        self.fourcc = fourcc  # None: 'MJPG' for .avi, else 'mp4v'
        self.reserve = int(reserve)
        self._writer: Optional[cv2.VideoWriter] = None
        self._stopped = False
        self.frames = 0
        _check_writable(self.path)
        self._target, self._tmp = _temporary_beside(self.path)  # written at _tmp, renamed into place at close
        self.folder = os.path.dirname(os.path.realpath(self.path))  # the file system it lands on

    def margin(self, frame: np.ndarray) -> int:
        """Bytes that must be free before ``frame`` is written."""
        return VIDEO_BUFFER_BYTES + 2 * frame.nbytes + VIDEO_INDEX_BYTES * (self.frames + 1) + self.reserve

    def room(self) -> tuple:
        """(bytes, limit): the room of the tighter of the free space of the
        folder's file system (limit None) and what is left under the
        process's file size limit (limit: RLIMIT_FSIZE); (None, None) when
        neither is known."""
        best: tuple = (None, None)
        if hasattr(os, "statvfs"):
            try:
                st = os.statvfs(self.folder)
                best = (st.f_bavail * st.f_frsize, None)
            except OSError:
                pass
        if resource is not None:
            soft = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
            if soft != resource.RLIM_INFINITY:
                try:
                    size = os.stat(self._tmp).st_size if self._writer is not None else 0
                except OSError:
                    size = 0
                left = max(soft - size, 0)
                if best[0] is None or left < best[0]:
                    best = (left, soft)
        return best

    def write(self, frame: np.ndarray) -> None:
        if self._stopped:
            raise StreamError(f"{self.path}: the video was closed at frame {self.frames}", self.frames)
        room, limit = self.room()
        need = self.margin(frame)
        if room is not None and room < need:
            self._stop(room, limit, need)
        if self._writer is None:
            ext = os.path.splitext(self.path)[1].lower()
            fourcc = cv2.VideoWriter.fourcc(*(self.fourcc or ("MJPG" if ext == ".avi" else "mp4v")))
            h, w = frame.shape[:2]
            self._writer = cv2.VideoWriter(self._tmp, fourcc, self.fps, (w, h), frame.ndim == 3)
            if not self._writer.isOpened():
                self._writer = None
                if self._tmp != self._target:  # never the target itself (a device: /dev/full)
                    _remove(self._tmp)
                raise StreamError(f"{self.path}: cannot open a video writer at frame {self.frames} (use .mp4 "
                                  f"or .avi in a writable folder)", self.frames)
        self._writer.write(np.ascontiguousarray(frame))
        self.frames += 1

    def _stop(self, room: int, limit: Optional[int], need: int) -> None:
        n = self.frames
        if limit is None:
            why = f"disk nearly full at frame {n}: {_mb(room)} free on {self.folder}"
        else:
            why = (f"file size limit nearly reached at frame {n}: {_mb(room)} left under the limit of "
                   f"{_mb(limit)} (RLIMIT_FSIZE, ulimit -f)")
        why += f", {_mb(need)} needed to write it and finalise the video"
        self._stopped = True
        problem = self._finish()
        if problem is not None:
            raise StreamError(f"{self.path}: {why}; {problem[0]}", n)
        kept = f"the video keeps frames 0..{n - 1}" if n else "no video was written"
        raise StreamError(f"{self.path}: {why}; {kept}", n)

    def _finish(self) -> Optional[tuple]:
        """Release the writer, read the file back and rename it into place
        (also when it holds fewer frames: those it holds are kept): None
        when it holds every frame written, else (what went wrong, frames readable)."""
        if self._writer is None:
            return None
        self._writer.release()
        self._writer = None
        try:
            problem = self._read_back(self._tmp)
        finally:
            why = _put_in_place(self._tmp, self._target)
        if why is not None:
            return (f"cannot rename the video into place: {why}", 0)
        return problem

    def _read_back(self, path: str) -> Optional[tuple]:
        n = self.frames
        cap = cv2.VideoCapture(path)
        try:  # the fast check: the container's count, then the last frame decoded
            if cap.isOpened() and int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) == n \
                    and (n == 1 or cap.set(cv2.CAP_PROP_POS_FRAMES, n - 1)):
                ok, last = cap.read()
                if ok and last is not None:
                    return None
            cap.release()  # a fault (or a seek OpenCV got wrong): count what decodes from the start
            cap = cv2.VideoCapture(path)
            readable = 0
            while cap.isOpened() and readable < n:
                ok, f = cap.read()
                if not ok or f is None:
                    break
                readable += 1
        finally:
            cap.release()
        if readable == n:
            return None
        got = f"only frames 0..{readable - 1}" if readable else "no frame"
        return (f"{got} of the {n} written can be read back (the disk may be full, or a file size limit or "
                f"quota was hit)", readable)

    def close(self) -> None:
        """Finalise the video; :class:`StreamError` when the file does not
        hold every frame written (``frame``: the first one missing)."""
        self._stopped = True
        problem = self._finish()
        if problem is not None:
            raise StreamError(f"{self.path}: {problem[0]}", problem[1])

    def __enter__(self) -> "VideoSink":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        _close_during(self, exc)


class CsvSink:
    """A CSV file written row by row and flushed after each, so that a run
    that fails keeps every row before the failure. The rows go to a
    temporary file beside ``path`` (:func:`atomic_path`), renamed over it at
    ``close()``, also after an error: an old file is replaced only once the
    new one holds what the run got to. ``path`` "-" is stdout (streamed)."""

    def __init__(self, path: str, columns: Sequence[str]):
        import sys
        self.path, self.columns = os.fspath(path), list(columns)
        self._target = self._tmp = self.path  # stdout: nothing to rename
        if self.path == "-":
            self._file, self._own = sys.stdout, False
        else:
            _check_writable(self.path)
            try:
                self._target, self._tmp = _temporary_beside(self.path)
                self._file, self._own = open(self._tmp, "w", newline="", encoding="utf-8"), True
            except OSError as e:
                raise InputError(f"{self.path}: cannot write: {e.strerror or e}") from None
        self._writer = csv.DictWriter(self._file, self.columns, extrasaction="ignore", lineterminator="\n")
        self._writer.writeheader()
        self.rows, self._failed = 0, False

    def write(self, row: dict) -> None:
        try:  # a full disk shows at the flush: the rows before it are in the file
            self._writer.writerow({k: _cell(v) for k, v in row.items()})
            self._file.flush()
        except OSError as e:
            self._failed = True
            frame = row.get("frame", self.rows)
            raise StreamError(f"{self.path}: cannot write the row of frame {frame}: "
                              f"{e.strerror or e}", int(frame) if isinstance(frame, int) else self.rows) from None
        self.rows += 1

    def close(self) -> None:
        if self._own and not self._file.closed:
            problem = None
            try:
                self._file.close()
            except OSError as e:  # the rest of a failed row: that failure was reported
                if not self._failed:
                    problem = f"cannot finish the file after {self.rows} rows: {e.strerror or e}"
            why = _put_in_place(self._tmp, self._target)
            if why is not None and problem is None:
                problem = f"cannot rename the file into place after {self.rows} rows: {why}"
            if problem is not None:
                raise StreamError(f"{self.path}: {problem}", self.rows) from None

    def __enter__(self) -> "CsvSink":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        _close_during(self, exc)


def close_all(sinks: Iterable, error: Optional[BaseException] = None) -> None:
    """Close every sink (None is skipped), each even when one before it
    fails. With ``error``, the exception that ended the run, a sink's own
    failure does not replace it: it is added to it as a note
    (``__notes__``); without, the first failure is raised once all are
    closed."""
    first: Optional[BaseException] = None
    for sink in sinks:
        if sink is None:
            continue
        try:
            _close_during(sink, error)
        except Exception as e:
            first = first or e
    if first is not None:
        raise first


def _close_during(sink, error: Optional[BaseException]) -> None:
    if error is None:
        sink.close()
        return
    try:
        sink.close()
    except Exception as e:  # the first error stays the one raised, with this one as a note
        if hasattr(error, "add_note"):
            error.add_note(str(e))
        else:  # Python < 3.11: what add_note does
            error.__notes__ = getattr(error, "__notes__", []) + [str(e)]


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def need_file(path: str, what: str) -> None:
    """InputError unless ``path`` is an existing file; ``what`` names it in the message."""
    if "\0" in path:
        raise InputError(f"{what}: the path contains a NUL byte")
    if not os.path.isfile(path):
        raise InputError(f"{what} {path}: no such file")


def need_folder(path: str, what: str) -> None:
    """InputError unless the folder ``path`` is to be written in exists."""
    if "\0" in path:
        raise InputError(f"{what}: the path contains a NUL byte")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise InputError(f"{what} {path}: the folder {folder} does not exist")


def _check_writable(path: str) -> None:
    """Fail before any work when an output cannot be written where asked."""
    if "\0" in path:
        raise InputError("an output path contains a NUL byte")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise InputError(f"{path}: the folder {folder} does not exist")
    if os.path.isdir(path):
        raise InputError(f"{path}: is a folder, not a file name")
