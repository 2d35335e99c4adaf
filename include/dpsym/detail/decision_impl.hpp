// Implementation of decision.hpp (docs/decision.md).
#ifndef DPSYM_DETAIL_DECISION_IMPL_HPP
#define DPSYM_DETAIL_DECISION_IMPL_HPP

#include <algorithm>
#include <cmath>
#include <deque>
#include <future>
#include <limits>
#include <numeric>
#include <system_error>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "../decision.hpp"

namespace dpsym {
namespace detail {

// The regularised incomplete beta function I_x(a, b), by the continued
// fraction (modified Lentz), for a, b > 0 and 0 <= x <= 1.
inline double incompleteBetaFraction(double a, double b, double x) {
    const double tiny = 1e-300, eps = 1e-15;
    double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
    if (std::fabs(d) < tiny) d = tiny;
    d = 1.0 / d;
    double h = d;
    for (int m = 1; m <= 10000; ++m) {
        const double m2 = 2.0 * m;
        double aa = m * (b - m) * x / ((a - 1.0 + m2) * (a + m2));
        d = 1.0 + aa * d;
        if (std::fabs(d) < tiny) d = tiny;
        c = 1.0 + aa / c;
        if (std::fabs(c) < tiny) c = tiny;
        d = 1.0 / d;
        h *= d * c;
        aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + 1.0 + m2));
        d = 1.0 + aa * d;
        if (std::fabs(d) < tiny) d = tiny;
        c = 1.0 + aa / c;
        if (std::fabs(c) < tiny) c = tiny;
        d = 1.0 / d;
        const double del = d * c;
        h *= del;
        if (std::fabs(del - 1.0) < eps) break;
    }
    return h;
}

inline double incompleteBeta(double a, double b, double x) {
    if (x <= 0.0) return 0.0;
    if (x >= 1.0) return 1.0;
    const double lnFront = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) +
                           b * std::log1p(-x);
    const double front = std::exp(lnFront);
    if (x < (a + 1.0) / (a + b + 2.0)) return front * incompleteBetaFraction(a, b, x) / a;
    return 1.0 - front * incompleteBetaFraction(b, a, 1.0 - x) / b;
}

// P(T <= t) of Student's t with df degrees of freedom.
inline double studentTCdf(double t, double df) {
    const double x = df / (df + t * t);
    const double tail = 0.5 * incompleteBeta(0.5 * df, 0.5, x);  // P(T > |t|)
    return t >= 0 ? 1.0 - tail : tail;
}

inline double studentTQuantile(double p, double df) {
    if (!(p > 0.0 && p < 1.0)) DPSYM_FAIL(cv::Error::StsOutOfRange, "p must be in (0, 1), got %g", p);
    if (!(df > 0.0) || !std::isfinite(df))
        DPSYM_FAIL(cv::Error::StsOutOfRange, "degrees of freedom must be positive, got %g", df);
    if (p == 0.5) return 0.0;
    if (p < 0.5) return -studentTQuantile(1.0 - p, df);
    double lo = 0.0, hi = 1.0;
    while (studentTCdf(hi, df) < p) {
        lo = hi;
        hi *= 2.0;
        if (hi > 1e300) return hi;
    }
    for (int i = 0; i < 200 && hi - lo > 1e-13 * std::max(1.0, hi); ++i) {
        const double mid = 0.5 * (lo + hi);
        if (studentTCdf(mid, df) < p)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}

// The median over the columns of a 1xW CV_64F row (even W: the mean of the two middle values).
inline double rowMedian(const cv::Mat& row) {
    std::vector<double> v(row.ptr<double>(), row.ptr<double>() + row.cols);
    const size_t h = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + h, v.end());
    const double hiv = v[h];
    if (v.size() % 2) return hiv;
    const double lov = *std::max_element(v.begin(), v.begin() + h);
    return 0.5 * (lov + hiv);
}

// floor(v) = max(v, noise_floor * median_c v, 1e-9), per column.
inline cv::Mat floorNoise(const cv::Mat& v, double noiseFloor) {
    const double f = std::max(noiseFloor * rowMedian(v), 1e-9);
    cv::Mat out = v.clone();
    double* o = out.ptr<double>();
    for (int c = 0; c < out.cols; ++c) o[c] = std::max(o[c], f);
    return out;
}

