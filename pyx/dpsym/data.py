"""The data the package ships (``dpsym/data/``).

    >>> import cv2
    >>> from dpsym.data import sample_path
    >>> raw = cv2.imread(sample_path())      # a real catadioptric frame
    >>> raw.shape
    (480, 640, 3)

``sample_path()`` is the path of the embedded catadioptric sample image
(OpenCV's ccalib sample, Apache-2.0, see ``data/NOTICE``): the input of
``dpsym demo``'s real-still scenarios and of the front-end examples.
"""

from __future__ import annotations

from importlib import resources

__all__ = ["sample_path"]


def sample_path() -> str:
    """Path of the embedded catadioptric sample image (OpenCV's ccalib sample, Apache-2.0, see data/NOTICE)."""
    return str(resources.files("dpsym") / "data" / "catadioptric_sample.jpg")
