// Bodies of localisation.hpp: the place descriptor and the place map.
#ifndef DPSYM_DETAIL_LOCALISATION_IMPL_HPP
#define DPSYM_DETAIL_LOCALISATION_IMPL_HPP

#include <algorithm>
#include <climits>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>

#include "errors.hpp"
#include "fp.hpp"
#include "names.hpp"
#include "storage.hpp"

namespace dpsym {

namespace detail {

// The layout of a map file: 1, "localisation" and "places"; 2 (dpsym 0.x,
// issue 23) also "settings" (MapSettings), when the map has them.
constexpr int kPlaceMapFormat = 2;
constexpr size_t kMaxPlaceMapBytes = size_t(4) << 30;  // 4 GiB: a map file is data, larger than a parameter file

// The largest magnitude of a fourier descriptor's values: its DFT sums W of
// them and its score sums 2 B K magnitudes, all finite up to 1e150 (a grey
// level, even float32's largest, is far below). The correlation descriptors
// take any finite values (normalisedDescriptor scales them first).
constexpr double kMaxFourierValue = 1e150;

// rows: descriptorRows of the map's parameters, bands theirs
inline void checkDescriptor(const cv::Mat& d, int rows, int bands, int width, const char* name, bool fourier = false) {
    if (d.empty()) DPSYM_FAIL(cv::Error::StsBadArg, "%s is empty: expected a %d x W CV_64F matrix", name, rows);
    if (d.type() != CV_64FC1)
        DPSYM_FAIL(cv::Error::StsUnsupportedFormat, "%s has type %s: expected CV_64FC1 (float64)", name,
                   cv::typeToString(d.type()).c_str());
    if (d.dims != 2 || d.rows != rows)
        DPSYM_FAIL(cv::Error::StsBadSize, "%s has %d rows: this map's descriptors have %s = %d rows", name, d.rows,
                   rows == bands ? "bands" : rows == 2 * bands ? "2 x bands (multi)" : "3 x bands (multi, both cues)",
                   rows);
    if (width > 0 && d.cols != width)
        DPSYM_FAIL(cv::Error::StsUnmatchedSizes, "%s has width %d: this map's places have width %d", name, d.cols,
                   width);
    if (d.cols < 3) DPSYM_FAIL(cv::Error::StsBadSize, "%s has width %d: expected at least 3 columns", name, d.cols);
    for (int r = 0; r < d.rows; ++r) {
        const double* p = d.ptr<double>(r);
        for (int x = 0; x < d.cols; ++x)
            if (!std::isfinite(p[x]))
                DPSYM_FAIL(cv::Error::StsBadArg, "%s has a NaN or infinite value at row %d, column %d", name, r, x);
            else if (fourier && std::abs(p[x]) > kMaxFourierValue)
                DPSYM_FAIL(cv::Error::StsOutOfRange, "%s has the value %g at row %d, column %d: a fourier "
                           "descriptor's values must be in [-%g, %g]", name, p[x], r, x, kMaxFourierValue,
                           kMaxFourierValue);
    }
}

// A place label is what comes back from a map file in YAML, XML and JSON
// alike (docs/localisation.md): valid UTF-8 of at most kMaxLabelBytes (OpenCV
// refuses a string of more than 4096 bytes, escapes included), no control
// characters (NUL, tab, line breaks), no space at either end (YAML drops a
// trailing one) and not the same quote (" or ') as first and last character
// (OpenCV's writers take such a string for one already quoted). Anything else
// round-trips, quotes elsewhere, brackets, colons, '#', '&' and backslashes included.
constexpr size_t kMaxLabelBytes = 1024;

// The index of the first byte of `s` that is not part of valid UTF-8
// (overlong forms, UTF-16 surrogates and code points above U+10FFFF are not), else npos.
inline size_t invalidUtf8(const std::string& s) {
    const size_t n = s.size();
    for (size_t i = 0; i < n;) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        if (c < 0x80) {
            ++i;
            continue;
        }
        const int len = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3 : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
        if (len == 0 || i + len > n) return i;
        unsigned cp = c & (len == 2 ? 0x1f : len == 3 ? 0x0f : 0x07);
        for (int k = 1; k < len; ++k) {
            const unsigned char d = static_cast<unsigned char>(s[i + k]);
            if ((d & 0xc0) != 0x80) return i;
            cp = (cp << 6) | (d & 0x3f);
        }
        if ((len == 3 && (cp < 0x800 || (cp >= 0xd800 && cp <= 0xdfff))) || (len == 4 && (cp < 0x10000 || cp > 0x10ffff)))
            return i;
        i += len;
    }
    return std::string::npos;
}

inline void checkLabel(const std::string& label) {
    const std::string shown = printable(label, 40);
    if (label.size() > kMaxLabelBytes)
        DPSYM_FAIL(cv::Error::StsBadArg, "label '%s' is %zu bytes long: a label is at most %zu bytes", shown.c_str(),
                   label.size(), kMaxLabelBytes);
    for (size_t i = 0; i < label.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(label[i]);
        if (c < 0x20 || c == 0x7f)
            DPSYM_FAIL(cv::Error::StsBadArg, "label '%s' holds the control character 0x%02x at byte %zu: a label is "
                       "one line of text", shown.c_str(), c, i);
    }
    const size_t bad = invalidUtf8(label);
    if (bad != std::string::npos)
        DPSYM_FAIL(cv::Error::StsBadArg, "label '%s' is not valid UTF-8 (at byte %zu)", shown.c_str(), bad);
    if (!label.empty() && (label.front() == ' ' || label.back() == ' '))
        DPSYM_FAIL(cv::Error::StsBadArg, "label '%s' must not start or end with a space (a map file would drop it)",
                   shown.c_str());
    if (!label.empty() && (label.front() == '"' || label.front() == '\'') && label.back() == label.front())
        DPSYM_FAIL(cv::Error::StsBadArg, "label '%s' must not start and end with the same quote (%c): a map file "
                   "would read it back changed", shown.c_str(), label.front());
}

inline double positiveZero(double v) { return v == 0 ? 0.0 : v; }

// x wrapped into [-W/2, W/2).
inline double wrapShift(double x, int W) {
    const double half = W / 2.0;
    double s = std::fmod(x + half, static_cast<double>(W));
    if (s < 0) s += W;
    return s - half;
}

inline double headingOf(double shift, int W) {
    const double h = -shift * 360.0 / W;
    double s = std::fmod(h + 180.0, 360.0);
    if (s < 0) s += 360.0;
    return s - 180.0;
}

// Zero mean per row, then unit Frobenius norm (all zero stays zero). A
// descriptor whose largest magnitude is outside [2^-400, 2^400] (where the
// sum of squares could overflow or underflow) is first scaled by the power
// of two 2^-e that brings it into [0.5, 1), which is exact (short of
// subnormal values): any finite descriptor normalises to what its scaled
// copy does (a descriptor times 1e300 or 1e-300 scores as the descriptor
// itself, where the squares gave infinity or 0 and the score 0).
inline cv::Mat normalisedDescriptor(const cv::Mat& d) {
    double largest = 0;
    for (int r = 0; r < d.rows; ++r) {
        const double* p = d.ptr<double>(r);
        for (int x = 0; x < d.cols; ++x) largest = std::max(largest, std::abs(p[x]));
    }
    int e = 0;
    if (largest > 0 && (largest < std::ldexp(1.0, -400) || largest > std::ldexp(1.0, 400))) std::frexp(largest, &e);
    cv::Mat scaled(d.size(), CV_64F);
    for (int r = 0; r < d.rows; ++r) {
        const double* p = d.ptr<double>(r);
        double* o = scaled.ptr<double>(r);
        for (int x = 0; x < d.cols; ++x) o[x] = std::ldexp(p[x], -e);
    }
    cv::Mat out(d.size(), CV_64F);
    for (int r = 0; r < d.rows; ++r) {
        const double* p = scaled.ptr<double>(r);
        double sum = 0;
        for (int x = 0; x < d.cols; ++x) sum += p[x];
        const double mean = sum / d.cols;
        double* o = out.ptr<double>(r);
        for (int x = 0; x < d.cols; ++x) o[x] = p[x] - mean;
    }
    double ss = 0;
    for (int r = 0; r < out.rows; ++r) {
        const double* o = out.ptr<double>(r);
        for (int x = 0; x < out.cols; ++x) ss += rounded(o[x] * o[x]);
    }
    if (ss > 0) out /= std::sqrt(ss);
    return out;
}

// The coarse ranking compares the magnitudes of the coefficients 0..F
// (F = min(W/2, kCoarseCoefficients)) and bounds the rest by their norms.
constexpr int kCoarseCoefficients = 32;
// Descriptors of several rows: the coarse ranking keeps this many times
// `candidates` places, ranked again by phaseBound.
constexpr int kPhaseShortlist = 4;

inline int coarseCoefficients(int W) { return std::min(W / 2, kCoarseCoefficients); }
inline int coarseLength(int W) { return coarseCoefficients(W) + 2; }  // per band: F+1 magnitudes, 1 tail norm

// One band's coarse row from its CCS-packed spectrum: w_k |A_k| for k = 0..F
// with w_k = sqrt(2) for the coefficients that stand for a conjugate pair
// (1 for k = 0 and k = W/2), then sqrt(sum over k > F of w_k^2 |A_k|^2). The
// dot product of two such rows is sum_{k<=F} w_k^2 |A_k||B_k| plus the
// product of the tail norms, which is >= the tail's sum of w_k^2 |A_k||B_k|
// (Cauchy-Schwarz): a bound of W times the correlation at every shift.
inline void coarseRow(const double* ccs, int W, float* out) {
    const int half = W / 2, F = coarseCoefficients(W);
    const double root2 = std::sqrt(2.0);
    double tail = 0;
    for (int k = 0; k <= half; ++k) {
        double m;
        if (k == 0) {
            m = std::abs(ccs[0]);
        } else if (2 * k == W) {
            m = std::abs(ccs[W - 1]);
        } else {
            m = root2 * std::hypot(ccs[2 * k - 1], ccs[2 * k]);
        }
        if (k <= F) {
            out[k] = static_cast<float>(m);
        } else {
            tail += rounded(m * m);
        }
    }
    out[F + 1] = static_cast<float>(std::sqrt(tail));
}

// The dot product of two float rows of n values: 16 partial sums (lane j of
// accumulator a takes the terms i = 16 m + 4 a + j, in order of m), added as
// (s0 + s1) + (s2 + s3) and then across the lanes, then the last n mod 16
// terms in order. Every product is rounded before its addition
// (roundedInPlace): the same bits whatever the compiler fuses.
inline float coarseDot(const float* a, const float* b, int n) {
    int i = 0;
    cv::v_float32x4 s[4] = {cv::v_setzero_f32(), cv::v_setzero_f32(), cv::v_setzero_f32(), cv::v_setzero_f32()};
    for (; i + 16 <= n; i += 16)
        for (int j = 0; j < 4; ++j) {
            cv::v_float32x4 p = cv::v_load(a + i + 4 * j) * cv::v_load(b + i + 4 * j);
            roundedInPlace(p.val);
            s[j] = s[j] + p;
        }
    float lanes[4];
    cv::v_store(lanes, (s[0] + s[1]) + (s[2] + s[3]));
    float out = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
    for (; i < n; ++i) {
        float p = a[i] * b[i];
        roundedInPlace(p);
        out += p;
    }
    return out;
}

// The coarse bound of every place: out[i] = coarseDot(row i of `coarse`, q),
// on OpenCV's threads when the rows are large enough to pay for them (a map
// of 10000 places of 48 rows holds 65 MB of coarse rows; reading them is the
// query's time). Each place's value does not depend on the split.
constexpr double kCoarseParallelValues = 1 << 20;  // 4 MB of coarse rows and more: across threads
constexpr double kCorrelateParallelValues = 1 << 16;  // candidates' spectra: 0.5 MB and more across threads
inline void coarseBounds(const cv::Mat& coarse, const float* q, float* out) {
    const int n = coarse.cols, N = coarse.rows;
    auto run = [&](const cv::Range& r) {
        for (int i = r.start; i < r.end; ++i) out[i] = coarseDot(coarse.ptr<float>(i), q, n);
    };
    const double values = static_cast<double>(n) * N;
    if (values < kCoarseParallelValues) run(cv::Range(0, N));
    else cv::parallel_for_(cv::Range(0, N), run, std::max(1.0, values / (1 << 16)));
}

// The phase-aware bound of W times the correlation at every shift, of a
// query and a place of B rows (CCS-packed spectra of their normalised rows,
// the coarse rows of coarseRow beside them): for k = 0..F, w_k^2 |sum over
// the rows of Q_k conj(P_k)| (the shift is common to the rows, so their
// products add before the magnitude), plus the rows' products of the tail
// norms. At most the magnitude bound (the dot product of the coarse rows:
// |sum_r| <= sum_r | |), equal to it for one row; up to float rounding of
// the tails, at least W times the best correlation.
inline double phaseBound(const double* q, size_t qstep, const double* p, size_t pstep, int B, int W, const float* qc,
                         const float* pc) {
    const int half = W / 2, F = coarseCoefficients(W), L = coarseLength(W);
    double out = 0;
    for (int k = 0; k <= F && k <= half; ++k) {
        if (k == 0 || 2 * k == W) {
            const int at = k == 0 ? 0 : W - 1;
            double re = 0;
            for (int r = 0; r < B; ++r) re += rounded(q[r * qstep + at] * p[r * pstep + at]);
            out += std::abs(re);
        } else {
            double re = 0, im = 0;
            for (int r = 0; r < B; ++r) {
                const double* a = q + r * qstep + 2 * k - 1;
                const double* b = p + r * pstep + 2 * k - 1;
                re += rounded(a[0] * b[0]) + rounded(a[1] * b[1]);
                im += rounded(a[1] * b[0]) - rounded(a[0] * b[1]);
            }
            out += 2 * std::hypot(re, im);
        }
    }
    for (int r = 0; r < B; ++r) out += double(qc[r * L + F + 1]) * double(pc[r * L + F + 1]);
    return out;
}

// Validates a map's settings read from a file, each node's message prefixed
// with its path in the file ("settings.pipeline.symmetry.threshold must be ...").
struct NamedValidateVisit {
    std::string prefix;
    template <class T, class... Rest>
    void operator()(const T& v, const FieldName& n, Rest&&...) const {
        if constexpr (HasFields<T>::value) {
            try {
                v.validate();
            } catch (const cv::Exception& e) {
                cv::error(e.code, prefix + n.key() + "." + e.err, e.func.c_str(), e.file.c_str(), e.line);
            }
        }
    }
};

inline void validateSettings(const MapSettings& s) {
    // the innermost nodes first, so that a message names the node that holds the value
    MapFrontEndParams::fields(s.frontEnd, NamedValidateVisit{"settings.front_end."});
    PipelineParams::fields(s.pipeline, NamedValidateVisit{"settings.pipeline."});
    MapSettings::fields(s, NamedValidateVisit{"settings."});
    try {
        s.validate();
    } catch (const cv::Exception& e) {
        cv::error(e.code, "settings." + e.err, e.func.c_str(), e.file.c_str(), e.line);
    }
}

struct RankedPlace {
    int index;
    double score, shift;
};

inline bool betterPlace(const RankedPlace& a, const RankedPlace& b) {
    return a.score > b.score || (a.score == b.score && a.index < b.index);
}

class PlaceMapImpl final : public PlaceMap {
public:
    PlaceMapImpl(const LocalisationParams& p, const std::optional<MapSettings>& settings)
        : p_(p), rows_(descriptorRows(p)) {
        p_.validate();
        setSettings(settings);
    }

