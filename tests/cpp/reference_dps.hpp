// Independent plain-loop reference of DPS (spec /work/shared/spec/DPS.md,
// section 1), written only from the spec text for the unit tests.
//
// Deliberately literal and slow: a full (n+1) x (n+1) cost table, explicit
// loops, no incremental tricks. It shares nothing with the library except the
// parameter struct dpsym::SymmetryParams.
//
// Conventions used here (the spec's words in quotes):
//  * "L_i = I[x - i], R_i = I[x + i]"; for wrap the index is taken modulo W
//    (mathematical modulo, always in [0, W)).
//  * "T(l, r) = |L_l - R_r|", summed over channels 0, 1, 2 in that order,
//    everything in double; each operation rounded on its own (the test
//    programs are compiled with -ffp-contract=off, tests/meson.build).
//  * "n = min(R, x, W-1-x)" for clip, "n = min(R, floor(W/2))" for wrap.
//  * Custom mask "M[l][r]": row l, column r of the CV_8UC1 matrix
//    (M.at<uchar>(l, r)); cells outside the matrix are invalid.
//  * Cell (0,0) is always valid.
//  * Unreachable cells (and invalid cells) hold +infinity in the table.
//
// refSymmetry output types: S, PL, PR are CV_32SC1 and cost is CV_64FC1 (the
// exact double cost, so a test can compare the library's float against
// (float)refCost).
#pragma once

#include <dpsym/symmetry.hpp>  // only for dpsym::SymmetryParams and its enums

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

// The namespace can be renamed so that one test program can hold two copies
// of the reference compiled with different floating-point flags
// (test_fp_contract.cpp) without the linker merging their inline functions.
#ifndef DPSYM_TEST_REF_NS
#define DPSYM_TEST_REF_NS dpsym_test
#endif