// g(e / n): the per-column ratio to the noise level, divided by the frame's
// median ratio when that exceeds 1.
inline cv::Mat normalisedEvidence(const cv::Mat& e, const cv::Mat& n) {
    cv::Mat z;
    cv::divide(e, n, z);
    const double m = rowMedian(z);
    if (m > 1.0) z /= m;
    return z;
}

inline double logOfMax(const double* z, int W) { return std::log(std::max(*std::max_element(z, z + W), 1e-300)); }

// One evidence: its per-column noise level and its null sample of x.
class Evidence {
public:
    void calibrate(const std::vector<cv::Mat>& nulls, double noiseFloor, int window) {
        const int K = static_cast<int>(nulls.size());
        cv::Mat sum = cv::Mat::zeros(1, nulls[0].cols, CV_64F);
        for (const cv::Mat& e : nulls) sum += e;
        noise_ = floorNoise(sum / K, noiseFloor);
        null_.clear();
        for (int j = 0; j < K; ++j) {
            const cv::Mat loo = floorNoise((sum - nulls[j]) / (K - 1), noiseFloor);
            const cv::Mat z = normalisedEvidence(nulls[j], loo);
            push(logOfMax(z.ptr<double>(), z.cols), window);
        }
    }
    cv::Mat normalise(const cv::Mat& e) const { return normalisedEvidence(e, noise_); }
    // mean, sigma (>= floor) and the bound k of the null sample
    void stats(double sigmaFloor, double falseAlarmRate, double& mu, double& sigma, double& k) const {
        const int n = static_cast<int>(null_.size());
        mu = std::accumulate(null_.begin(), null_.end(), 0.0) / n;
        double ss = 0.0;
        for (double x : null_) ss += (x - mu) * (x - mu);
        sigma = std::max(std::sqrt(ss / (n - 1)), sigmaFloor);
        // the bound of the last call is kept (a t quantile every frame was 1.5 % of a fused frame's CPU)
        if (n != boundN_ || falseAlarmRate != boundRate_) {
            bound_ = predictionBound(n, falseAlarmRate);
            boundN_ = n;
            boundRate_ = falseAlarmRate;
        }
        k = bound_;
    }
    void adapt(const cv::Mat& e, double x, double rate, double noiseFloor, int window) {
        cv::Mat blended;
        cv::addWeighted(noise_, 1.0 - rate, e, rate, 0.0, blended);
        noise_ = floorNoise(blended, noiseFloor);
        push(x, window);
    }
    int width() const { return noise_.cols; }

private:
    void push(double x, int window) {
        null_.push_back(x);
        while (static_cast<int>(null_.size()) > window) null_.pop_front();
    }
    cv::Mat noise_;
    std::deque<double> null_;
    mutable int boundN_ = -1;  // stats(): the sample size and rate of bound_
    mutable double boundRate_ = 0.0, bound_ = 0.0;
};

// The evidence of the intensity methods: the frame-to-frame change of an
// image, smooth(colsum |cur - prev|), 1xW CV_64F.
inline void columnChange(const cv::Mat& prev, const cv::Mat& cur, int smoothing, cv::Mat& out) {
    cv::Mat d, s;
    cv::absdiff(prev, cur, d);
    cv::reduce(d, s, 0, cv::REDUCE_SUM, CV_64F);
    smoothError(s, out, smoothing, "smoothing");
}

// The work images of illuminationNormalised: a caller that normalises a
// stream keeps them, and its frames need no new buffers.
struct NormaliseBuffers {
    cv::Mat median, log, blur;
};

// The illumination-normalised panorama L = log(median5(Q) + logOffset) -
// GaussianBlur(L, blurSigma), computed in `depth` (CV_32F or CV_64F), into
// `out` (reallocated only when its size or type differ; it must not share
// data with Q or `work`).
inline void illuminationNormalised(const cv::Mat& Q, double logOffset, double blurSigma, int depth,
                                   NormaliseBuffers& work, cv::Mat& out) {
    cv::medianBlur(Q, work.median, 5);
    work.median.convertTo(work.log, depth, 1.0, logOffset);
    cv::log(work.log, work.log);
    cv::GaussianBlur(work.log, work.blur, cv::Size(0, 0), blurSigma);
    cv::subtract(work.log, work.blur, out);
}

inline cv::Mat illuminationNormalised(const cv::Mat& Q, double logOffset, double blurSigma, int depth) {
    NormaliseBuffers work;
    cv::Mat out;
    illuminationNormalised(Q, logOffset, blurSigma, depth, work, out);
    return out;
}

