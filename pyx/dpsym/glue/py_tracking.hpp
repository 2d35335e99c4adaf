// Glue for the bearing tracker binding: the C++ tracker behind a Python
// BearingTracker (the parameters go through py_params.hpp).
#ifndef DPSYM_PY_TRACKING_HPP
#define DPSYM_PY_TRACKING_HPP

#include <mutex>
#include <vector>

#include <dpsym/tracking.hpp>

#include "py_errors.hpp"

namespace dpsym_py {

// A mutex serialises calls from Python threads (they run without the GIL).
// Until create() (the Python __init__) every call fails.
class TrackerHandle {
public:
    void create(const dpsym::TrackerParams& p) {
        std::lock_guard<std::mutex> lock(m_);
        tracker_ = dpsym::BearingTracker::create(p);
    }

    // k measurements: bearings[i] with scores[i] (scores null: all 0).
    std::vector<dpsym::BearingTrack> update(const double* bearings, const double* scores, long long k, double dt) {
        std::vector<dpsym::BearingMeasurement> m(static_cast<size_t>(k));
        for (long long i = 0; i < k; ++i) m[i] = {bearings[i], scores ? scores[i] : 0.0};
        std::lock_guard<std::mutex> lock(m_);
        return tracker().update(m, dt);
    }
    std::vector<dpsym::BearingTrack> tracks() {
        std::lock_guard<std::mutex> lock(m_);
        return tracker().tracks();
    }
    void reset() {
        std::lock_guard<std::mutex> lock(m_);
        tracker().reset();
    }
    dpsym::TrackerParams params() {
        std::lock_guard<std::mutex> lock(m_);
        return tracker().getParams();
    }
    void setParams(const dpsym::TrackerParams& p) {
        std::lock_guard<std::mutex> lock(m_);
        tracker().setParams(p);
    }

private:
    dpsym::BearingTracker& tracker() const { return initialised(tracker_, "dpsym.BearingTracker"); }

    std::mutex m_;
    cv::Ptr<dpsym::BearingTracker> tracker_;
};

}  // namespace dpsym_py

#endif