    int add(cv::InputArray descriptor, const std::string& label, const std::optional<PlacePose>& poseIn) override {
        cv::Mat d = descriptor.getMat();
        checkDescriptor(d, rows_, p_.bands, W_, "descriptor", fourier());
        const int W = d.cols;
        if (p_.descriptor == PlaceDescriptor::Fourier && p_.fourierCoefficients > W / 2 + 1)
            DPSYM_FAIL(cv::Error::StsOutOfRange,
                       "fourier_coefficients must be <= W/2+1 = %d for descriptors of width %d, got %d", W / 2 + 1,
                       W, p_.fourierCoefficients);
        checkLabel(label);
        std::optional<PlacePose> pose = poseIn;
        if (pose) {
            checkFinite(pose->x, "pose x");
            checkFinite(pose->y, "pose y");
            checkFinite(pose->heading, "pose heading");
        }
        // -0 is kept as 0: a map file holds both as 0 (OpenCV writes an integral
        // double as "%d."), so that a saved map loads back bit for bit
        if (pose) pose = PlacePose{positiveZero(pose->x), positiveZero(pose->y), positiveZero(pose->heading)};
        bool negativeZero = false;
        for (int r = 0; r < d.rows && !negativeZero; ++r)
            for (int x = 0; x < d.cols; ++x)
                if (d.at<double>(r, x) == 0 && std::signbit(d.at<double>(r, x))) negativeZero = true;
        if (negativeZero) {
            d = d.clone();
            for (int r = 0; r < d.rows; ++r)
                for (int x = 0; x < d.cols; ++x) d.at<double>(r, x) = positiveZero(d.at<double>(r, x));
        }
        // everything checked: from here on nothing throws short of memory
        W_ = W;
        raw_.push_back(cv::Mat(d));
        if (fourier()) {
            cv::Mat F;
            cv::dft(d, F, cv::DFT_ROWS | cv::DFT_COMPLEX_OUTPUT);
            cv::Mat mags(1, p_.bands * p_.fourierCoefficients, CV_64F), first(1, 2 * p_.bands, CV_64F);
            for (int b = 0; b < p_.bands; ++b) {
                const cv::Vec2d* f = F.ptr<cv::Vec2d>(b);
                for (int k = 0; k < p_.fourierCoefficients; ++k)
                    mags.at<double>(b * p_.fourierCoefficients + k) = std::hypot(f[k][0], f[k][1]);
                first.at<double>(2 * b) = f[1][0];
                first.at<double>(2 * b + 1) = f[1][1];
            }
            coarse64_.push_back(mags);
            first_.push_back(first);
        } else {
            cv::Mat spec;
            cv::dft(normalisedDescriptor(d), spec, cv::DFT_ROWS);  // CCS-packed
            spectra_.push_back(spec);
            const int L = coarseLength(W);
            cv::Mat mags(1, rows_ * L, CV_32F);
            for (int b = 0; b < rows_; ++b) coarseRow(spec.ptr<double>(b), W, mags.ptr<float>() + b * L);
            coarse_.push_back(mags);
        }
        labels_.push_back(label);
        poses_.push_back(pose);
        return static_cast<int>(labels_.size()) - 1;
    }