// Runs `main` on the calling thread and `side` on a thread of its own at the
// same time, and returns when both are done (one after the other when
// OpenCV has one thread, cv::setNumThreads(1), or no thread can be
// started). An exception of `main` is rethrown once `side` is not running
// (on one thread `side` has not run; on two, its own error is dropped); else
// one of `side` is rethrown. `side` must not
// call cv::parallel_for_: OpenCV runs a parallel_for_ that opens while
// another is open on any thread serially, so `main`'s DPS would lose its
// threads. (The normalisation's medianBlur, convertTo, log, GaussianBlur and
// subtract open none on panoramas in OpenCV 4.6: checked by a parallel_for_
// beside each of them in a loop, 20000 of 20000 split.)
template <class Main, class Side>
void besides(Main&& main, Side&& side) {
    if (cv::getNumThreads() < 2) {
        main();
        side();
        return;
    }
    std::future<void> done;
    try {
        done = std::async(std::launch::async, [&side] { side(); });
    } catch (const std::system_error&) {
        main();
        side();
        return;
    }
    main();  // when it throws, done's destructor waits for side
    done.get();
}

// The column sums of the fused detector's intensity evidences in one pass
// over CV_32FC1 images of one size: last = colsum |L - last|, and with a base (else
// null) base = colsum |L - base| and recent = colsum min(|L - base|,
// |L - last|); each 1xW CV_64F, new. Every column sums its rows in row
// order in double, as cv::reduce(REDUCE_SUM, CV_64F) of cv::absdiff (and
// cv::min) does, so the sums are those bit for bit.
inline void changeColumnSums(const cv::Mat& L, const cv::Mat& last, const cv::Mat* base, cv::Mat& sumLast,
                             cv::Mat& sumBase, cv::Mat& sumRecent) {
    const int W = L.cols;
    sumLast = cv::Mat::zeros(1, W, CV_64F);
    double* sl = sumLast.ptr<double>();
    double *sb = nullptr, *sr = nullptr;
    if (base) {
        sumBase = cv::Mat::zeros(1, W, CV_64F);
        sumRecent = cv::Mat::zeros(1, W, CV_64F);
        sb = sumBase.ptr<double>();
        sr = sumRecent.ptr<double>();
    }
    for (int y = 0; y < L.rows; ++y) {
        const float* x = L.ptr<float>(y);
        const float* l = last.ptr<float>(y);
        if (!base) {
            for (int c = 0; c < W; ++c) sl[c] += static_cast<double>(std::abs(l[c] - x[c]));
            continue;
        }
        const float* b = base->ptr<float>(y);
        for (int c = 0; c < W; ++c) {
            const float dl = std::abs(l[c] - x[c]), db = std::abs(b[c] - x[c]);
            sl[c] += static_cast<double>(dl);
            sb[c] += static_cast<double>(db);
            sr[c] += static_cast<double>(std::min(db, dl));
        }
    }
}

// A panorama of a deciding detector: single-channel CV_8U.
inline void checkPanorama8U(const cv::Mat& P, const char* name) {
    checkOneChannelImage(P, name);
    if (P.depth() != CV_8U)
        DPSYM_FAIL(cv::Error::StsUnsupportedFormat, "%s must be 8-bit (CV_8U), got depth %d", name, P.depth());
}

// A frame of a stream whose frames are `stream` (empty: the first frame),
// wide enough for roi_width and smoothing.
inline void checkStreamFrame(const cv::Mat& P, cv::Size stream, const DecisionParams& p) {
    if (!stream.empty() && P.size() != stream)
        DPSYM_FAIL(cv::Error::StsUnmatchedSizes,
                   "panorama is %dx%d, the stream's frames are %dx%d (reset() starts a new stream)", P.cols, P.rows,
                   stream.width, stream.height);
    if (p.roiWidth > P.cols)
        DPSYM_FAIL(cv::Error::StsOutOfRange, "roi_width must be at most the panorama width %d, got %d", P.cols,
                   p.roiWidth);
    if (2 * p.smoothing + 1 > P.cols)
        DPSYM_FAIL(cv::Error::StsOutOfRange, "smoothing must be at most %d for a panorama of width %d, got %d",
                   (P.cols - 1) / 2, P.cols, p.smoothing);
}

// What the calibrated detectors share besides their evidences
// (docs/decision.md): the reference and its null evidences, the calibrated
// Evidence objects, the confirmation mask and the holdoff of the still-frame
// adaptation; decideOne is the whole single-evidence rule. One per stream.
class CalibratedDecision {
public:
    explicit CalibratedDecision(int evidences = 1) : nulls_(evidences), evidences_(evidences) {}

