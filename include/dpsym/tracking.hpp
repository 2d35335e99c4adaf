// Bearing tracker: targets moving round the robot, followed from frame to
// frame by their bearing (docs/tracking.md).
//
//   auto tracker = dpsym::BearingTracker::create();   // TrackerParams defaults
//   for (each frame, dt seconds after the previous one) {
//       std::vector<dpsym::BearingMeasurement> peaks = {{roi.bearing, roi.error}};
//       for (const dpsym::BearingTrack& t : tracker->update(peaks, dt))
//           if (t.confirmed) std::cout << t.id << " " << t.bearing << " " << t.velocity << "\n";
//   }
//
// Each track owns a cv::KalmanFilter over the state [bearing (deg), angular
// velocity (deg/s)] with a constant angular velocity model on the circle:
// innovations are wrapped to [-180, 180) and so is the state's bearing.
// Measurements are assigned to tracks inside a Mahalanobis gate, greedily by
// normalised distance (confirmed tracks first); an unassigned measurement
// starts a tentative track, confirmed after birth_hits hits within its first
// birth_window frames; a confirmed track dies after max_misses consecutive
// frames without a measurement.
//
// Parameter file: the node "tracker".
#ifndef DPSYM_TRACKING_HPP
#define DPSYM_TRACKING_HPP

#include <vector>

#include <opencv2/core.hpp>

#include "detail/errors.hpp"
#include "params.hpp"

namespace dpsym {

// The ranges of the tracker's numbers (docs/tracking.md): bearings are
// degrees on a circle, so a measurement std above 180 says nothing and one
// below 1e-6 deg is below a double's resolution of a bearing; with the
// accelerations, velocities and frame intervals below, every entry of the
// Kalman filter's Q = q^2 dt^4/4 ... and of its covariance stays finite
// (1e12 * 1e24 at most per frame), where 1e100 s or 1e200 deg/s^2 made the
// tracks NaN.
constexpr double kMaxTrackerNoise = 1e6;     // process_noise (deg/s^2), initial_velocity_std (deg/s)
constexpr double kMinMeasurementNoise = 1e-6;  // deg
constexpr double kMaxMeasurementNoise = 180.0;  // deg
constexpr double kMaxTrackerDt = 1e6;          // s, the largest dt of update (11.6 days)

struct TrackerParams {
    double processNoise = 60.0;        // std of the angular acceleration, deg/s^2
    double measurementNoise = 5.0;     // std of a measured bearing, deg
    double gate = 3.0;                 // in standard deviations of the innovation
    int birthHits = 3;                 // m
    int birthWindow = 5;               // n
    int maxMisses = 10;                // consecutive misses that end a confirmed track
    double initialVelocityStd = 45.0;  // std of a new track's angular velocity (0), deg/s
    int maxTracks = 16;                // live tracks (confirmed and tentative) at most

    static constexpr const char* kTypeName = "TrackerParams";
    static constexpr const char* kNodeName = "tracker";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.processNoise, "process_noise", accept::between(0, kMaxTrackerNoise),
          "std of the angular acceleration in deg/s^2 (white, constant over a frame): Q = q^2 [[dt^4/4, "
          "dt^3/2], [dt^3/2, dt^2]]");
        v(s.measurementNoise, "measurement_noise", accept::between(kMinMeasurementNoise, kMaxMeasurementNoise),
          "std of a measured bearing in degrees: R = r^2");
        v(s.gate, "gate", accept::above(0).orInfinity(),
          "a measurement can update a track when |wrapped innovation| <= gate * sqrt(S) (S = HPH' + R); inf: "
          "no gate");
        v(s.birthHits, "birth_hits", accept::atLeast(1),
          "m: a tentative track is confirmed once it has m hits within its first birth_window frames");
        v(s.birthWindow, "birth_window", accept::atLeast(1),
          "n: the frames (from its birth, counted in) a tentative track has to reach birth_hits hits");
        v(s.maxMisses, "max_misses", accept::atLeast(1),
          "a confirmed track is deleted at its max_misses-th consecutive frame without a measurement");
        v(s.initialVelocityStd, "initial_velocity_std", accept::between(0, kMaxTrackerNoise),
          "std in deg/s of the angular velocity of a new track (which starts at 0 deg/s)");
        v(s.maxTracks, "max_tracks", accept::atLeast(1),
          "live tracks at most: measurements beyond it start no track");
    }
    void validate() const {
        validateFields(*this);
        if (birthHits > birthWindow)
            DPSYM_FAIL(cv::Error::StsBadArg, "birth_hits (%d) must be <= birth_window (%d)", birthHits, birthWindow);
    }
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// One bearing seen in a frame (e.g. a motion ROI, or a peak of the error).
struct BearingMeasurement {
    double bearing = 0.0;  // degrees; any finite value, wrapped to [-180, 180)
    double score = 0.0;    // finite; larger first when measurements start tracks
};

// A track after a frame.
struct BearingTrack {
    int id = 0;                // 1, 2, ... in order of birth, never reused (until reset)
    double bearing = 0.0;      // estimated bearing, degrees, in [-180, 180)
    double velocity = 0.0;     // estimated angular velocity, deg/s (positive: increasing bearing)
    double bearingStd = 0.0;   // sqrt(P[0][0]), degrees
    double velocityStd = 0.0;  // sqrt(P[1][1]), deg/s
    int age = 0;               // frames since birth, the birth frame counted (1 at birth)
    int hits = 0;              // frames with a measurement (1 at birth)
    int misses = 0;            // consecutive frames without a measurement, up to this one
    bool confirmed = false;    // false: tentative
    double score = 0.0;        // score of this frame's measurement; 0 when it had none
};

// Bearing in degrees wrapped to [-180, 180).
inline double wrapBearing(double degrees);

// The multi-target tracker. Not thread-safe: one object per thread.
class BearingTracker : public cv::Algorithm {
public:
    using Params = TrackerParams;

    static cv::Ptr<BearingTracker> create(const TrackerParams& params = TrackerParams());

    // One frame, dt seconds (in (0, kMaxTrackerDt] = (0, 1e6]) after the previous one: predicts every
    // track by dt, assigns the measurements (finite bearings and scores) to
    // tracks, corrects the assigned tracks, starts tentative tracks from the
    // unassigned measurements, confirms and deletes (a track whose state or
    // covariance is no longer finite, or has a negative variance, is deleted
    // at once, whatever its hits). Returns every live track
    // (confirmed and tentative), by increasing id. Invalid input throws and
    // leaves the tracker as it was.
    virtual std::vector<BearingTrack> update(const std::vector<BearingMeasurement>& measurements, double dt) = 0;

    // The live tracks (as the last update returned them).
    virtual std::vector<BearingTrack> tracks() const = 0;

    // Deletes every track; the next id is 1 again.
    virtual void reset() = 0;

    virtual TrackerParams getParams() const = 0;
    // New parameters apply from the next update; the tracks are kept.
    virtual void setParams(const TrackerParams& params) = 0;
};

}  // namespace dpsym

#include "detail/tracking_impl.hpp"

#endif