    std::vector<PlaceMatch> locate(cv::InputArray descriptor, int k) const override {
        if (k < 1) DPSYM_FAIL(cv::Error::StsOutOfRange, "k must be >= 1, got %d", k);
        const cv::Mat q = checkedQuery(descriptor);
        const int N = size();
        std::vector<RankedPlace> ranked;
        if (fourier()) {
            ranked = fourierScores(q);
        } else {
            const cv::Mat qspec = querySpectrum(q);
            std::vector<int> cand(N);
            std::iota(cand.begin(), cand.end(), 0);
            if (p_.candidates > 0 && p_.candidates < N) {
                // coarse: a bound of W times the correlation at every shift (coarseRow)
                const int L = coarseLength(W_);
                cv::Mat qm(1, rows_ * L, CV_32F);
                for (int b = 0; b < rows_; ++b) coarseRow(qspec.ptr<double>(b), W_, qm.ptr<float>() + b * L);
                std::vector<float> bound(static_cast<size_t>(N));
                coarseBounds(coarse_, qm.ptr<float>(), bound.data());
                const float* pb = bound.data();
                // several rows: the best kPhaseShortlist x candidates by that bound, then the candidates of
                // largest phase-aware bound among them (phaseBound: tighter where the rows' phases disagree)
                const int shortlist = rows_ > 1 ? static_cast<int>(std::min<long long>(
                                                      N, static_cast<long long>(kPhaseShortlist) * p_.candidates))
                                                : p_.candidates;
                std::partial_sort(cand.begin(), cand.begin() + shortlist, cand.end(), [&](int a, int b) {
                    return pb[a] > pb[b] || (pb[a] == pb[b] && a < b);
                });
                cand.resize(shortlist);
                if (shortlist > p_.candidates) {
                    std::vector<std::pair<double, int>> pbound;  // (phase-aware bound, place) of the shortlist
                    pbound.reserve(cand.size());
                    for (int i : cand) {
                        const double b =
                            phaseBound(qspec.ptr<double>(), qspec.step1(), spectra_.ptr<double>(i * rows_),
                                       spectra_.step1(), rows_, W_, qm.ptr<float>(), coarse_.ptr<float>(i));
                        pbound.emplace_back(b, i);
                    }
                    std::partial_sort(pbound.begin(), pbound.begin() + p_.candidates, pbound.end(),
                                      [](const std::pair<double, int>& a, const std::pair<double, int>& b) {
                                          return a.first > b.first || (a.first == b.first && a.second < b.second);
                                      });
                    cand.resize(p_.candidates);
                    for (int j = 0; j < p_.candidates; ++j) cand[static_cast<size_t>(j)] = pbound[j].second;
                }
            }
            ranked = correlate(qspec, cand);
        }
        const int n = std::min<int>(k, static_cast<int>(ranked.size()));
        std::partial_sort(ranked.begin(), ranked.begin() + n, ranked.end(), betterPlace);
        std::vector<PlaceMatch> out(n);
        for (int i = 0; i < n; ++i) {
            const RankedPlace& r = ranked[i];
            out[i].index = r.index;
            out[i].label = labels_[r.index];
            out[i].score = r.score;
            out[i].shift = r.shift;
            out[i].heading = headingOf(r.shift, W_);
            out[i].pose = poses_[r.index];
        }
        return out;
    }