    // Counts a frame against the reference: true while it belongs to it.
    // `e` holds the frame's evidences (empty for the first frame, which has
    // none); they become null evidences, and after the reference's last
    // frame every Evidence is calibrated from them.
    bool reference(const std::vector<cv::Mat>& e, const DecisionParams& p) {
        if (seen_ >= p.referenceFrames) return false;
        ++seen_;
        for (size_t m = 0; m < e.size(); ++m) nulls_[m].push_back(e[m]);
        if (seen_ == p.referenceFrames)
            for (size_t m = 0; m < nulls_.size(); ++m) {
                evidences_[m].calibrate(nulls_[m], p.noiseFloor, p.window);
                nulls_[m].clear();
            }
        return true;
    }
    Evidence& evidence(int m) { return evidences_[m]; }

    // score and error = z, the ROIs those of z (motionRoi, motionRois).
    static void setScore(const cv::Mat& z, const DecisionParams& p, MotionResult& r) {
        r.error = z;
        r.score = z;
        r.roi = motionRoi(z, p.roiWidth, 0);
        r.rois = p.peaks > 1 ? motionRois(z, p.roiWidth, p.peaks, p.peakSeparation) : std::vector<MotionRoi>{r.roi};
    }

    // Confirmation: with p.confirm, this frame's mask is the columns c with
    // (log z(c) - mu) / sigma > k, and a raw detection stands only when the
    // mask of the compared frame `lag` frames earlier has a column within
    // confirm_radius of `centre` (circular); without it, raw.
    bool confirmed(bool raw, const cv::Mat& z, double mu, double sigma, double k, int centre,
                   const DecisionParams& p, int lag = 1) {
        if (!p.confirm) return raw;
        const int W = z.cols;
        const double* zc = z.ptr<double>();
        std::vector<char> mask(W);
        for (int c = 0; c < W; ++c) mask[c] = (std::log(std::max(zc[c], 1e-300)) - mu) / sigma > k;
        bool detected = raw;
        if (raw) {
            bool near = false;
            if (static_cast<int>(pastMasks_.size()) == lag)
                for (int c = 0; c < W && !near; ++c) {
                    const int dist = std::abs(c - centre);
                    near = pastMasks_.front()[c] && std::min(dist, W - dist) <= p.confirmRadius;
                }
            detected = near;
        }
        pastMasks_.push_back(std::move(mask));
        while (static_cast<int>(pastMasks_.size()) > lag) pastMasks_.pop_front();
        return detected;
    }

    // The holdoff: hold = holdoff on a frame that is not still, else
    // max(hold - 1, 0); true when the evidences adapt on this frame.
    bool adapts(bool still, const DecisionParams& p) {
        hold_ = still ? std::max(hold_ - 1, 0) : p.holdoff;
        return still && hold_ == 0 && p.adaptRate > 0;
    }

    // The single-evidence rule (docs/decision.md, "Single-evidence
    // detectors") on a compared frame's evidence e: score, ROIs, level,
    // detected; adapts evidence 0 on a still frame.
    void decideOne(const cv::Mat& e, const DecisionParams& p, MotionResult& r) {
        Evidence& ev = evidences_[0];
        const cv::Mat z = ev.normalise(e);
        setScore(z, p, r);
        const double x = logOfMax(z.ptr<double>(), z.cols);
        double mu, sigma, k;
        ev.stats(p.sigmaFloor, p.falseAlarmRate, mu, sigma, k);
        const double level = (x - mu) / sigma;
        r.level = level;
        r.detected = confirmed(level > k, z, mu, sigma, k, r.roi.center, p);
        if (adapts(!(level > k), p)) ev.adapt(e, x, p.adaptRate, p.noiseFloor, p.window);
    }

    int referenceCount() const { return seen_; }
    void reset() { *this = CalibratedDecision(static_cast<int>(evidences_.size())); }

private:
    int seen_ = 0, hold_ = 0;
    std::vector<std::vector<cv::Mat>> nulls_;
    std::vector<Evidence> evidences_;
    std::deque<std::vector<char>> pastMasks_;  // the last lag compared frames' masks, oldest first
};

