"""Sequence matching along a route: a frame's place from the frames before
it, not from its own scores alone (docs/localisation.md, "Sequence
matching").

    >>> import numpy as np
    >>> from dpsym.sequence import SequenceMatcher
    >>> match = SequenceMatcher(5, method="seqslam", length=3)
    >>> route = [np.eye(5)[i] for i in (0, 1, 2)]        # frame t scores place t best
    >>> [int(np.argmax(match.push(s))) for s in route]
    [0, 1, 2]

The contract: the map's places are in route order (place i + 1 recorded
after place i, as ``map build`` adds the frames of one recording), and a
query is a sequence of frames along the same route, in either direction's
speed range given. :meth:`SequenceMatcher.push` takes one frame's score of
every place (:meth:`dpsym.PlaceMap.scores`: larger is better) and returns
every place's sequence value (larger is better) for the newest frame; its
arg-max is the frame's place, and the place's shift in the same frame's
scores its heading. Each frame's scores are first normalised over the
places to zero mean and unit standard deviation (a frame whose scores are
all equal gives zeros), so that frames of different contrast weigh alike.

- ``seqslam`` (Milford and Wyeth 2012, SeqSLAM, with the per-frame
  normalisation above in place of its local contrast enhancement): the
  value of place p is the best, over ``speeds`` speeds v evenly spaced in
  [``min_speed``, ``max_speed``] places per frame, of the mean normalised
  score along the straight line through the last ``length`` frames that
  ends at p: frame t - k at place ``p - floor(v k + 0.5)``, k = 0 .. n - 1
  (n: ``length``, or the frames so far when fewer); a point that falls
  outside the map counts as 0, a frame's mean normalised score (so that a
  line cut short by the map's ends is not favoured by its fewer points).
- ``viterbi``: the most likely path of a hidden Markov model over the
  places (max-product, online): each frame the robot advances by ``-back``
  to ``max_jump`` places with equal probability, or jumps anywhere with
  probability ``teleport`` (so that a lost or kidnapped robot recovers);
  the log-likelihood of a place is its normalised score / ``temperature``.
  The value of p is the log-probability of the best path ending at p, less
  the best of all (0 at the arg-max).

``reset()`` forgets the frames (a new route). Bad arguments raise
``ValueError`` naming the parameter.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

__all__ = ["SequenceMatcher", "METHODS"]

METHODS = ("seqslam", "viterbi")


def _normalised(scores: np.ndarray) -> np.ndarray:
    sd = float(scores.std())
    return (scores - scores.mean()) / sd if sd > 0 else np.zeros_like(scores)


class SequenceMatcher:
    """Online sequence matching over a map of ``places`` places in route
    order (see the module's contract)."""

    def __init__(self, places: int, method: str = "seqslam", *, length: int = 10, min_speed: float = 0.5,
                 max_speed: float = 2.0, speeds: int = 7, max_jump: int = 2, back: int = 0,
                 temperature: float = 0.5, teleport: float = 1e-3):
        if not (isinstance(places, (int, np.integer)) and places >= 1):
            raise ValueError(f"places must be an integer >= 1, got {places!r}")
        if method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
        if not (isinstance(length, (int, np.integer)) and 1 <= length <= 10000):
            raise ValueError(f"length must be an integer in [1, 10000], got {length!r}")
        if not (math.isfinite(min_speed) and math.isfinite(max_speed) and min_speed <= max_speed
                and abs(min_speed) <= places and abs(max_speed) <= places):
            raise ValueError(f"min_speed <= max_speed must be finite, within +-places ({places}); got {min_speed}, "
                             f"{max_speed}")
        if not (isinstance(speeds, (int, np.integer)) and 1 <= speeds <= 1000):
            raise ValueError(f"speeds must be an integer in [1, 1000], got {speeds!r}")
        if not (isinstance(max_jump, (int, np.integer)) and isinstance(back, (int, np.integer))
                and 0 <= back and 0 <= max_jump and back + max_jump <= 1000):
            raise ValueError(f"back and max_jump must be integers >= 0 (together <= 1000), got {back!r}, "
                             f"{max_jump!r}")
        if not (math.isfinite(temperature) and temperature > 0):
            raise ValueError(f"temperature must be finite and > 0, got {temperature}")
        if not (0 < teleport < 1):
            raise ValueError(f"teleport must be in (0, 1), got {teleport}")
        self.places, self.method, self.length = int(places), method, int(length)
        self.speed_values = np.linspace(min_speed, max_speed, int(speeds)) if speeds > 1 \
            else np.array([0.5 * (min_speed + max_speed)])
        self.max_jump, self.back = int(max_jump), int(back)
        self.temperature, self.log_teleport = float(temperature), math.log(teleport)
        self.reset()

    def reset(self) -> None:
        """Forget every frame."""
        self._frames: deque = deque(maxlen=self.length)
        self._delta: np.ndarray | None = None

    def push(self, scores) -> np.ndarray:
        """The sequence value of every place (float64, ``places`` of them)
        for the newest frame, whose per-place ``scores`` are given."""
        s = np.asarray(scores, dtype=np.float64).reshape(-1)
        if s.size != self.places:
            raise ValueError(f"scores must hold one value per place ({self.places}), got {s.size}")
        if not np.isfinite(s).all():
            raise ValueError("scores must be finite")
        z = _normalised(s)
        if self.method == "seqslam":
            self._frames.appendleft(z)  # newest first: frame t - k is self._frames[k]
            return self._seqslam()
        return self._viterbi(z)

    def _seqslam(self) -> np.ndarray:
        n, p = len(self._frames), np.arange(self.places)
        best = np.full(self.places, -np.inf)
        for v in self.speed_values:
            total = np.zeros(self.places)
            for k in range(n):
                q = p - math.floor(v * k + 0.5)
                ok = (q >= 0) & (q < self.places)
                total[ok] += self._frames[k][q[ok]]
            best = np.maximum(best, total / n)  # a point outside the map counts as 0, a frame's mean
        return best

    def _viterbi(self, z: np.ndarray) -> np.ndarray:
        e = z / self.temperature
        if self._delta is None:
            delta = e.copy()
        else:
            prev = self._delta
            reach = np.full(self.places, -np.inf)
            for d in range(-self.back, self.max_jump + 1):  # from p - d to p
                if d >= 0:
                    reach[d:] = np.maximum(reach[d:], prev[:self.places - d] if d else prev)
                else:
                    reach[:d] = np.maximum(reach[:d], prev[-d:])
            step = math.log(1.0 / (self.back + self.max_jump + 1))
            delta = e + np.maximum(reach + step, prev.max() + self.log_teleport)
        delta = delta - delta.max()
        self._delta = delta
        return delta.copy()
