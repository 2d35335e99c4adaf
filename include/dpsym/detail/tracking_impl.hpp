// Implementation of tracking.hpp: the bearing tracker (docs/tracking.md).
// Included at the end of tracking.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_TRACKING_IMPL_HPP
#define DPSYM_DETAIL_TRACKING_IMPL_HPP

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>  // cv::KalmanFilter (libopencv_video)

#include "../tracking.hpp"
#include "errors.hpp"

namespace dpsym {

inline double wrapBearing(double degrees) {
    if (degrees >= -180.0 && degrees < 180.0) return degrees;  // exactly, not through fmod
    double a = std::fmod(degrees + 180.0, 360.0);  // (-360, 360)
    if (a < 0) a += 360.0;
    a -= 180.0;
    if (a >= 180.0) a -= 360.0;  // a tiny negative fmod rounded up to 360
    return a;
}

namespace detail {

class BearingTrackerImpl final : public BearingTracker {
public:
    explicit BearingTrackerImpl(const TrackerParams& p) : params_(p) { params_.validate(); }

    std::vector<BearingTrack> update(const std::vector<BearingMeasurement>& measurements, double dt) override {
        // every check before any change of state
        checkPositive(dt, "dt");
        if (dt > kMaxTrackerDt)
            DPSYM_FAIL(cv::Error::StsOutOfRange, "dt must be in (0, %g] seconds, got %g", kMaxTrackerDt, dt);
        for (size_t j = 0; j < measurements.size(); ++j) {
            checkFinite(measurements[j].bearing, cv::format("measurements[%d].bearing", int(j)).c_str());
            checkFinite(measurements[j].score, cv::format("measurements[%d].score", int(j)).c_str());
        }
        const TrackerParams& p = params_;
        const double R = p.measurementNoise * p.measurementNoise;
        std::vector<double> z(measurements.size());
        for (size_t j = 0; j < z.size(); ++j) z[j] = wrapBearing(measurements[j].bearing);

        // predict
        for (Track& t : tracks_) {
            predict(t, dt);
            ++t.age;
        }

        // gate: every (track, measurement) pair with |y| <= gate * sqrt(S)
        struct Pair {
            int rank;  // 0: confirmed track, 1: tentative
            double d2;
            int id;
            size_t track, meas;
            double innovation;
        };
        std::vector<Pair> pairs;
        const double gate2 = p.gate * p.gate;  // +inf for an infinite gate
        for (size_t i = 0; i < tracks_.size(); ++i) {
            const Track& t = tracks_[i];
            const double predicted = t.kf.statePre.at<double>(0);
            const double S = t.kf.errorCovPre.at<double>(0, 0) + R;
            for (size_t j = 0; j < z.size(); ++j) {
                const double y = wrapBearing(z[j] - predicted);
                const double d2 = y * y / S;
                if (d2 <= gate2) pairs.push_back({t.confirmed ? 0 : 1, d2, t.id, i, j, y});
            }
        }
        // assign greedily: confirmed tracks first, then the smallest distance,
        // then the lower track id, then the lower measurement index
        std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
            return std::tie(a.rank, a.d2, a.id, a.meas) < std::tie(b.rank, b.d2, b.id, b.meas);
        });
        std::vector<char> trackUsed(tracks_.size(), 0), measUsed(z.size(), 0);
        for (const Pair& q : pairs) {
            if (trackUsed[q.track] || measUsed[q.meas]) continue;
            trackUsed[q.track] = measUsed[q.meas] = 1;
            Track& t = tracks_[q.track];
            correct(t, t.kf.statePre.at<double>(0) + q.innovation, R);
            ++t.hits;
            t.misses = 0;
            t.score = measurements[q.meas].score;
        }
        for (size_t i = 0; i < tracks_.size(); ++i)
            if (!trackUsed[i]) {
                ++tracks_[i].misses;  // statePost, errorCovPost: the prediction
                tracks_[i].score = 0.0;
            }