// One rule of the fused detector (docs/decision.md): its lag, its two
// calibrated evidences (0: intensity, 1: structure), its confirmation masks.
struct FusedRule {
    int lag = 1;
    CalibratedDecision decision{2};
    // this frame's evidences (eRecent: the ROI's, lag > 1) and, compared, its outcome
    cv::Mat eI, eS, eRecent;
    cv::Mat zS;  // the normalised structure evidence (decide), reused when the rule adapts
    double xI = 0, level = 0;
    bool detected = false, still = true;
    MotionResult out;  // error, score, roi, rois
};

class FusedMotionDetectorImpl final : public FusedMotionDetector {
public:
    FusedMotionDetectorImpl(const PipelineParams& pipeline, const FusedMotionParams& fused)
        : pipelineParams_(pipeline), p_(fused) {
        pipelineParams_.validate();
        p_.validate();
        pipeline_ = SignaturePipeline::create(pipelineParams_);
        reset();
    }

    MotionResult apply(cv::InputArray panorama, cv::InputArray plain) override {
        const cv::Mat P = panorama.getMat();
        checkPanorama8U(P, "panorama");
        cv::Mat Q = plain.empty() ? P : plain.getMat();
        checkPanorama8U(Q, "plain panorama");
        checkSameImageSize(P, Q, "panorama", "plain panorama");
        checkStreamFrame(P, size_, p_);

        MotionResult r;
        // S and L go into the spare buffers (the images the oldest frame held); they join pastS_ and pastL_
        // once nothing can fail; L is made beside S (the normalisation is single-threaded OpenCV calls: they
        // fill the cores the pipeline leaves idle)
        cv::Mat& S = spareS_;
        cv::Mat& L = spareL_;
        besides([&] { pipeline_->compute(P, r.signature, S); },
                [&] { illuminationNormalised(Q, p_.logOffset, p_.blurSigma, CV_32F, normalise_, L); });
        r.noise = pipeline_->getLastStats().noise;
        r.threshold = pipeline_->getLastStats().threshold;
        // each rule compares with the frame its lag earlier, or the stream's first while there are fewer
        const bool first = pastL_.empty();
        const int kept = static_cast<int>(pastL_.size());
        for (FusedRule& rule : rules_) {
            // new buffers: the last frame's evidences may be held as null evidences or by adaptation
            rule.eI = cv::Mat();
            rule.eS = cv::Mat();
            rule.eRecent = cv::Mat();
        }
        if (!first) {
            // the intensity evidences of every rule in one pass: the frame-to-frame rule's base is the last
            // frame; the lag rule's (rules_[1]) the frame lag earlier, or the stream's first
            const cv::Mat& last = pastL_.back();
            const bool lagRule = rules_.size() > 1;
            const int bLag = lagRule ? std::max(kept - rules_[1].lag, 0) : 0;
            cv::Mat sumLast, sumBase, sumRecent;
            changeColumnSums(L, last, lagRule ? &pastL_[bLag] : nullptr, sumLast, sumBase, sumRecent);
            smoothError(sumLast, rules_[0].eI, p_.smoothing, "smoothing");
            if (lagRule) {
                smoothError(sumBase, rules_[1].eI, p_.smoothing, "smoothing");
                smoothError(sumRecent, rules_[1].eRecent, p_.smoothing, "smoothing");
            }
            int sameBase = -1;  // the rule whose structure evidence came from the same base frame
            for (size_t m = 0; m < rules_.size(); ++m) {
                FusedRule& rule = rules_[m];
                const int b = std::max(kept - rule.lag, 0);
                if (sameBase >= 0 && std::max(kept - rules_[sameBase].lag, 0) == b) {
                    rule.eS = rules_[sameBase].eS.clone();
                    continue;
                }
                cv::Mat s;
                symmetryDifference(pastS_[b], S, s);
                smoothError(s, rule.eS, p_.smoothing, "smoothing");
                sameBase = static_cast<int>(m);
            }
        }
        size_ = P.size();
        remember(pastL_, spareL_);
        remember(pastS_, spareS_);
        bool reference = false;
        for (FusedRule& rule : rules_)
            reference = rule.decision.reference(first ? std::vector<cv::Mat>{} : std::vector<cv::Mat>{rule.eI, rule.eS},
                                                p_);
        if (reference) {
            r.isReference = true;
            return r;
        }
        for (FusedRule& rule : rules_) decide(rule);
        // detected when a rule detects; the result is the detecting rule's with the higher level (none
        // detecting: the higher level); adapted only when every rule is still
        const FusedRule* best = nullptr;
        bool still = true;
        for (const FusedRule& rule : rules_) {
            still = still && rule.still;
            if (!best || std::make_pair(rule.detected, rule.level) > std::make_pair(best->detected, best->level))
                best = &rule;
        }
        r.error = best->out.error;
        r.score = best->out.score;
        r.roi = best->out.roi;
        r.rois = best->out.rois;
        r.detected = best->detected;
        r.level = best->level;
        for (FusedRule& rule : rules_)
            if (rule.decision.adapts(still, p_)) {
                rule.decision.evidence(0).adapt(rule.eI, rule.xI, p_.adaptRate, p_.noiseFloor, p_.window);
                rule.decision.evidence(1).adapt(rule.eS, logOfMax(rule.zS.ptr<double>(), rule.zS.cols), p_.adaptRate,
                                                p_.noiseFloor, p_.window);
            }
        return r;
    }

