#include "weaver/vio/row_disparity.h"

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <opencv2/core.hpp>

namespace weaver::vio {
namespace {

// BestSad() when the disparity range is empty.
constexpr int kNoRange = -2;

// Adds |value - b[k]| to s[k] for 16 * blocks entries (a fixed block length, so it vectorises).
void AddAbsDiff(std::uint16_t* __restrict s, const unsigned char* __restrict b, int value,
                int blocks) {
  for (int block = 0; block < blocks; ++block) {
    std::uint16_t* sp = s + static_cast<std::ptrdiff_t>(16) * block;
    const unsigned char* bp = b + static_cast<std::ptrdiff_t>(16) * block;
    for (int l = 0; l < 16; ++l) {
      sp[l] = static_cast<std::uint16_t>(sp[l] + std::abs(value - int{bp[l]}));
    }
  }
}

// Widens [*lo, *hi] within [lo_min, hi_max] to a multiple of 16 disparities: BestSad() costs
// the same for any window up to the next multiple.
void PadToBlocks(int lo_min, int hi_max, int* lo, int* hi) {
  if (*lo > *hi) return;
  const int padded = (*hi - *lo + 16) / 16 * 16;
  *hi = std::min(hi_max, *lo + padded - 1);
  *lo = std::max(lo_min, *hi - padded + 1);
}

// Disparity in [lo, hi] whose (2r+1)^2 patch of `to` at (u + sign * d, v) has the least sum of
// absolute differences to the patch of `from` at (u, v); -1 if the best does not beat every
// disparity outside its neighbours by `uniqueness` (or the patches are all alike), kNoRange
// if lo > hi. Both patches must lie inside their images.
int BestSad(const cv::Mat& from, const cv::Mat& to, int u, int v, int r, int lo, int hi, int sign,
            double uniqueness, std::vector<std::uint16_t>* sad) {
  if (lo > hi) return kNoRange;
  const int n = hi - lo + 1;
  const int blocks = n / 16;
  sad->assign(static_cast<std::size_t>(n), 0);
  std::uint16_t* s = sad->data();
  // Entry k is disparity lo + k (sign > 0) or hi - k (sign < 0), so that the `to` pixels of
  // consecutive entries are consecutive in memory. 16-bit sums: (2 r + 1)^2 * 255 < 2^16.
  const int first = sign > 0 ? lo : -hi;
  for (int dy = -r; dy <= r; ++dy) {
    const unsigned char* a = from.ptr<unsigned char>(v + dy) + u;
    const unsigned char* b = to.ptr<unsigned char>(v + dy) + u + first;
    for (int dx = -r; dx <= r; ++dx) {
      const int value = a[dx];
      const unsigned char* bb = b + dx;
      AddAbsDiff(s, bb, value, blocks);
      for (int k = 16 * blocks; k < n; ++k) {
        s[k] = static_cast<std::uint16_t>(s[k] + std::abs(value - int{bb[k]}));
      }
    }
  }
  int best = 0;
  for (int k = 1; k < n; ++k) {
    if (s[k] < s[best] || (sign < 0 && s[k] == s[best])) best = k;  // ties: the lower disparity
  }
  int second = std::numeric_limits<int>::max();
  for (int k = 0; k < n; ++k) {
    if (std::abs(k - best) > 1) second = std::min(second, int{s[k]});
  }
  const int disparity = sign > 0 ? lo + best : hi - best;
  if (second == std::numeric_limits<int>::max()) return disparity;  // nothing to compare
  if (!(s[best] * (1.0 + uniqueness) < second)) return -1;
  return disparity;
}

}  // namespace

RowScan ScanRowDisparity(const cv::Mat& left, const cv::Mat& right, int u, int v,
                         const RowScanWindow& w, std::vector<std::uint16_t>* sad, int* disparity) {
  const int r = w.radius;
  if (v - r < 0 || v + r >= left.rows || u - r < 0 || u + r >= left.cols) return RowScan::kNoRoom;
  // Left to right: the right patch at u - d stays inside the image.
  const int d_fit = std::min(w.max_disparity, u - r);
  int lo_lr = w.lo, hi_lr = std::min(w.hi, d_fit);
  PadToBlocks(w.min_disparity, d_fit, &lo_lr, &hi_lr);
  const int d0 = BestSad(left, right, u, v, r, lo_lr, hi_lr, -1, w.uniqueness, sad);
  if (d0 == kNoRange) return RowScan::kNoRoom;
  if (d0 < 0) return RowScan::kAmbiguous;
  // Right to left from where it landed: the best match of that right patch must be the left
  // one (a left point whose match is out of the right view finds some other patch first).
  const int u_right = u - d0;
  const int d_fit_rl = std::min(w.max_disparity, left.cols - 1 - r - u_right);
  int lo_rl = w.lo, hi_rl = std::min(w.hi, d_fit_rl);
  PadToBlocks(w.min_disparity, d_fit_rl, &lo_rl, &hi_rl);
  const int d1 = BestSad(right, left, u_right, v, r, lo_rl, hi_rl, +1, 0.0, sad);
  if (d1 < 0 || std::abs(d1 - d0) > 1) return RowScan::kNoRoundTrip;
  *disparity = d0;
  return RowScan::kMatched;
}

}  // namespace weaver::vio
