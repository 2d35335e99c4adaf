"""The names the README's Python examples take as given; test_typing.py
appends every README code block that uses dpsym and type-checks the whole."""

import numpy as np
from numpy.typing import NDArray

panoramas: list[NDArray[np.uint8]] = []          # uint8 360-degree panoramas
frame: NDArray[np.uint8] = np.zeros((480, 640), np.uint8)  # a raw catadioptric frame
