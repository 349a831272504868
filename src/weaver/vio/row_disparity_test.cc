#include "weaver/vio/row_disparity.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <random>

namespace weaver::vio {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 60;
constexpr int kShift = 23;  // true disparity of the pair [px]

// A random texture and its view from a camera kShift pixels to the right: right(u) = left(u + d).
struct ShiftedPair {
  cv::Mat left, right;
  explicit ShiftedPair(unsigned seed)
      : left(kHeight, kWidth, CV_8UC1), right(left.size(), CV_8UC1) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> grey(0, 255);
    for (int v = 0; v < kHeight; ++v) {
      for (int u = 0; u < kWidth; ++u)
        left.at<unsigned char>(v, u) = static_cast<unsigned char>(grey(rng));
      for (int u = 0; u < kWidth; ++u) {
        right.at<unsigned char>(v, u) = left.at<unsigned char>(v, std::min(kWidth - 1, u + kShift));
      }
    }
  }
};

RowScanWindow FullRange() {
  RowScanWindow w;
  w.radius = 3;
  w.min_disparity = 0;
  w.max_disparity = 64;
  w.lo = 0;
  w.hi = 64;
  w.uniqueness = 0.1;
  return w;
}

TEST(RowDisparity, FindsTheShiftOfARandomTextureEverywhereItFits) {
  const ShiftedPair pair(7);
  std::vector<std::uint16_t> sad;
  int matched = 0, pixels = 0;
  for (int v = 5; v < kHeight - 5; v += 3) {
    for (int u = kShift + 5; u < kWidth - kShift - 5; u += 7) {
      ++pixels;
      int d = -1;
      const RowScan result = ScanRowDisparity(pair.left, pair.right, u, v, FullRange(), &sad, &d);
      if (result != RowScan::kMatched) continue;
      ++matched;
      EXPECT_EQ(d, kShift) << "at " << u << ", " << v;
    }
  }
  EXPECT_EQ(matched, pixels);
}

TEST(RowDisparity, APriorWindowAroundTheTruthFindsItToo) {
  const ShiftedPair pair(8);
  std::vector<std::uint16_t> sad;
  RowScanWindow w = FullRange();
  w.lo = kShift - 4;
  w.hi = kShift + 4;
  int d = -1;
  ASSERT_EQ(ScanRowDisparity(pair.left, pair.right, 80, 30, w, &sad, &d), RowScan::kMatched);
  EXPECT_EQ(d, kShift);
}

// Vertical stripes of period 8: every eighth shift fits as well as the true one.
TEST(RowDisparity, RepeatedTextureAlongTheRowIsAmbiguous) {
  cv::Mat left(kHeight, kWidth, CV_8UC1), right(kHeight, kWidth, CV_8UC1);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      left.at<unsigned char>(v, u) = static_cast<unsigned char>((u % 8) * 30);
      right.at<unsigned char>(v, u) = static_cast<unsigned char>(((u + kShift) % 8) * 30);
    }
  }
  std::vector<std::uint16_t> sad;
  int d = -1;
  EXPECT_EQ(ScanRowDisparity(left, right, 100, 30, FullRange(), &sad, &d), RowScan::kAmbiguous);
}

// A left point whose match lies outside the right view finds some other patch first; its way
// back lands on the true place, so it is never taken as a match.
TEST(RowDisparity, AMatchOutsideTheRightViewFailsTheRoundTrip) {
  const ShiftedPair pair(9);
  std::vector<std::uint16_t> sad;
  int no_round_trip = 0;
  for (int v = 5; v < kHeight - 5; ++v) {
    int d = -1;
    const RowScan result = ScanRowDisparity(pair.left, pair.right, 12, v, FullRange(), &sad, &d);
    EXPECT_NE(result, RowScan::kMatched) << "row " << v << " matched at " << d;
    no_round_trip += result == RowScan::kNoRoundTrip;
  }
  EXPECT_GT(no_round_trip, 0);
}

TEST(RowDisparity, APatchOrARangeThatDoesNotFitIsNoRoomNotARefusal) {
  const ShiftedPair pair(10);
  std::vector<std::uint16_t> sad;
  int d = -1;
  EXPECT_EQ(ScanRowDisparity(pair.left, pair.right, 2, 30, FullRange(), &sad, &d),
            RowScan::kNoRoom);
  EXPECT_EQ(ScanRowDisparity(pair.left, pair.right, 80, kHeight - 2, FullRange(), &sad, &d),
            RowScan::kNoRoom);
  RowScanWindow empty = FullRange();
  empty.lo = 40;
  empty.hi = 30;
  EXPECT_EQ(ScanRowDisparity(pair.left, pair.right, 80, 30, empty, &sad, &d), RowScan::kNoRoom);
}

}  // namespace
}  // namespace weaver::vio
