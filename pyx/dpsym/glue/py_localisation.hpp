// Glue for the place map binding: the C++ PlaceMap behind a Python PlaceMap
// (the parameters go through py_params.hpp).
#ifndef DPSYM_PY_LOCALISATION_HPP
#define DPSYM_PY_LOCALISATION_HPP

#include <mutex>
#include <string>
#include <vector>

#include <dpsym/localisation.hpp>
#include <dpsym/sequence.hpp>

#include "py_errors.hpp"
#include "py_view.hpp"

namespace dpsym_py {

inline void placeDescriptor(const View& image, const dpsym::LocalisationParams& p, View& out) {
    cv::Mat d = out.mat();
    dpsym::placeDescriptor(image.mat(), d, p);
    checkNotMoved(d, out, "descriptor");
}

// multi: of S and the grey panorama
inline void placeDescriptor2(const View& symmetry, const View& grey, const dpsym::LocalisationParams& p, View& out) {
    cv::Mat d = out.mat();
    dpsym::placeDescriptor(symmetry.mat(), grey.mat(), d, p);
    checkNotMoved(d, out, "descriptor");
}

// multi of every symmetry cue: of H, S (either may be an empty view when the cue does not use it) and the grey panorama
inline void placeDescriptor3(const View& axes, const View& symmetry, const View& grey, const dpsym::LocalisationParams& p,
                             View& out) {
    cv::Mat d = out.mat();
    dpsym::placeDescriptor(axes.mat(), symmetry.mat(), grey.mat(), d, p);
    checkNotMoved(d, out, "descriptor");
}

inline int descriptorRows(const dpsym::LocalisationParams& p) { return dpsym::descriptorRows(p); }

inline void shiftHeadings(const double* shift, long long n, int width, double* out) {
    for (long long i = 0; i < n; ++i) out[i] = dpsym::shiftHeading(shift[i], width);
}

// One match as plain fields (the pose flattened).
struct PyPlaceMatch {
    int index = -1;
    std::string label;
    double score = 0, shift = 0, heading = 0;
    bool hasPose = false;
    double x = 0, y = 0, poseHeading = 0;
};

// A mutex serialises calls from Python threads (they run without the GIL).
// Until create() or load() (the Python __init__ / PlaceMap.load) every call fails.
class PlaceMapHandle {
public:
    void create(const dpsym::LocalisationParams& p, bool hasSettings, const dpsym::MapSettings& s) {
        auto m = dpsym::PlaceMap::create(p, hasSettings ? std::optional<dpsym::MapSettings>(s) : std::nullopt);
        std::lock_guard<std::mutex> lock(m_);
        map_ = m;
    }
    void load(const std::string& path) {
        auto m = dpsym::PlaceMap::load(path);
        std::lock_guard<std::mutex> lock(m_);
        map_ = m;
    }
    int add(const View& d, const std::string& label, bool hasPose, double x, double y, double heading) {
        std::optional<dpsym::PlacePose> pose;
        if (hasPose) pose = dpsym::PlacePose{x, y, heading};
        std::lock_guard<std::mutex> lock(m_);
        return map().add(d.mat(), label, pose);
    }
    std::vector<PyPlaceMatch> locate(const View& d, int k) {
        std::vector<dpsym::PlaceMatch> m;
        {
            std::lock_guard<std::mutex> lock(m_);
            m = map().locate(d.mat(), k);
        }
        std::vector<PyPlaceMatch> out(m.size());
        for (size_t i = 0; i < m.size(); ++i) {
            out[i].index = m[i].index;
            out[i].label = m[i].label;
            out[i].score = m[i].score;
            out[i].shift = m[i].shift;
            out[i].heading = m[i].heading;
            out[i].hasPose = m[i].pose.has_value();
            if (m[i].pose) {
                out[i].x = m[i].pose->x;
                out[i].y = m[i].pose->y;
                out[i].poseHeading = m[i].pose->heading;
            }
        }
        return out;
    }
    void scores(const View& d, View& score, View& shift) {
        cv::Mat s = score.mat(), h = shift.mat();
        std::lock_guard<std::mutex> lock(m_);
        map().scores(d.mat(), s, h);
        checkNotMoved(s, score, "score");
        checkNotMoved(h, shift, "shift");
    }
    int size() {
        std::lock_guard<std::mutex> lock(m_);
        return map().size();
    }
    int width() {
        std::lock_guard<std::mutex> lock(m_);
        return map().width();
    }
    std::string label(int i) {
        std::lock_guard<std::mutex> lock(m_);
        return map().label(i);
    }
    // false when the place has no pose
    bool pose(int i, double* xyh) {
        std::lock_guard<std::mutex> lock(m_);
        const auto p = map().pose(i);
        if (!p) return false;
        xyh[0] = p->x;
        xyh[1] = p->y;
        xyh[2] = p->heading;
        return true;
    }
    void descriptor(int i, View& out) {
        std::lock_guard<std::mutex> lock(m_);
        copyInto(map().descriptor(i), out, "descriptor");
    }
    dpsym::LocalisationParams params() {
        std::lock_guard<std::mutex> lock(m_);
        return map().getParams();
    }
    // false when the map has no settings
    bool settings(dpsym::MapSettings& out) {
        std::lock_guard<std::mutex> lock(m_);
        const auto s = map().getSettings();
        if (s) out = *s;
        return s.has_value();
    }
    void setSettings(bool has, const dpsym::MapSettings& s) {
        std::lock_guard<std::mutex> lock(m_);
        map().setSettings(has ? std::optional<dpsym::MapSettings>(s) : std::nullopt);
    }
    void save(const std::string& path) {
        std::lock_guard<std::mutex> lock(m_);
        map().save(path);
    }

private:
    dpsym::PlaceMap& map() const { return initialised(map_, "dpsym.PlaceMap"); }