namespace DPSYM_TEST_REF_NS {

struct RefPixel {
  int pl, pr;
  double cost;
};

// Mathematical modulo: result in [0, W).
inline int refMod(int i, int W) {
  int m = i % W;
  if (m < 0) m += W;
  return m;
}

// Is cell (l, r) of the search space valid under the parameters' mask?
inline bool refCellValid(int l, int r, const dpsym::SymmetryParams& p) {
  if (l == 0 && r == 0) return true;  // "Cell (0,0) is always valid."
  switch (p.mask) {
    case dpsym::MaskType::None:
      return true;
    case dpsym::MaskType::Band:
      return std::abs(l - r) <= p.band;
    case dpsym::MaskType::Sector:
      // exactly as in the numeric contract: int |l-r| promoted to double
      return std::abs(l - r) <= p.sector * std::max(l, r);
    case dpsym::MaskType::Custom:
      if (l < 0 || r < 0 || l >= p.customMask.rows || r >= p.customMask.cols) return false;
      return p.customMask.at<unsigned char>(l, r) != 0;
  }
  return false;
}

// DPS of pixel x of one row. row[i][c] is channel c of pixel i.
//
// Matching costs (docs/costs.md), optional: `sat` marks the saturated pixels
// of the row (end_at_saturation); censusBits K > 0 says row[i] holds census
// bits, channel c*K + k for the k-th offset (a, b) in the order b = -h..h,
// a = -h..h without (0, 0), and T(l, r) counts the bits where census(L_l)
// at (a, b) differs from census(R_r) at the mirrored (-a, b).
inline RefPixel refDpsPixel(const std::vector<std::vector<double>>& row, int x,
                            const dpsym::SymmetryParams& p, const std::vector<char>* sat = nullptr,
                            int censusBits = 0) {
  const double inf = std::numeric_limits<double>::infinity();
  const int W = static_cast<int>(row.size());
  if (W <= 0 || x < 0 || x >= W) throw std::invalid_argument("refDpsPixel: bad x or empty row");
  const bool wrap = (p.border == dpsym::Border::Wrap);

  // Effective radius.
  int n;
  if (!wrap) {
    n = std::min(p.maxRadius, std::min(x, W - 1 - x));
  } else {
    n = std::min(p.maxRadius, W / 2);
  }
  if (n < 0) n = 0;
  // Saturation: the pixel itself clipped gives n = 0; else the patterns stop
  // before the first i >= 1 where L_i or R_i is clipped.
  if (sat) {
    if ((*sat)[x]) n = 0;
    for (int i = 1; i <= n; ++i) {
      const int a = wrap ? refMod(x - i, W) : x - i, b = wrap ? refMod(x + i, W) : x + i;
      if ((*sat)[a] || (*sat)[b]) {
        n = i - 1;
        break;
      }
    }
  }

  // Patterns. L_i = I[x - i], R_i = I[x + i].
  auto leftPixel = [&](int i) -> const std::vector<double>& {
    int idx = x - i;
    if (wrap) idx = refMod(idx, W);
    return row[idx];
  };
  auto rightPixel = [&](int i) -> const std::vector<double>& {
    int idx = x + i;
    if (wrap) idx = refMod(idx, W);
    return row[idx];
  };

  // Transition cost T(l, r): L1 over channels, in channel order.
  auto transition = [&](int l, int r) -> double {
    const std::vector<double>& a = leftPixel(l);
    const std::vector<double>& b = rightPixel(r);
    double t = 0.0;
    if (censusBits > 0) {
      const int h = p.censusRadius, side = 2 * h + 1, K = censusBits;
      auto bitIndex = [&](int da, int db) {  // position of (da, db) in the order, centre skipped
        const int k = (db + h) * side + (da + h);
        return k > (side * side) / 2 ? k - 1 : k;
      };
      for (size_t c = 0; c * K < a.size(); ++c)
        for (int db = -h; db <= h; ++db)
          for (int da = -h; da <= h; ++da) {
            if (!da && !db) continue;
            const double bl = a[c * K + bitIndex(da, db)], br = b[c * K + bitIndex(-da, db)];
            if (bl != br) t += 1.0;
          }
      return t;
    }
    for (size_t c = 0; c < a.size(); ++c) t += std::abs(a[c] - b[c]);
    return t;
  };

  // Full accumulated cost table C[l][r], l, r = 0..n.
  std::vector<std::vector<double>> C(n + 1, std::vector<double>(n + 1, inf));
  std::vector<std::vector<bool>> valid(n + 1, std::vector<bool>(n + 1, false));
  for (int l = 0; l <= n; ++l)
    for (int r = 0; r <= n; ++r) valid[l][r] = refCellValid(l, r, p);

  C[0][0] = p.w3 * transition(0, 0);
  for (int l = 0; l <= n; ++l) {
    for (int r = 0; r <= n; ++r) {
      if (l == 0 && r == 0) continue;
      if (!valid[l][r]) continue;  // stays +inf
      const double t = transition(l, r);
      const double fromL = (l >= 1 && valid[l - 1][r]) ? C[l - 1][r] : inf;  // move 1
      const double fromR = (r >= 1 && valid[l][r - 1]) ? C[l][r - 1] : inf;  // move 2
      const double fromD = (l >= 1 && r >= 1 && valid[l - 1][r - 1]) ? C[l - 1][r - 1] : inf;  // move 3
      const double c1 = fromL + p.w1 * t;
      const double c2 = fromR + p.w2 * t;
      const double c3 = fromD + p.w3 * t;
      double best = c1;
      if (c2 < best) best = c2;
      if (c3 < best) best = c3;
      C[l][r] = best;  // +inf when no finite predecessor: unreachable
    }
  }

  // Stop rule.
  RefPixel result{0, 0, C[0][0]};
  if (C[0][0] > p.threshold || n == 0) return result;
  for (int k = 1; k <= n; ++k) {
    // Tie order (k,k), (k,k-1), (k-1,k), (k,k-2), (k-2,k), ..., (k,0), (0,k).
    std::vector<std::pair<int, int>> order;
    order.push_back({k, k});
    for (int j = k - 1; j >= 0; --j) {
      order.push_back({k, j});
      order.push_back({j, k});
    }
    bool found = false;
    RefPixel stepBest{0, 0, inf};
    for (const auto& cell : order) {
      const int l = cell.first, r = cell.second;
      if (!valid[l][r]) continue;
      const double c = C[l][r];
      if (!(c < inf)) continue;  // unreachable
      if (!found || c < stepBest.cost) {
        stepBest = RefPixel{l, r, c};
        found = true;
      }
    }
    if (!found) return result;  // no reachable cell in B_k: previous result
    result = stepBest;
    if (result.cost > p.threshold) return result;  // strict "exceeds"
  }
  return result;
}

// Full symmetry image. src: CV_8U, CV_16U or CV_32F (any channel count);
// S, PL, PR: CV_32SC1; cost: CV_64FC1; all of src's size.
// Orientation Vertical: patterns along rows; Horizontal: along columns.
inline void refSymmetry(const cv::Mat& src, const dpsym::SymmetryParams& p, cv::Mat& S, cv::Mat& PL,
                        cv::Mat& PR, cv::Mat& cost) {
  cv::Mat d;
  src.convertTo(d, CV_64F);  // exact for 8U, 16U, 32F
  const int ch = d.channels();
  const int H = d.rows, W = d.cols;
  S.create(H, W, CV_32SC1);
  PL.create(H, W, CV_32SC1);
  PR.create(H, W, CV_32SC1);
  cost.create(H, W, CV_64FC1);
  auto pix = [&](int y, int x, int c) { return d.ptr<double>(y)[x * ch + c]; };
  auto store = [&](int y, int x, const RefPixel& rp) {
    PL.at<int>(y, x) = rp.pl;
    PR.at<int>(y, x) = rp.pr;
    S.at<int>(y, x) = rp.pl + rp.pr;
    cost.at<double>(y, x) = rp.cost;
  };
  if (p.orientation == dpsym::Orientation::Vertical) {
    for (int y = 0; y < H; ++y) {
      std::vector<std::vector<double>> row(W, std::vector<double>(ch));
      for (int x = 0; x < W; ++x)
        for (int c = 0; c < ch; ++c) row[x][c] = pix(y, x, c);
      for (int x = 0; x < W; ++x) store(y, x, refDpsPixel(row, x, p));
    }
  } else {
    for (int x = 0; x < W; ++x) {
      std::vector<std::vector<double>> col(H, std::vector<double>(ch));
      for (int y = 0; y < H; ++y)
        for (int c = 0; c < ch; ++c) col[y][c] = pix(y, x, c);
      for (int y = 0; y < H; ++y) store(y, x, refDpsPixel(col, y, p));
    }
  }
}

// ---------------------------------------------------------------- costs
// docs/costs.md, literally. The pattern image: the image itself (vertical),
// its columns as rows (horizontal); "along" is the pattern direction.

// q = floor(scale * (log(max(I, 0) + e) - log(e)) + 0.5), clamped to [0, 255].
inline double refLogLevel(double I, double e, double scale) {
  double v = std::floor(scale * (std::log(std::max(I, 0.0) + e) - std::log(e)) + 0.5);
  if (v < 0) v = 0;
  if (v > 255) v = 255;
  return v;
}

// The DPS of `src` under p.cost (absolute, log, census) and
// p.endAtSaturation. For normalized, `costImage` is the library's cost image
// (CV_8U, src's size and channels): DPS of it with the L1 cost, saturation
// still read from src.
inline void refSymmetryCost(const cv::Mat& src, const dpsym::SymmetryParams& p, cv::Mat& S, cv::Mat& PL,
                            cv::Mat& PR, cv::Mat& cost, const cv::Mat& costImage = cv::Mat()) {
  cv::Mat d;
  src.convertTo(d, CV_64F);
  const int ch = d.channels();
  const bool vertical = p.orientation == dpsym::Orientation::Vertical;
  const int lines = vertical ? d.rows : d.cols, len = vertical ? d.cols : d.rows;
  const bool wrap = p.border == dpsym::Border::Wrap;
  // P(line, pos) channel c
  auto P = [&](int line, int pos, int c) {
    return vertical ? d.ptr<double>(line)[pos * ch + c] : d.ptr<double>(pos)[line * ch + c];
  };
  cv::Mat q;
  if (p.cost == dpsym::MatchingCost::Normalized) {
    if (costImage.empty()) throw std::invalid_argument("refSymmetryCost: normalized needs the cost image");
    costImage.convertTo(q, CV_64F);
  }
  const int h = p.censusRadius;
  const int K = p.cost == dpsym::MatchingCost::Census ? (2 * h + 1) * (2 * h + 1) - 1 : 0;
  S.create(d.rows, d.cols, CV_32SC1);
  PL.create(d.rows, d.cols, CV_32SC1);
  PR.create(d.rows, d.cols, CV_32SC1);
  cost.create(d.rows, d.cols, CV_64FC1);
  for (int line = 0; line < lines; ++line) {
    std::vector<std::vector<double>> row(len);
    std::vector<char> sat(len, 0);
    for (int pos = 0; pos < len; ++pos) {
      for (int c = 0; c < ch; ++c)
        if (P(line, pos, c) >= p.saturationLevel) sat[pos] = 1;
      std::vector<double>& f = row[pos];
      switch (p.cost) {
        case dpsym::MatchingCost::Absolute:
          for (int c = 0; c < ch; ++c) f.push_back(P(line, pos, c));
          break;
        case dpsym::MatchingCost::Log:
          for (int c = 0; c < ch; ++c) f.push_back(refLogLevel(P(line, pos, c), p.logEpsilon, p.logScale));
          break;
        case dpsym::MatchingCost::Normalized:
          for (int c = 0; c < ch; ++c)
            f.push_back(vertical ? q.ptr<double>(line)[pos * ch + c] : q.ptr<double>(pos)[line * ch + c]);
          break;
        case dpsym::MatchingCost::Census:
          for (int c = 0; c < ch; ++c)
            for (int b = -h; b <= h; ++b)
              for (int a = -h; a <= h; ++a) {
                if (!a && !b) continue;
                // across: clamped; along: modulo under wrap, else clamped
                const int l2 = std::min(std::max(line + b, 0), lines - 1);
                int p2 = pos + a;
                p2 = wrap ? refMod(p2, len) : std::min(std::max(p2, 0), len - 1);
                f.push_back(P(l2, p2, c) < P(line, pos, c) ? 1.0 : 0.0);
              }
          break;
      }
    }
    for (int pos = 0; pos < len; ++pos) {
      const RefPixel rp = refDpsPixel(row, pos, p, p.endAtSaturation ? &sat : nullptr, K);
      const int y = vertical ? line : pos, x = vertical ? pos : line;
      PL.at<int>(y, x) = rp.pl;
      PR.at<int>(y, x) = rp.pr;
      S.at<int>(y, x) = rp.pl + rp.pr;
      cost.at<double>(y, x) = rp.cost;
    }
  }
}

}  // namespace DPSYM_TEST_REF_NS
