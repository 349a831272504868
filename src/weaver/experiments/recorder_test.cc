#include "weaver/experiments/recorder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

namespace weaver::experiments {
namespace {

TEST(RecorderTest, ColumnNamesAreTheTimeseriesContract) {
  // timeseries.csv's header as DESIGN.md and the report read it, in order.
  const std::vector<std::string> expected = {"t",
                                             "x",
                                             "y",
                                             "z",
                                             "roll",
                                             "pitch",
                                             "yaw",
                                             "roll_rate",
                                             "pitch_rate",
                                             "speed",
                                             "power",
                                             "voltage",
                                             "current",
                                             "v_x_cmd",
                                             "v_y_cmd",
                                             "yaw_rate_cmd",
                                             "cross_track",
                                             "r_e",
                                             "h_e",
                                             "terrain_known",
                                             "r_p",
                                             "h_p",
                                             "r_ft",
                                             "r_imu",
                                             "b_p",
                                             "r_ep",
                                             "source",
                                             "c_virt",
                                             "f_stride",
                                             "h_stride",
                                             "f_p2",
                                             "f_p3",
                                             "f_p6",
                                             "num_stance",
                                             "nesm",
                                             "nesm_step_min",
                                             "speed_scale",
                                             "alignment",
                                             "toe_strikes",
                                             "stumbles",
                                             "stance_slip_m",
                                             "servos_at_limit",
                                             "segment",
                                             "frame_r_e",
                                             "frame_h_e",
                                             "frame_valid",
                                             "frame_patch_x"};
  EXPECT_EQ(ColumnNames(), expected);
  std::vector<double MetricSample::*> targets;  // member pointers have no order: compare
  for (const Column& c : Columns()) {
    if (c.metric == nullptr) continue;
    EXPECT_EQ(std::find(targets.begin(), targets.end(), c.metric), targets.end()) << c.name;
    targets.push_back(c.metric);
  }
  EXPECT_EQ(targets.size(), 13u);  // every MetricSample field has exactly one column
}

TEST(RecorderTest, MetricSamplesComeFromTheSameRowAsTheCsv) {
  stack::Measurements m;
  m.imu.omega_I = Vec3(0.1, -0.2, 0.3);
  stack::ControllerData c;
  c.terrain.r_e = 0.4;
  c.terrain.h_p = 0.05;
  c.adaptation.c_virt = 1234.0;
  c.adaptation.f_stride = 0.7;
  perception::ExteroceptiveResult frame;
  frame.valid = true;
  TickView v;
  v.t = 3.5;
  v.X_WB.translation() = Vec3(1.0, 2.0, 0.2);
  v.rpy_WB = RollPitchYaw{0.01, -0.02, 0.5};
  v.power = 42.0;
  v.m = &m;
  v.c = &c;
  v.frame = &frame;
  Recorder r;
  r.Record(v, false);
  r.Record(v, true);
  ASSERT_EQ(r.series().rows(), 2u);
  ASSERT_EQ(r.samples().size(), 1u);  // only walking ticks enter the metrics
  const MetricSample& s = r.samples()[0];
  EXPECT_EQ(s.t, r.series().Column("t")[1]);
  EXPECT_EQ(s.x, 1.0);
  EXPECT_EQ(s.pitch, -0.02);
  EXPECT_EQ(s.power, 42.0);
  EXPECT_EQ(s.r_e, 0.4);
  EXPECT_EQ(s.h_p, 0.05);
  EXPECT_EQ(s.c_virt, 1234.0);
  EXPECT_EQ(s.f_stride, r.series().Column("f_stride")[1]);
  EXPECT_EQ(r.series().Column("pitch_rate")[0], -0.2);
  EXPECT_EQ(r.series().Column("frame_valid")[0], 1.0);
}

TEST(RecorderTest, FaultMapFollowsTheFieldList) {
  stack::ControllerFaults f;
  f.ticks = 7;
  f.stereo_invalid = 2;
  const auto list = FaultList(f);
  ASSERT_GE(list.size(), 14u);
  EXPECT_EQ(list[0], (std::pair<std::string, long>{"ticks", 7}));
  EXPECT_EQ(list[2].first, "ik_out_of_reach");
  EXPECT_EQ(list[8].first, "stance_aligned_ticks");
  EXPECT_EQ(list[13], (std::pair<std::string, long>{"stereo_invalid", 2}));
  std::set<std::string> names;
  for (const auto& [name, value] : list) EXPECT_TRUE(names.insert(name).second) << name;
}

}  // namespace
}  // namespace weaver::experiments
