# The tracker's C++ structs and their Python form, for the extension modules
# that hand tracks to Python (the tracker itself and the motion detector).
from libcpp cimport bool as cbool
from libcpp.vector cimport vector

from ._cv cimport raise_py_error

cdef extern from "dpsym/tracking.hpp" namespace "dpsym" nogil:
    cdef cppclass CTrackerParams "dpsym::TrackerParams":
        void validate() except +raise_py_error
    cdef cppclass CBearingTrack "dpsym::BearingTrack":
        int id
        double bearing, velocity, bearingStd, velocityStd
        int age, hits, misses
        cbool confirmed
        double score

# dpsym.BearingTrack tuples of C++ tracks
cdef list track_list(const vector[CBearingTrack]& v)
