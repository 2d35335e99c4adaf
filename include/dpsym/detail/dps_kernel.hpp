// The DPS kernel: docs/DPS.md section 1 for one pixel, written to be read next
// to the spec. This is the scalar reference kernel of the library; faster
// kernels must agree with it to the pixel.
//
// Numeric contract: pixels are converted to double; the transition cost
// t(l, r) is the sum over channels, in channel order, of |L_l - R_r|; a cell
// is min(C(l-1,r) + w1*t, C(l,r-1) + w2*t, C(l-1,r-1) + w3*t) in double, and
// +infinity stands for invalid, absent or unreachable cells. Each product w*t
// is rounded before it is added (detail/fp.hpp): no fused multiply-add, on any
// platform or with any flags.
#ifndef DPSYM_DETAIL_DPS_KERNEL_HPP
#define DPSYM_DETAIL_DPS_KERNEL_HPP

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>

#include "../stop.hpp"
#include "fp.hpp"

namespace dpsym {
namespace detail {

struct DpsPixel {
    int pl = 0;         // PL: path end, left pattern index
    int pr = 0;         // PR: path end, right pattern index
    double cost = 0.0;  // accumulated cost of the returned cell
};

struct DpsWeights {
    double w1, w2, w3, threshold;
};

// Validity of the cells (l, r) of the search space: the mask of the spec
// evaluated where a path goes, so no (n+1)^2 table is ever built.
struct CellMask {
    enum Kind { None, Band, Sector, Custom } kind = Band;
    int band = 0;
    double sector = 0.0;
    cv::Mat custom;  // CV_8UC1, (R+1) x (R+1): custom(l, r) != 0

    bool valid(int l, int r) const {
        if (l == 0 && r == 0) return true;  // always valid
        const int d = std::abs(l - r);
        switch (kind) {
            case None: return true;
            case Band: return d <= band;
            case Sector: return d <= sector * std::max(l, r);
            case Custom: return custom.at<unsigned char>(l, r) != 0;
        }
        return false;
    }
};

// Solves one pixel. Holds the cost table so that a thread reuses it across
// pixels; one solver per thread. A cell of B_k depends only on cells of B_k
// and B_{k-1}, so the table is those two borders (B_k overwrites B_{k-2}):
// 2 (2k+1) doubles for the step a path reaches, never (R+1)^2.
class DpsSolver {
public:
    // `stop` (stop.hpp, may be null): not part of the spec; once requested,
    // solve() returns early with an unspecified result and the caller throws.
    DpsSolver(const DpsWeights& w, const CellMask& mask, const std::atomic<bool>* stop = nullptr)
        : w_(w), mask_(mask), stop_(stop) {}

    // L and R hold the patterns L_0..L_n and R_0..R_n, `cn` doubles per pixel
    // (L_0 == R_0 is the pixel itself); n is the effective radius.
    DpsPixel solve(const double* L, const double* R, int cn, int n) {
        L_ = L;
        R_ = R;
        cn_ = cn;

        // Step 0: the path starts at (0,0).
        at(0, 0) = w_.w3 * transition(0, 0);
        DpsPixel result{0, 0, at(0, 0)};
        if (result.cost > w_.threshold || n == 0) return result;

        for (int k = 1; k <= n; ++k) {
            if ((k & 63) == 0 && stopRequested(stop_)) return result;
            std::vector<double>& border = B_[k & 1];
            if (border.size() < static_cast<size_t>(2 * k + 1)) border.resize(static_cast<size_t>(2 * k + 1));
            // Border B_k in dependency order: (k, r) and (r, k) for r < k,
            // each after its neighbour r-1, then the corner (k, k).
            for (int r = 0; r < k; ++r) at(k, r) = cell(k, r);
            for (int r = 0; r < k; ++r) at(r, k) = cell(r, k);
            at(k, k) = cell(k, k);

            // Cheapest reachable border cell; ties go to the first in the order
            // (k,k), (k,k-1), (k-1,k), (k,k-2), (k-2,k), ..., (k,0), (0,k).
            DpsPixel best{k, k, at(k, k)};
            for (int d = 1; d <= k; ++d) {
                if (at(k, k - d) < best.cost) best = {k, k - d, at(k, k - d)};
                if (at(k - d, k) < best.cost) best = {k - d, k, at(k - d, k)};
            }
            if (best.cost == kInf) return result;  // nothing reachable: keep step k-1
            result = best;
            if (result.cost > w_.threshold) return result;  // Pe > T: the step that failed
        }
        return result;
    }

private:
    static constexpr double kInf = std::numeric_limits<double>::infinity();

    // B_k's 2k+1 cells: (k, r) and (r, k), r < k, then (k, k); B_k in B_[k % 2]
    // (only B_k and B_{k-1} are ever read)
    double& at(int l, int r) {
        const int k = std::max(l, r);
        return B_[k & 1][l == r ? 2 * k : (l == k ? r : k + l)];
    }

    // T(l, r) = |L_l - R_r|, L1 over channels.
    double transition(int l, int r) const {
        double t = 0.0;
        for (int c = 0; c < cn_; ++c) t += std::abs(L_[l * cn_ + c] - R_[r * cn_ + c]);
        return t;
    }

    // Accumulated cost of a cell whose predecessors are already computed.
    double cell(int l, int r) {
        if (!mask_.valid(l, r)) return kInf;
        const double t = transition(l, r);
        const double left = l > 0 ? at(l - 1, r) + rounded(w_.w1 * t) : kInf;
        const double up = r > 0 ? at(l, r - 1) + rounded(w_.w2 * t) : kInf;
        const double diag = (l > 0 && r > 0) ? at(l - 1, r - 1) + rounded(w_.w3 * t) : kInf;
        return std::min({left, up, diag});
    }

    DpsWeights w_;
    const CellMask& mask_;
    const std::atomic<bool>* stop_;
    std::vector<double> B_[2] = {std::vector<double>(1), {}};
    const double* L_ = nullptr;
    const double* R_ = nullptr;
    int cn_ = 1;
};

}  // namespace detail
}  // namespace dpsym

#endif