    void scores(cv::InputArray descriptor, cv::OutputArray score, cv::OutputArray shift) const override {
        const cv::Mat q = checkedQuery(descriptor);
        std::vector<RankedPlace> r;
        if (fourier()) {
            r = fourierScores(q);
        } else {
            std::vector<int> all(size());
            std::iota(all.begin(), all.end(), 0);
            r = correlate(querySpectrum(q), all);
        }
        cv::Mat s(1, size(), CV_64F), h(1, size(), CV_64F);
        for (const RankedPlace& p : r) {
            s.at<double>(p.index) = p.score;
            h.at<double>(p.index) = p.shift;
        }
        if (score.needed()) s.copyTo(score);
        if (shift.needed()) h.copyTo(shift);
    }

    int size() const override { return static_cast<int>(labels_.size()); }
    bool empty() const override { return labels_.empty(); }
    int width() const override { return W_; }
    std::string label(int index) const override { return labels_[checkedIndex(index)]; }
    std::optional<PlacePose> pose(int index) const override { return poses_[checkedIndex(index)]; }
    cv::Mat descriptor(int index) const override {
        const int i = checkedIndex(index);
        return raw_.rowRange(i * rows_, (i + 1) * rows_).clone();
    }
    LocalisationParams getParams() const override { return p_; }
    std::optional<MapSettings> getSettings() const override { return settings_; }
    void setSettings(const std::optional<MapSettings>& settings) override {
        if (settings) settings->validate();
        settings_ = settings;
    }