        // confirm and delete (a track that is no longer a number first)
        for (Track& t : tracks_)
            if (!t.confirmed && t.hits >= p.birthHits && sound(t)) t.confirmed = true;
        tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                                     [&](const Track& t) {
                                         if (!sound(t)) return true;
                                         if (t.confirmed) return t.misses >= p.maxMisses;
                                         return t.hits + (p.birthWindow - t.age) < p.birthHits;
                                     }),
                      tracks_.end());

        // births: unassigned measurements, larger score first, then in order
        std::vector<size_t> fresh;
        for (size_t j = 0; j < z.size(); ++j)
            if (!measUsed[j]) fresh.push_back(j);
        std::stable_sort(fresh.begin(), fresh.end(),
                         [&](size_t a, size_t b) { return measurements[a].score > measurements[b].score; });
        for (size_t j : fresh) {
            if (static_cast<int>(tracks_.size()) >= p.maxTracks) break;
            tracks_.push_back(birth(z[j], measurements[j].score, R));
        }
        return tracks();
    }

    std::vector<BearingTrack> tracks() const override {
        std::vector<BearingTrack> out;
        out.reserve(tracks_.size());
        for (const Track& t : tracks_) {
            BearingTrack b;
            b.id = t.id;
            b.bearing = t.kf.statePost.at<double>(0);
            b.velocity = t.kf.statePost.at<double>(1);
            b.bearingStd = std::sqrt(t.kf.errorCovPost.at<double>(0, 0));
            b.velocityStd = std::sqrt(t.kf.errorCovPost.at<double>(1, 1));
            b.age = t.age;
            b.hits = t.hits;
            b.misses = t.misses;
            b.confirmed = t.confirmed;
            b.score = t.score;
            out.push_back(b);
        }
        return out;
    }

    void reset() override {
        tracks_.clear();
        nextId_ = 1;
    }

    TrackerParams getParams() const override { return params_; }
    void setParams(const TrackerParams& p) override {
        p.validate();
        params_ = p;
    }

    void read(const cv::FileNode& fn) override {
        TrackerParams p = params_;
        p.read(fn);
        setParams(p);
    }
    void write(cv::FileStorage& fs) const override {
        writeFormat(fs);
        params_.write(fs);
    }
    cv::String getDefaultName() const override { return "dpsym.BearingTracker"; }

private:
    struct Track {
        int id = 0;
        cv::KalmanFilter kf;
        int age = 0, hits = 0, misses = 0;
        bool confirmed = false;
        double score = 0.0;
    };

    // Whether the track's filter is still a number: state and covariance
    // (prior and posterior) finite, variances >= 0.
    static bool sound(const Track& t) {
        for (const cv::Mat* m : {&t.kf.statePre, &t.kf.statePost, &t.kf.errorCovPre, &t.kf.errorCovPost})
            if (!cv::checkRange(*m)) return false;
        for (const cv::Mat* m : {&t.kf.errorCovPre, &t.kf.errorCovPost})
            if (m->at<double>(0, 0) < 0 || m->at<double>(1, 1) < 0) return false;
        return true;
    }

    // A new tentative track at bearing z (wrapped): state [z, 0],
    // P = diag(R, initial_velocity_std^2).
    Track birth(double z, double score, double R) {
        Track t;
        t.id = nextId_++;
        t.kf.init(2, 1, 0, CV_64F);
        t.kf.measurementMatrix = (cv::Mat_<double>(1, 2) << 1.0, 0.0);
        t.kf.statePost = (cv::Mat_<double>(2, 1) << z, 0.0);
        const double v0 = params_.initialVelocityStd;
        t.kf.errorCovPost = (cv::Mat_<double>(2, 2) << R, 0.0, 0.0, v0 * v0);
        t.kf.statePost.copyTo(t.kf.statePre);
        t.kf.errorCovPost.copyTo(t.kf.errorCovPre);
        t.age = t.hits = 1;
        t.misses = 0;
        t.confirmed = params_.birthHits <= 1;
        t.score = score;
        return t;
    }

    // x = F x, P = F P F' + Q with F = [[1, dt], [0, 1]] and the white
    // (piecewise constant) angular acceleration Q = a^2 [[dt^4/4, dt^3/2], [dt^3/2, dt^2]];
    // the bearing wrapped. cv::KalmanFilter::predict copies the prediction
    // into statePost and errorCovPost (what a track without a measurement keeps).
    void predict(Track& t, double dt) const {
        const double a2 = params_.processNoise * params_.processNoise;
        const double dt2 = dt * dt;
        t.kf.transitionMatrix = (cv::Mat_<double>(2, 2) << 1.0, dt, 0.0, 1.0);
        t.kf.processNoiseCov =
            (cv::Mat_<double>(2, 2) << a2 * dt2 * dt2 / 4, a2 * dt2 * dt / 2, a2 * dt2 * dt / 2, a2 * dt2);
        t.kf.predict();
        const double b = wrapBearing(t.kf.statePre.at<double>(0));
        t.kf.statePre.at<double>(0) = b;
        t.kf.statePost.at<double>(0) = b;
    }

    // The correction with the measurement `zUnwrapped` = predicted bearing +
    // wrapped innovation (so that z - Hx is the wrapped innovation); the
    // bearing wrapped after.
    static void correct(Track& t, double zUnwrapped, double R) {
        t.kf.measurementNoiseCov = (cv::Mat_<double>(1, 1) << R);
        const cv::Mat zm = (cv::Mat_<double>(1, 1) << zUnwrapped);
        t.kf.correct(zm);
        t.kf.statePost.at<double>(0) = wrapBearing(t.kf.statePost.at<double>(0));
    }

    TrackerParams params_;
    std::vector<Track> tracks_;  // by increasing id
    int nextId_ = 1;
};

}  // namespace detail

inline cv::Ptr<BearingTracker> BearingTracker::create(const TrackerParams& params) {
    return cv::makePtr<detail::BearingTrackerImpl>(params);
}

}  // namespace dpsym

#endif
