// SequenceMatcher (sequence.hpp): SeqSLAM's lines and the Viterbi filter.
#ifndef DPSYM_DETAIL_SEQUENCE_IMPL_HPP
#define DPSYM_DETAIL_SEQUENCE_IMPL_HPP

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <vector>

#include "fp.hpp"

namespace dpsym {
namespace detail {

// (s - mean) / sd over the places (population sd); zeros when sd is 0. The
// z-scores do not change when s is scaled, so s is first scaled by the exact
// power of two that brings its largest magnitude into [0.5, 1): any finite
// scores, 1e308 or 1e-310, give finite z-scores (their sum cannot overflow).
inline std::vector<double> normalisedScores(const std::vector<double>& raw) {
    double top = 0;
    for (double x : raw) top = std::max(top, std::abs(x));
    int e = 0;
    if (top > 0) std::frexp(top, &e);
    std::vector<double> s(raw.size());
    for (size_t i = 0; i < raw.size(); ++i) s[i] = std::ldexp(raw[i], -e);
    const double n = static_cast<double>(s.size());
    double sum = 0;
    for (double x : s) sum += x;
    const double mean = sum / n;
    double ss = 0;
    for (double x : s) ss += rounded((x - mean) * (x - mean));
    const double sd = std::sqrt(ss / n);
    std::vector<double> z(s.size(), 0.0);
    if (sd > 0)
        for (size_t i = 0; i < s.size(); ++i) z[i] = (s[i] - mean) / sd;
    return z;
}

class SequenceMatcherImpl : public SequenceMatcher {
public:
    SequenceMatcherImpl(int places, const SequenceParams& p) : places_(places), p_(p) {
        p.validate();
        if (places < 1) DPSYM_FAIL(cv::Error::StsBadArg, "places must be >= 1, got %d", places);
        if (std::abs(p.minSpeed) > places || std::abs(p.maxSpeed) > places)
            DPSYM_FAIL(cv::Error::StsOutOfRange,
                       "min_speed and max_speed must be within +-places (%d), got %g and %g", places, p.minSpeed,
                       p.maxSpeed);
        if (p.speeds == 1) {
            speeds_.push_back(0.5 * (p.minSpeed + p.maxSpeed));
        } else {  // numpy.linspace's values: min + i * step, the last max itself
            const double step = (p.maxSpeed - p.minSpeed) / (p.speeds - 1);
            for (int i = 0; i < p.speeds - 1; ++i) speeds_.push_back(p.minSpeed + rounded(i * step));
            speeds_.push_back(p.maxSpeed);
        }
        // the offset of frame t - k on speed v's line: floor(v k + 0.5)
        offsets_.resize(speeds_.size());
        for (size_t i = 0; i < speeds_.size(); ++i)
            for (int k = 0; k < p.length; ++k)
                offsets_[i].push_back(static_cast<long long>(std::floor(rounded(speeds_[i] * k) + 0.5)));
    }

    void push(cv::InputArray scores, cv::OutputArray values) override {
        const std::vector<double> s = scoresOf(scores);
        std::vector<double> z = normalisedScores(s);
        std::vector<double> out;
        if (p_.method == SequenceMethod::SeqSLAM) {
            frames_.push_front(std::move(z));  // newest first: frame t - k is frames_[k]
            if (static_cast<int>(frames_.size()) > p_.length) frames_.pop_back();
            out = seqslam();
        } else {
            out = viterbi(z);
        }
        ++pushed_;
        cv::Mat(1, places_, CV_64F, out.data()).copyTo(values);
    }

    void reset() override {
        frames_.clear();
        delta_.clear();
        pushed_ = 0;
    }
    int frames() const override { return pushed_; }
    int places() const override { return places_; }
    SequenceParams getParams() const override { return p_; }

private:
    std::vector<double> scoresOf(cv::InputArray scores) const {
        const cv::Mat m = scores.getMat();
        if (m.empty() || m.channels() != 1 || (m.rows != 1 && m.cols != 1) ||
            static_cast<long long>(m.total()) != places_)
            DPSYM_FAIL(cv::Error::StsUnmatchedSizes, "scores must hold one value per place (%d), got %dx%d (%d channels)",
                       places_, m.cols, m.rows, m.empty() ? 0 : m.channels());
        cv::Mat d;
        m.reshape(1, 1).convertTo(d, CV_64F);
        std::vector<double> s(d.ptr<double>(), d.ptr<double>() + places_);
        for (int i = 0; i < places_; ++i)
            if (!std::isfinite(s[i]))
                DPSYM_FAIL(cv::Error::StsBadArg, "scores must be finite, got %g at place %d", s[i], i);
        return s;
    }

    std::vector<double> seqslam() const {
        const int n = static_cast<int>(frames_.size());
        std::vector<double> best(places_, -std::numeric_limits<double>::infinity()), total(places_);
        for (const std::vector<long long>& off : offsets_) {
            std::fill(total.begin(), total.end(), 0.0);
            for (int k = 0; k < n; ++k) {  // in the order of the definition's sum: k = 0, 1, ...
                const std::vector<double>& f = frames_[k];
                const long long o = off[k];
                for (int p = 0; p < places_; ++p) {
                    const long long q = p - o;
                    if (q >= 0 && q < places_) total[p] += f[q];
                }
            }
            for (int p = 0; p < places_; ++p) best[p] = std::max(best[p], total[p] / n);
        }
        return best;
    }

    std::vector<double> viterbi(const std::vector<double>& z) {
        const double inf = std::numeric_limits<double>::infinity();
        std::vector<double> delta(places_);
        for (int p = 0; p < places_; ++p) delta[p] = z[p] / p_.temperature;
        if (!delta_.empty()) {
            const double step = std::log(1.0 / (p_.back + p_.maxJump + 1));
            const double jump = *std::max_element(delta_.begin(), delta_.end()) + std::log(p_.teleport);
            for (int p = 0; p < places_; ++p) {
                double reach = -inf;  // the best previous place p - d, d = -back .. max_jump
                for (int d = -p_.back; d <= p_.maxJump; ++d) {
                    const long long q = static_cast<long long>(p) - d;
                    if (q >= 0 && q < places_) reach = std::max(reach, delta_[q]);
                }
                delta[p] += std::max(reach + step, jump);
            }
        }
        const double top = *std::max_element(delta.begin(), delta.end());
        for (double& x : delta) x -= top;
        delta_ = delta;
        return delta;
    }

    int places_;
    SequenceParams p_;
    std::vector<double> speeds_;
    std::vector<std::vector<long long>> offsets_;
    std::deque<std::vector<double>> frames_;  // seqslam: the last length frames' normalised scores, newest first
    std::vector<double> delta_;               // viterbi: the last frame's values
    int pushed_ = 0;                          // frames since create or reset
};

}  // namespace detail

inline cv::Ptr<SequenceMatcher> SequenceMatcher::create(int places, const SequenceParams& params) {
    return cv::makePtr<detail::SequenceMatcherImpl>(places, params);
}

}  // namespace dpsym

#endif