    void save(const std::string& path) const override {
        cv::FileStorage fs = openForWriting(path);
        fs << "dpsym_format" << kFormatVersion << "dpsym_params" << "PlaceMap" << "dpsym_map_format"
           << kPlaceMapFormat;
        fs << LocalisationParams::kNodeName << "{";
        p_.write(fs);
        fs << "}";
        if (settings_) writeNode(fs, MapSettings::kNodeName, *settings_);
        fs << "places" << "{" << "count" << size() << "width" << W_ << "labels" << "[";
        for (const std::string& l : labels_) cv::write(fs, cv::String(), l);  // `fs << l` would open a node at '[' or '{'
        fs << "]";
        cv::Mat poses(size(), 4, CV_64F, cv::Scalar(0));
        for (int i = 0; i < size(); ++i)
            if (poses_[i]) {
                double* p = poses.ptr<double>(i);
                p[0] = 1;
                p[1] = poses_[i]->x;
                p[2] = poses_[i]->y;
                p[3] = poses_[i]->heading;
            }
        if (size() > 0) fs << "poses" << poses << "descriptors" << raw_;
        fs << "}";
        writeStorageFile(path, fs.releaseAndGetString());
    }

private:
    bool fourier() const { return p_.descriptor == PlaceDescriptor::Fourier; }

    int checkedIndex(int i) const {
        if (i < 0 || i >= size())
            DPSYM_FAIL(cv::Error::StsOutOfRange, "index must be in [0, %d), got %d", size(), i);
        return i;
    }

    cv::Mat checkedQuery(cv::InputArray descriptor) const {
        if (empty()) DPSYM_FAIL(cv::Error::StsError, "the place map is empty: add a place before locate");
        const cv::Mat q = descriptor.getMat();
        checkDescriptor(q, rows_, p_.bands, W_, "descriptor", fourier());
        return q;
    }

    cv::Mat querySpectrum(const cv::Mat& q) const {
        cv::Mat spec;
        cv::dft(normalisedDescriptor(q), spec, cv::DFT_ROWS);
        return spec;
    }