    void reset() override {
        rules_.assign(p_.lag > 1 ? 2 : 1, FusedRule());
        rules_.back().lag = p_.lag;
        pastL_.clear();
        pastS_.clear();
        size_ = cv::Size();
    }
    int getReferenceCount() const override { return rules_.front().decision.referenceCount(); }
    PipelineParams getPipelineParams() const override { return pipelineParams_; }
    FusedMotionParams getFusedParams() const override { return p_; }
    cv::String getDefaultName() const override { return "dpsym.FusedMotionDetector"; }

private:
    // one rule on a compared frame: levels, raw, confirmation, stillness (docs/decision.md)
    void decide(FusedRule& rule) const {
        Evidence &I = rule.decision.evidence(0), &Sv = rule.decision.evidence(1);
        const cv::Mat zI = I.normalise(rule.eI);
        const cv::Mat& zS = rule.zS = Sv.normalise(rule.eS);
        const int W = zI.cols;
        const double* zs = zS.ptr<double>();
        CalibratedDecision::setScore(rule.lag > 1 ? I.normalise(rule.eRecent) : zI, p_, rule.out);
        rule.out.error = zI;
        rule.xI = logOfMax(zI.ptr<double>(), W);
        double xS = -std::numeric_limits<double>::infinity();
        for (int d = 0; d < p_.roiWidth; ++d) xS = std::max(xS, zs[(rule.out.roi.start + d) % W]);
        xS = std::log(std::max(xS, 1e-300));
        double muI, sdI, kI, muS, sdS, kS;
        I.stats(p_.sigmaFloor, p_.falseAlarmRate, muI, sdI, kI);
        Sv.stats(p_.structureSigmaFloor, p_.falseAlarmRate, muS, sdS, kS);
        const double levelI = (rule.xI - muI) / sdI, levelS = (xS - muS) / sdS;
        const bool raw = levelI > kI && levelS > kS;
        rule.detected = rule.decision.confirmed(raw, zI, muI, sdI, kI, rule.out.roi.center, p_, rule.lag);
        rule.level = std::min(levelI, levelS);
        // still: neither evidence above its bound (a person whose structure change is weak must not be absorbed)
        rule.still = !(levelI > kI) && !(levelS > kS);
    }
    // The spare buffer joins `past` (the last lag frames'); the image that
    // leaves it becomes the spare, written over by the next frame (nothing
    // else holds it).
    void remember(std::deque<cv::Mat>& past, cv::Mat& spare) const {
        past.push_back(spare);
        spare = cv::Mat();
        while (static_cast<int>(past.size()) > p_.lag) {
            spare = past.front();
            past.pop_front();
        }
    }

    PipelineParams pipelineParams_;
    FusedMotionParams p_;
    cv::Ptr<SignaturePipeline> pipeline_;
    std::vector<FusedRule> rules_;    // lag 1, and lag p_.lag when above 1
    // The last lag frames' L = log(median5(Q) + log_offset) - GaussianBlur(L,
    // blur_sigma) (CV_32F) and S, oldest first; this frame's go into the
    // spares. The lag rule's eRecent is smooth(colsum min(|L - base|,
    // |L - last|)): where the frame differs from both the base and the last
    // frame (where the mover is now, not where it was lag frames ago).
    std::deque<cv::Mat> pastL_, pastS_;
    cv::Mat spareL_, spareS_;
    NormaliseBuffers normalise_;  // work images of L
    cv::Size size_;
};

}  // namespace detail

inline cv::Ptr<FusedMotionDetector> FusedMotionDetector::create(const PipelineParams& pipeline,
                                                               const FusedMotionParams& fused) {
    return cv::makePtr<detail::FusedMotionDetectorImpl>(pipeline, fused);
}

}  // namespace dpsym

#endif
