#include "weaver/experiments/closed_loop.h"

#include <gtest/gtest.h>

namespace weaver::experiments {
namespace {

TEST(PercentileTest, NearestRankOfTheSortedSamples) {
  const std::vector<double> v = {5.0, 1.0, 4.0, 2.0, 3.0};
  EXPECT_DOUBLE_EQ(Percentile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 50.0), 3.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 99.0), 5.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 100.0), 5.0);
  EXPECT_DOUBLE_EQ(Percentile({}, 50.0), 0.0);
}

TEST(SplitTicksByFramesTest, TheTicksAfterEachFrameGoApart) {
  // Ten ticks; frames followed ticks 2 and 6; the two ticks after each are 3, 4 and 7, 8.
  std::vector<double> us;
  for (int i = 0; i < 10; ++i) us.push_back(static_cast<double>(i));
  const TickSplit split = SplitTicksByFrames(us, {2, 6}, 2);
  EXPECT_EQ(split.after_frame, (std::vector<double>{3.0, 4.0, 7.0, 8.0}));
  EXPECT_EQ(split.between_frames, (std::vector<double>{0.0, 1.0, 2.0, 5.0, 6.0, 9.0}));
}

TEST(SplitTicksByFramesTest, AFrameAfterTheLastTickAndNoneAtAllAreHandled) {
  const std::vector<double> us = {1.0, 2.0, 3.0};
  const TickSplit last = SplitTicksByFrames(us, {2}, 2);
  EXPECT_TRUE(last.after_frame.empty());
  EXPECT_EQ(last.between_frames.size(), 3u);
  const TickSplit none = SplitTicksByFrames(us, {}, 2);
  EXPECT_EQ(none.between_frames, us);
}

}  // namespace
}  // namespace weaver::experiments
