"""Every file dpsym's Python side writes is written whole or not at all.

The one owner of that rule (re-exported by :mod:`dpsym.frames`; the C++
library's is ``detail::atomicWrite`` in ``detail/storage.hpp``): a file is
written at a temporary name beside it (the same folder, so the same file
system, and the same extension, which cv2's writers choose the format by),
flushed to the disk and renamed over it. A write that fails (a full disk, a
file size limit, an exception of the writer) removes the temporary file and
leaves the old file as it was.

    from dpsym.frames import atomic_path, write_image, write_text
    write_text("summary.md", text)
    write_image("plot.png", image)               # the encoded image, whole or not at all
    with atomic_path("poses.csv") as tmp:         # any other writer: at tmp, renamed into place
        numpy.savetxt(tmp, poses, delimiter=",")

A symbolic link is followed (its target is replaced, the link kept); an
existing file's permission bits are kept; a device or a pipe (``/dev/stdout``)
is written directly, as there is nothing to rename over. The temporary name
is ``.<name>.<pid>.<n>.tmp<ext>``: a process that is killed mid-write leaves
it (and the old file) behind.
"""

from __future__ import annotations

import contextlib
import errno
import itertools
import os
from typing import Iterator, Optional, Sequence, Tuple

import numpy as np

__all__ = ["atomic_path", "write_text", "write_bytes", "write_image"]

_counter = itertools.count()


def temporary_beside(path: str) -> Tuple[str, str]:
    """(target, temporary): where ``path`` lands (a symbolic link's target:
    the link is kept) and a fresh name beside it, ``.<name>.<pid>.<n>.tmp<ext>``.
    A device or a pipe has no temporary: both are the path itself. An
    existing file that is not writable (read-only) is a PermissionError: the
    rename would replace it without asking its permission."""
    target = os.path.realpath(path) if os.path.islink(path) else path
    if os.path.exists(target) and not os.path.isfile(target) and not os.path.isdir(target):
        return target, target
    if os.path.isfile(target) and not os.access(target, os.W_OK):  # read-only: not replaced behind its back
        raise PermissionError(errno.EACCES, "Permission denied", path)
    folder, base = os.path.split(target)
    ext = os.path.splitext(base)[1]
    return target, os.path.join(folder, f".{base}.{os.getpid()}.{next(_counter)}.tmp{ext}")


def remove_quietly(path: str) -> None:
    """Remove the temporary file ``path``: a regular file only (never a
    device such as /dev/full, or a link)."""
    try:
        if os.path.isfile(path) and not os.path.islink(path):
            os.remove(path)
    except OSError:
        pass


def put_in_place(tmp: str, target: str) -> Optional[str]:
    """Flush ``tmp`` to the disk and rename it over ``target`` (keeping an
    existing file's permission bits): None, else why it failed (``tmp`` is
    then removed and ``target`` left as it was)."""
    if tmp == target:
        return None
    try:
        try:
            os.chmod(tmp, os.stat(target).st_mode & 0o7777)
        except FileNotFoundError:
            pass
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        except OSError as e:
            if e.errno not in (errno.EINVAL, errno.EROFS):  # cannot be synced: nothing to wait for
                raise
        finally:
            os.close(fd)
        os.replace(tmp, target)
    except OSError as e:
        remove_quietly(tmp)
        return e.strerror or str(e)
    return None


@contextlib.contextmanager
def atomic_path(path) -> Iterator[str]:
    """A temporary path beside ``path`` to write the file at: renamed over
    ``path`` when the block ends, removed when it raises, so a failed write
    keeps the old file. An OSError of the block is raised again naming
    ``path`` (not the temporary name); OSError naming ``path`` when the
    rename fails or the block wrote no file."""
    path = os.fspath(path)
    target, tmp = temporary_beside(path)
    try:
        yield tmp
    except OSError as e:
        if tmp == target:
            raise OSError(f"{path}: cannot write: {e.strerror or e}") from None
        remove_quietly(tmp)
        raise OSError(f"{path}: cannot write: {e.strerror or e} (any file there is left as it was)") from None
    except BaseException:
        if tmp != target:
            remove_quietly(tmp)
        raise
    if tmp != target and not os.path.exists(tmp):
        raise OSError(f"{path}: cannot write: the writer wrote no file (any file there is left as it was)")
    why = put_in_place(tmp, target)
    if why is not None:
        raise OSError(f"{path}: cannot write: {why} (any file there is left as it was)")


def write_bytes(path, data: bytes) -> None:
    """Write ``data`` to ``path`` whole or not at all (:func:`atomic_path`)."""
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)


def write_text(path, text: str) -> None:
    """Write the text file ``path`` (UTF-8) whole or not at all (:func:`atomic_path`)."""
    write_bytes(path, text.encode("utf-8"))


def write_image(path, image: np.ndarray, params: Sequence[int] = ()) -> None:
    """Write an image encoded by ``cv2.imencode`` (the format by the
    extension of ``path``) whole or not at all (:func:`atomic_path`);
    OSError naming ``path`` when OpenCV cannot encode it."""
    import cv2
    path = os.fspath(path)
    ext = os.path.splitext(path)[1]
    try:
        ok, buf = cv2.imencode(ext or ".png", image, list(params))
    except cv2.error as e:
        raise OSError(f"{path}: cannot write: OpenCV cannot encode the image as {ext or 'PNG'}: "
                      f"{str(e).strip().splitlines()[-1]}") from None
    if not ok:
        raise OSError(f"{path}: cannot write: OpenCV cannot encode the image as {ext or 'PNG'}")
    write_bytes(path, buf.tobytes())