    // The circular correlation of the query with each candidate (every band
    // summed in the frequency domain, one inverse DFT per candidate, batched),
    // its integer peak and the parabolic sub-column shift.
    std::vector<RankedPlace> correlate(const cv::Mat& qspec, const std::vector<int>& cand) const {
        const int B = rows_, W = W_;
        std::vector<RankedPlace> out;
        out.reserve(cand.size());
        const int block = 256;
        cv::Mat sums, corr;
        for (size_t c0 = 0; c0 < cand.size(); c0 += block) {
            const int n = static_cast<int>(std::min<size_t>(block, cand.size() - c0));
            sums.create(n, W, CV_64F);
            // the candidates' products summed over the rows, each row of `sums` on its own (several rows: on
            // OpenCV's threads, a 48-row place being 0.55 MB of spectra to read)
            auto products = [&](const cv::Range& r) {
                cv::Mat prod;
                for (int j = r.start; j < r.end; ++j) {
                    const int i = cand[c0 + j];
                    cv::mulSpectrums(qspec, spectra_.rowRange(i * B, (i + 1) * B), prod, cv::DFT_ROWS, true);
                    if (B == 1) {
                        prod.copyTo(sums.row(j));
                    } else {
                        cv::reduce(prod, sums.row(j), 0, cv::REDUCE_SUM, CV_64F);
                    }
                }
            };
            if (static_cast<double>(n) * B * W < kCorrelateParallelValues) products(cv::Range(0, n));
            else cv::parallel_for_(cv::Range(0, n), products);
            cv::dft(sums, corr, cv::DFT_INVERSE | cv::DFT_ROWS | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
            for (int j = 0; j < n; ++j) {
                const double* r = corr.ptr<double>(j);
                int d = 0;
                for (int x = 1; x < W; ++x)
                    if (r[x] > r[d]) d = x;
                const double a = r[(d + W - 1) % W], b = r[d], c = r[(d + 1) % W];
                const double den = a - 2.0 * b + c;
                const double delta = den < 0 ? 0.5 * (a - c) / den : 0.0;
                out.push_back({cand[c0 + j], b, wrapShift(d + delta, W)});
            }
        }
        return out;
    }

    // minus the L1 distance of the magnitudes / W; shift from the phase of
    // the first harmonic summed over the bands.
    std::vector<RankedPlace> fourierScores(const cv::Mat& q) const {
        const int B = p_.bands, K = p_.fourierCoefficients, W = W_;
        cv::Mat F;
        cv::dft(q, F, cv::DFT_ROWS | cv::DFT_COMPLEX_OUTPUT);
        std::vector<double> qm(B * K);
        for (int b = 0; b < B; ++b)
            for (int k = 0; k < K; ++k) qm[b * K + k] = std::hypot(F.at<cv::Vec2d>(b, k)[0], F.at<cv::Vec2d>(b, k)[1]);
        std::vector<RankedPlace> out(size());
        const double pi = 3.14159265358979323846;
        for (int i = 0; i < size(); ++i) {
            const double* m = coarse64_.ptr<double>(i);
            double l1 = 0;
            for (int j = 0; j < B * K; ++j) l1 += std::abs(qm[j] - m[j]);
            const double* f1 = first_.ptr<double>(i);
            double re = 0, im = 0;  // sum_b Q_b(1) conj(M_b(1))
            for (int b = 0; b < B; ++b) {
                const cv::Vec2d z = F.at<cv::Vec2d>(b, 1);
                re += rounded(z[0] * f1[2 * b]) + rounded(z[1] * f1[2 * b + 1]);
                im += rounded(z[1] * f1[2 * b]) - rounded(z[0] * f1[2 * b + 1]);
            }
            const double shift = (re == 0 && im == 0) ? 0.0 : -std::atan2(im, re) * W / (2 * pi);
            out[i] = {i, -l1 / W, wrapShift(shift, W)};
        }
        return out;
    }

    LocalisationParams p_;
    int rows_;  // descriptorRows(p_)
    std::optional<MapSettings> settings_;
    int W_ = 0;
    cv::Mat raw_;        // (N*B) x W: the descriptors as added
    cv::Mat spectra_;    // (N*B) x W: CCS spectra of the normalised descriptors (correlation)
    cv::Mat coarse_;     // N x B*(F+2) CV_32F: their coarse rows (correlation)
    cv::Mat coarse64_;   // N x B*K: DFT magnitudes (fourier)
    cv::Mat first_;      // N x 2B: the first harmonic per band (fourier)
    std::vector<std::string> labels_;
    std::vector<std::optional<PlacePose>> poses_;
};

}  // namespace detail

inline double shiftHeading(double shift, int width) {
    if (width < 1) DPSYM_FAIL(cv::Error::StsOutOfRange, "width must be >= 1, got %d", width);
    detail::checkFinite(shift, "shift");
    return detail::headingOf(shift, width);
}

inline void placeDescriptor(cv::InputArray image, cv::OutputArray descriptor, const LocalisationParams& params) {
    params.validate();
    if (params.descriptor == PlaceDescriptor::Multi)
        DPSYM_FAIL(cv::Error::StsBadArg, "the multi descriptor is made of S and the grey panorama: "
                   "placeDescriptor(symmetry, grey, descriptor, params)");
    const cv::Mat m = image.getMat();
    detail::checkOneChannelImage(m, "image");
    const int B = params.bands, R = m.rows;
    if (R < B)
        DPSYM_FAIL(cv::Error::StsBadSize, "image has %d rows: bands = %d needs at least as many rows", R, B);
    const bool means = params.descriptor == PlaceDescriptor::ColumnMeans || params.descriptor == PlaceDescriptor::Fourier;
    cv::Mat out(B, m.cols, CV_64F);
    for (int b = 0; b < B; ++b) {
        const int r0 = static_cast<int>(static_cast<long long>(b) * R / B);
        const int r1 = static_cast<int>(static_cast<long long>(b + 1) * R / B);
        cv::Mat row = out.row(b);
        cv::reduce(m.rowRange(r0, r1), row, 0, cv::REDUCE_SUM, CV_64F);
        if (means) {  // a true division (Mat / n multiplies by 1/n)
            double* v = row.ptr<double>();
            for (int x = 0; x < m.cols; ++x) v[x] /= (r1 - r0);
        }
    }
    out.copyTo(descriptor);
}

inline void placeDescriptor(cv::InputArray axes, cv::InputArray symmetry, cv::InputArray grey,
                            cv::OutputArray descriptor, const LocalisationParams& params) {
    params.validate();
    if (params.descriptor != PlaceDescriptor::Multi)
        DPSYM_FAIL(cv::Error::StsBadArg, "placeDescriptor(axes, symmetry, grey, ...) makes the multi descriptor: "
                   "the others take one image");
    const MultiCue cue = params.symmetryCue;
    const bool useH = cue != MultiCue::Symmetry, useS = cue != MultiCue::Axes;
    const cv::Mat H = axes.getMat(), S = symmetry.getMat(), G = grey.getMat();
    if (useH) detail::checkOneChannelImage(H, "axes");
    if (useS) detail::checkOneChannelImage(S, "symmetry");
    detail::checkOneChannelImage(G, "grey");
    for (const auto& [m, name] : {std::pair<const cv::Mat*, const char*>{useH ? &H : nullptr, "axes"},
                                  {useS ? &S : nullptr, "symmetry"}})
        if (m && m->size() != G.size())
            DPSYM_FAIL(cv::Error::StsUnmatchedSizes, "%s is %dx%d and grey %dx%d: the same panorama's, the same size",
                       name, m->cols, m->rows, G.cols, G.rows);
    LocalisationParams one = params;
    one.descriptor = PlaceDescriptor::Symmetry;  // column sums of the bands, of H as of S
    std::vector<std::pair<cv::Mat, double>> cues;  // each cue's bands and its share of the score
    const double w = params.symmetryWeight, a = params.axesShare;
    if (useH) {
        cues.emplace_back();
        placeDescriptor(H, cues.back().first, one);
        cues.back().second = cue == MultiCue::Both ? w * a : w;
    }
    if (useS) {
        cues.emplace_back();
        placeDescriptor(S, cues.back().first, one);
        cues.back().second = cue == MultiCue::Both ? w * (1 - a) : w;
    }
    one.descriptor = PlaceDescriptor::ColumnMeans;
    cues.emplace_back();
    placeDescriptor(G, cues.back().first, one);
    cues.back().second = 1 - w;
    const int B = params.bands, W = G.cols;
    cv::Mat out(descriptorRows(params), W, CV_64F);
    int r = 0;
    for (const auto& [bands, share] : cues) {
        const double gain = std::sqrt(share / B);
        for (int b = 0; b < B; ++b, ++r) {
            const cv::Mat row = detail::normalisedDescriptor(bands.row(b));  // zero mean, norm 1
            double* o = out.ptr<double>(r);
            const double* q = row.ptr<double>();
            for (int x = 0; x < W; ++x) o[x] = q[x] * gain;
        }
    }
    out.copyTo(descriptor);
}

inline void placeDescriptor(cv::InputArray symmetry, cv::InputArray grey, cv::OutputArray descriptor,
                            const LocalisationParams& params) {
    params.validate();
    if (params.descriptor != PlaceDescriptor::Multi)
        DPSYM_FAIL(cv::Error::StsBadArg, "placeDescriptor(symmetry, grey, ...) makes the multi descriptor: the "
                   "others take one image");
    if (params.symmetryCue == MultiCue::Both)
        DPSYM_FAIL(cv::Error::StsBadArg, "symmetry_cue both takes H and S: placeDescriptor(axes, symmetry, grey, "
                   "descriptor, params)");
    const bool h = params.symmetryCue == MultiCue::Axes;
    placeDescriptor(h ? symmetry : cv::noArray(), h ? cv::noArray() : symmetry, grey, descriptor, params);
}

inline cv::Ptr<PlaceMap> PlaceMap::create(const LocalisationParams& params,
                                          const std::optional<MapSettings>& settings) {
    return cv::makePtr<detail::PlaceMapImpl>(params, settings);
}

inline cv::Ptr<PlaceMap> PlaceMap::load(const std::string& path) {
    // The checked reading of parameter files (detail/storage.hpp): the bytes
    // before parsing, the format tags, the keys of every node, and every
    // matrix's declared size against its data before anything is allocated.
    cv::FileStorage fs = detail::openForReading(path, detail::kMaxPlaceMapBytes);
    const std::string name = detail::printable(path);
    const cv::FileNode root = fs.root();
    const cv::FileNode what = root.isMap() ? root["dpsym_params"] : cv::FileNode();
    if (!what.isString() || static_cast<std::string>(what) != "PlaceMap")
        DPSYM_FAIL(cv::Error::StsBadArg, "%s is not a dpsym place map (dpsym_params is %s)", name.c_str(),
                   what.isString() ? ("'" + detail::printable(static_cast<std::string>(what)) + "'").c_str()
                   : what.empty()  ? "absent"
                                   : detail::nodeKind(what).c_str());
    const int format = detail::readFormatTag(root, "dpsym_map_format", path, detail::kPlaceMapFormat);
    if (format == 0)
        DPSYM_FAIL(cv::Error::StsBadArg, "%s has no dpsym_map_format (absent): this dpsym reads format 1 to %d",
                   name.c_str(), detail::kPlaceMapFormat);
    LocalisationParams p;
    std::optional<MapSettings> settings;
    int count = 0, width = 0;
    cv::FileNode places;
    try {
        std::vector<std::string> keys = {"dpsym_format", "dpsym_params", "dpsym_map_format",
                                         LocalisationParams::kNodeName, "places"};
        if (format >= 2) keys.push_back(MapSettings::kNodeName);  // format 1 had none
        checkKeys(root, keys);
        detail::readParams(fs, path, p);  // dpsym_format too
        p.validate();
        const cv::FileNode s = root[MapSettings::kNodeName];
        if (!s.empty()) {
            if (!s.isMap())
                DPSYM_FAIL(cv::Error::StsParseError, "'settings' must be a map, got %s", detail::nodeKind(s).c_str());
            MapSettings got;
            detail::readNode(s, got, MapSettings::kNodeName);
            detail::validateSettings(got);
            settings = got;
        }
        places = root["places"];
        if (!places.isMap())
            DPSYM_FAIL(cv::Error::StsParseError, "'places' must be a map, got %s", detail::nodeKind(places).c_str());
        try {
            checkKeys(places, {"count", "width", "labels", "poses", "descriptors"});
        } catch (const cv::Exception& e) {
            DPSYM_FAIL(e.code, "places: %s", e.err.c_str());
        }
        if (places["count"].empty() || places["width"].empty() || places["labels"].empty())
            DPSYM_FAIL(cv::Error::StsParseError, "'places' must hold count, width and labels");
        detail::readValue(places["count"], "places.count", count);
        detail::readValue(places["width"], "places.width", width);
    } catch (const cv::Exception& e) {  // say which file
        if (e.err.compare(0, name.size(), name) == 0) throw;
        DPSYM_FAIL(e.code, "%s: %s", name.c_str(), e.err.c_str());
    }
    // XML writes a sequence of one string as that string, and an empty one as nothing
    const cv::FileNode labels = places["labels"];
    std::vector<cv::FileNode> labelNodes;
    if (labels.isSeq()) {
        for (cv::FileNodeIterator it = labels.begin(); it != labels.end(); ++it) labelNodes.push_back(*it);
    } else if (count == 1 && labels.isString()) {
        labelNodes.push_back(labels);
    } else if (!(count == 0 && labels.isNone())) {
        DPSYM_FAIL(cv::Error::StsParseError, "%s: places.labels must be a sequence of %d strings, got %s",
                   name.c_str(), count, detail::nodeKind(labels).c_str());
    }
    if (count < 0 || static_cast<int>(labelNodes.size()) != count)
        DPSYM_FAIL(cv::Error::StsParseError, "%s: 'places' must hold count and as many labels (count %d, %zu labels)",
                   name.c_str(), count, labelNodes.size());
    cv::Ptr<PlaceMap> map = create(p, settings);
    if (count == 0) {
        if (width != 0 || !places["poses"].empty() || !places["descriptors"].empty())
            DPSYM_FAIL(cv::Error::StsParseError, "%s: 'places' has count 0 but width %d%s", name.c_str(), width,
                       places["descriptors"].empty() ? "" : " and descriptors");
        return map;
    }
    const int perPlace = descriptorRows(p);
    const long long rows = static_cast<long long>(count) * perPlace;
    if (width < 3 || rows > INT_MAX)
        DPSYM_FAIL(cv::Error::StsParseError, "%s: 'places' has count %d and width %d: expected width >= 3 and "
                   "count x rows (%d) rows at most %d", name.c_str(), count, width, perPlace, INT_MAX);
    cv::Mat poses, desc;
    try {
        for (const char* key : {"poses", "descriptors"}) {
            const std::string full = std::string("places.") + key;
            const cv::FileNode m = places[key];
            if (m.empty()) DPSYM_FAIL(cv::Error::StsParseError, "%s is absent", full.c_str());
            if (m.isMap() && m["dt"].isString() && static_cast<std::string>(m["dt"]) != "d")
                DPSYM_FAIL(cv::Error::StsUnsupportedFormat, "%s has dt '%s': expected d (float64)", full.c_str(),
                           detail::printable(static_cast<std::string>(m["dt"]), 20).c_str());
        }
        // rows and cols first (a message that names the cross-check), then the data against them
        const auto shape = [](const cv::FileNode& m, const char* key, int r, int c, const char* what) {
            if (m.isMap() && m["rows"].isInt() && m["cols"].isInt() &&
                (static_cast<int>(m["rows"]) != r || static_cast<int>(m["cols"]) != c))
                DPSYM_FAIL(cv::Error::StsBadSize, "%s is %dx%d: expected %dx%d (%s)", key, static_cast<int>(m["rows"]),
                           static_cast<int>(m["cols"]), r, c, what);
        };
        shape(places["poses"], "places.poses", count, 4, cv::format("count %d x 4", count).c_str());
        shape(places["descriptors"], "places.descriptors", static_cast<int>(rows), width,
              cv::format("count %d x %d rows, width %d columns", count, perPlace, width).c_str());
        detail::readValue(places["poses"], "places.poses", poses);
        detail::readValue(places["descriptors"], "places.descriptors", desc);
        if (poses.type() != CV_64F || desc.type() != CV_64F)
            DPSYM_FAIL(cv::Error::StsUnsupportedFormat, "places.poses and places.descriptors must be float64");
    } catch (const cv::Exception& e) {
        DPSYM_FAIL(e.code, "%s: %s", name.c_str(), e.err.c_str());
    }
    for (int i = 0; i < count; ++i) {
        const double* q = poses.ptr<double>(i);
        const cv::FileNode& label = labelNodes[i];
        if (!label.isString())
            DPSYM_FAIL(cv::Error::StsParseError, "%s, place %d: its label must be a string, got %s", name.c_str(), i,
                       detail::nodeKind(label).c_str());
        if (q[0] != 0 && q[0] != 1)
            DPSYM_FAIL(cv::Error::StsParseError, "%s, place %d: its pose flag (places.poses column 0) must be 0 "
                       "or 1, got %g", name.c_str(), i, q[0]);
        std::optional<PlacePose> pose;
        if (q[0] != 0) pose = PlacePose{q[1], q[2], q[3]};
        try {
            map->add(desc.rowRange(i * perPlace, (i + 1) * perPlace), static_cast<std::string>(label), pose);
        } catch (const cv::Exception& e) {
            DPSYM_FAIL(e.code, "%s, place %d: %s", name.c_str(), i, e.err.c_str());
        }
    }
    return map;
}

}  // namespace dpsym

#endif
