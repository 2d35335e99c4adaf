// Implementation of symmetry.hpp: the search-space mask, the row driver of
// the DPS kernel (detail/dps_kernel.hpp) and the cv::Algorithm.
// Included at the end of symmetry.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_SYMMETRY_IMPL_HPP
#define DPSYM_DETAIL_SYMMETRY_IMPL_HPP

#include <algorithm>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "../symmetry.hpp"
#include "dps_kernel.hpp"
#include "errors.hpp"

namespace dpsym {

namespace detail {

// The valid cells of every search space of one image (radius <= n).
inline CellMask buildCellMask(const SymmetryParams& p, int n) {
    std::vector<unsigned char> cells(static_cast<size_t>(n + 1) * (n + 1));
    for (int l = 0; l <= n; ++l)
        for (int r = 0; r <= n; ++r) {
            const int d = std::abs(l - r);
            bool ok = true;
            switch (p.mask) {
                case MaskType::None: ok = true; break;
                case MaskType::Band: ok = d <= p.band; break;
                case MaskType::Sector: ok = d <= p.sector * std::max(l, r); break;
                case MaskType::Custom: ok = p.customMask.at<unsigned char>(l, r) != 0; break;
            }
            cells[static_cast<size_t>(l) * (n + 1) + r] = ok || (l == 0 && r == 0);
        }
    return CellMask(n, std::move(cells));
}

// The largest effective radius any pixel of a row of width W can have.
inline int maxEffectiveRadius(const SymmetryParams& p, int W) {
    return p.border == Border::Wrap ? std::min(p.maxRadius, W / 2)
                                    : std::min(p.maxRadius, (W - 1) / 2);
}

// n = min(R, x, W-1-x) for clip, min(R, floor(W/2)) for wrap.
inline int effectiveRadius(const SymmetryParams& p, int x, int W) {
    return p.border == Border::Wrap ? std::min(p.maxRadius, W / 2)
                                    : std::min({p.maxRadius, x, W - 1 - x});
}

// DPS of every pixel of `src` (patterns along rows), rows in parallel.
// src is validated; the outputs are allocated by the caller.
inline void symmetryRows(const cv::Mat& src, const SymmetryParams& p, cv::Mat& PL, cv::Mat& PR,
                         cv::Mat& cost) {
    const int W = src.cols, cn = src.channels();
    const CellMask mask = buildCellMask(p, maxEffectiveRadius(p, W));
    const DpsWeights weights{p.w1, p.w2, p.w3, p.threshold};

    cv::parallel_for_(cv::Range(0, src.rows), [&](const cv::Range& rows) {
        DpsSolver solver(weights, mask);
        cv::Mat row;  // the current row as doubles
        std::vector<double> L(static_cast<size_t>(mask.size() + 1) * cn);
        std::vector<double> R(L.size());
        for (int y = rows.start; y < rows.end; ++y) {
            src.row(y).convertTo(row, CV_64F);
            const double* I = row.ptr<double>();
            for (int x = 0; x < W; ++x) {
                const int n = effectiveRadius(p, x, W);
                // L_i = I[x - i], R_i = I[x + i]; modulo W under wrap.
                for (int i = 0; i <= n; ++i) {
                    const int xl = ((x - i) % W + W) % W, xr = (x + i) % W;
                    std::copy_n(I + xl * cn, cn, &L[static_cast<size_t>(i) * cn]);
                    std::copy_n(I + xr * cn, cn, &R[static_cast<size_t>(i) * cn]);
                }
                const DpsPixel px = solver.solve(L.data(), R.data(), cn, n);
                PL.at<ushort>(y, x) = static_cast<ushort>(px.pl);
                PR.at<ushort>(y, x) = static_cast<ushort>(px.pr);
                cost.at<float>(y, x) = static_cast<float>(px.cost);
            }
        }
    });
}

}  // namespace detail

inline void computeSymmetry(cv::InputArray src, cv::OutputArray S, const SymmetryParams& params, cv::OutputArray PL,
                            cv::OutputArray PR, cv::OutputArray cost) {
    const cv::Mat img = src.getMat();
    detail::checkImage(img, "src");
    params.validate();

    // Horizontal axes are vertical axes of the transposed image.
    const bool transposed = params.orientation == Orientation::Horizontal;
    cv::Mat rows;  // a fresh Mat: transposing into one sharing img's data would overwrite src
    if (transposed) cv::transpose(img, rows);
    else rows = img;

    cv::Mat pl(rows.size(), CV_16UC1), pr(rows.size(), CV_16UC1), c(rows.size(), CV_32FC1);
    detail::symmetryRows(rows, params, pl, pr, c);
    cv::Mat s;
    cv::add(pl, pr, s);  // <= 2 * kMaxRadiusLimit, no saturation

    auto emit = [&](const cv::Mat& m, cv::OutputArray out) {
        if (!out.needed()) return;
        if (transposed) {
            out.create(img.size(), m.type());
            cv::Mat dst = out.getMat();
            cv::transpose(m, dst);
        } else {
            m.copyTo(out);
        }
    };
    emit(s, S);
    emit(pl, PL);
    emit(pr, PR);
    emit(c, cost);
}


namespace detail {

class SymmetryDetectorImpl final : public SymmetryDetector {
public:
    explicit SymmetryDetectorImpl(const SymmetryParams& p) : params_(p) { params_.validate(); }

    void compute(cv::InputArray src, cv::OutputArray S, cv::OutputArray PL, cv::OutputArray PR,
                 cv::OutputArray cost) override {
        computeSymmetry(src, S, params_, PL, PR, cost);
    }
    SymmetryParams getParams() const override { return params_; }
    void setParams(const SymmetryParams& p) override {
        p.validate();
        params_ = p;
    }
    void read(const cv::FileNode& fn) override {
        SymmetryParams p = params_;
        p.read(fn);
        setParams(p);
    }
    void write(cv::FileStorage& fs) const override {
        writeFormat(fs);
        params_.write(fs);
    }
    cv::String getDefaultName() const override { return "dpsym.SymmetryDetector"; }

private:
    SymmetryParams params_;
};

}  // namespace detail

inline cv::Ptr<SymmetryDetector> SymmetryDetector::create(const SymmetryParams& params) {
    return cv::makePtr<detail::SymmetryDetectorImpl>(params);
}

}  // namespace dpsym

#endif