    std::mutex m_;
    cv::Ptr<dpsym::PlaceMap> map_;
};

// A SequenceMatcher behind a Python SequenceMatcher; a mutex serialises
// calls from Python threads. Until create() every call fails.
class SequenceHandle {
public:
    void create(int places, const dpsym::SequenceParams& p) {
        auto m = dpsym::SequenceMatcher::create(places, p);
        std::lock_guard<std::mutex> lock(m_);
        matcher_ = m;
    }
    // scores: n doubles; out: places doubles
    void push(const double* scores, long long n, double* out) {
        std::lock_guard<std::mutex> lock(m_);
        dpsym::SequenceMatcher& m = matcher();
        if (n != m.places())
            DPSYM_FAIL(cv::Error::StsUnmatchedSizes, "scores must hold one value per place (%d), got %lld",
                       m.places(), n);
        const cv::Mat s(1, m.places(), CV_64F, const_cast<double*>(scores));
        cv::Mat v(1, m.places(), CV_64F, out);
        m.push(s, v);
        if (v.data != reinterpret_cast<uchar*>(out))
            CV_Error(cv::Error::StsInternal, "output values was reallocated by the C++ call");
    }
    void reset() {
        std::lock_guard<std::mutex> lock(m_);
        matcher().reset();
    }
    int places() {
        std::lock_guard<std::mutex> lock(m_);
        return matcher().places();
    }
    int frames() {
        std::lock_guard<std::mutex> lock(m_);
        return matcher().frames();
    }
    dpsym::SequenceParams params() {
        std::lock_guard<std::mutex> lock(m_);
        return matcher().getParams();
    }

private:
    dpsym::SequenceMatcher& matcher() const { return initialised(matcher_, "dpsym.SequenceMatcher"); }

    std::mutex m_;
    cv::Ptr<dpsym::SequenceMatcher> matcher_;
};

}  // namespace dpsym_py

#endif
