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
``ValueError`` naming the parameter. The matcher is the C++
``dpsym::SequenceMatcher`` (include/dpsym/sequence.hpp) through the binding:
:class:`dpsym.SequenceMatcher` with its :class:`dpsym.SequenceParams`, the
same object as this module's.
"""

from __future__ import annotations

from . import SequenceMatcher, SequenceParams

__all__ = ["SequenceMatcher", "SequenceParams", "METHODS"]

#: the names of SequenceParams.method (its C++ field table's choices)
METHODS = ("seqslam", "viterbi")
