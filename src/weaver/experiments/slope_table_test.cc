#include "weaver/experiments/slope_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

namespace weaver::experiments {
namespace {

constexpr double kRounding = 1e-12;

// A course: level start, up 10, level top, up 20, cross 30.
std::vector<SlopeSegment> Course() {
  return {{"start", "level", 0.0},
          {"up10", "up", 10.0},
          {"top", "level", 0.0},
          {"up20", "up", 20.0},
          {"across30", "cross", 30.0}};
}

// One segment of a synthetic run: crossed or not, with its metrics and physics. Torques scale
// with `k` per joint type (coxa k, coxa_t 2k, ...).
void AddSegment(RunSummary* s, const std::string& name, bool crossed, double cot, double distance,
                double time, double k, double copper, double nesm_mean, double nesm_min,
                double slip_m, double stance_time) {
  SegmentMetrics m;
  m.name = name;
  m.visited = true;
  m.crossed = crossed;
  m.cot_mean = cot;
  m.distance_m = distance;
  m.time_s = time;
  m.nesm_mean = nesm_mean;
  m.nesm_min = nesm_min;
  s->segments.push_back(m);
  SegmentPhysics p;
  p.name = name;
  p.time_s = time;
  p.distance_m = distance;
  p.stance_slip_m = slip_m;
  p.stance_time_s = stance_time;
  p.power_w.copper = copper;
  for (std::size_t j = 0; j < kJointsPerLeg; ++j) {
    const double c = k * static_cast<double>(j + 1);
    p.torque_by_joint[j] = {c, 1.5 * c, 4.0 * c};
  }
  s->physics.push_back(p);
}

// Run of set `set`: crosses start..up20 (up20 only when `steep`), stops on across30.
RunSummary MakeRun(const std::string& set, bool steep, double scale, RunOutcome outcome) {
  RunSummary s;
  s.mode = set;
  s.outcome = outcome;
  AddSegment(&s, "start", false, 30.0, 0.5, 3.0, scale, 80.0, 0.05, 0.04, 0.01, 9.0);
  AddSegment(&s, "up10", true, 20.0, 1.0, 10.0, scale, 100.0, 0.04, 0.03, 0.02, 30.0);
  AddSegment(&s, "top", true, 15.0, 0.5, 5.0, scale, 90.0, 0.05, 0.045, 0.01, 15.0);
  AddSegment(&s, "up20", steep, 30.0, steep ? 1.0 : 0.4, 20.0, 2.0 * scale, 140.0, 0.03, 0.01, 0.06,
             60.0);
  AddSegment(&s, "across30", false, 60.0, 0.2, 10.0, 3.0 * scale, 200.0, 0.02, -0.01, 0.1, 30.0);
  return s;
}

TEST(SlopeTableTest, CombiningSegmentsWeighsCotByDistanceAndTorqueByTime) {
  const RunSummary s = MakeRun("a", true, 1.0, RunOutcome::kTimeout);
  const SlopeFigures f = CombineSegments(s, {"up10", "up20", "across30"});
  EXPECT_EQ(f.segments, 2);  // across30 was not crossed
  // (23) of up10 + up20: (20 x 1 + 30 x 1) / 2.
  EXPECT_NEAR(f.cot, 25.0, kRounding);
  // Time weights 10 s and 20 s; the coxa's mean |tau| is 1 and 2, its RMS 1.5 and 3.
  EXPECT_NEAR(f.torque[0].mean, (1.0 * 10 + 2.0 * 20) / 30, kRounding);
  EXPECT_NEAR(f.torque[0].rms, std::sqrt((1.5 * 1.5 * 10 + 3.0 * 3.0 * 20) / 30), kRounding);
  EXPECT_NEAR(f.torque[4].peak, 4.0 * 2.0 * 5.0, kRounding);
  EXPECT_NEAR(f.copper_w, (100.0 * 10 + 140.0 * 20) / 30, kRounding);
  EXPECT_NEAR(f.nesm_mean, (0.04 * 10 + 0.03 * 20) / 30, kRounding);
  EXPECT_NEAR(f.nesm_min, 0.01, kRounding);
  EXPECT_NEAR(f.slip_m, 0.08, kRounding);
  EXPECT_NEAR(f.slip_speed, 0.08 / 90.0, kRounding);
  EXPECT_NEAR(f.distance_m, 2.0, kRounding);

  const SlopeFigures none = CombineSegments(s, {"across30"});
  EXPECT_EQ(none.segments, 0);
  EXPECT_TRUE(std::isnan(none.cot));
  EXPECT_TRUE(std::isnan(none.torque[2].mean));
}

TEST(SlopeTableTest, HighestSlopeCrossedCountsRampsOnly) {
  EXPECT_DOUBLE_EQ(HighestSlopeCrossed(MakeRun("a", true, 1.0, RunOutcome::kTimeout), Course()),
                   20.0);
  EXPECT_DOUBLE_EQ(HighestSlopeCrossed(MakeRun("a", false, 1.0, RunOutcome::kTimeout), Course()),
                   10.0);
  RunSummary flat_only;
  AddSegment(&flat_only, "top", true, 15.0, 0.5, 5.0, 1.0, 90.0, 0.05, 0.04, 0.01, 15.0);
  EXPECT_DOUBLE_EQ(HighestSlopeCrossed(flat_only, Course()), 0.0);
}

// Two sets: "aligned" climbs up20 in both runs, "vertical" in one of two and falls in the other.
// The common ramps are those every run crossed (up10 only), the table's figures are over them.
TEST(SlopeTableTest, TablePerSetFromSyntheticSummaries) {
  const std::vector<RunRecord> runs = {
      {"aligned", 1, "d1", MakeRun("aligned", true, 1.0, RunOutcome::kTimeout), ""},
      {"aligned", 2, "d2", MakeRun("aligned", true, 1.2, RunOutcome::kTimeout), ""},
      {"vertical", 1, "d3", MakeRun("vertical", true, 0.8, RunOutcome::kTimeout), ""},
      {"vertical", 2, "d4", MakeRun("vertical", false, 0.8, RunOutcome::kFell), ""},
      {"vertical", 3, "d5", std::nullopt, "crashed"},
  };
  const std::vector<std::string> sets = {"aligned", "vertical"};
  EXPECT_EQ(CommonRamps(runs, sets, Course()), std::vector<std::string>{"up10"});
  nlohmann::json j;
  AddSlopeTables(runs, sets, Course(), &j);
  EXPECT_EQ(j["slopes"]["common_ramps"], nlohmann::json::array({"up10"}));
  EXPECT_EQ(j["slopes"]["segments"].size(), 5u);

  const auto& a = j["sets"]["aligned"]["slopes"];
  EXPECT_EQ(a["runs"], 2);
  EXPECT_EQ(a["fell"], 0);
  EXPECT_DOUBLE_EQ(a["highest_slope_deg"]["mean"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(a["highest_slope_deg"]["min"].get<double>(), 20.0);
  // Over up10: coxa mean |tau| 1.0 and 1.2, femur (third type) peak 12 and 14.4.
  const auto& coxa = a["common"]["torque_by_joint"]["coxa"];
  EXPECT_NEAR(coxa["mean"]["mean"].get<double>(), 1.1, kRounding);
  EXPECT_NEAR(coxa["mean"]["std"].get<double>(), std::sqrt(0.02), kRounding);
  EXPECT_NEAR(a["common"]["torque_by_joint"]["femur"]["peak"]["mean"].get<double>(), 13.2,
              kRounding);
  EXPECT_NEAR(a["common"]["torque_by_joint"]["femur"]["peak_max"].get<double>(), 14.4, kRounding);
  EXPECT_NEAR(a["common"]["cot"]["mean"].get<double>(), 20.0, kRounding);
  EXPECT_NEAR(a["common"]["nesm_min"]["lowest"].get<double>(), 0.03, kRounding);

  const auto& v = j["sets"]["vertical"]["slopes"];
  EXPECT_EQ(v["runs"], 2);  // the crashed run wrote no summary
  EXPECT_EQ(v["fell"], 1);
  EXPECT_DOUBLE_EQ(v["highest_slope_deg"]["mean"].get<double>(), 15.0);
  EXPECT_DOUBLE_EQ(v["highest_slope_deg"]["min"].get<double>(), 10.0);
  EXPECT_EQ(v["highest_slope_deg"]["per_run"], nlohmann::json::array({20.0, 10.0}));

  // By segment: the level group first (top only: start was never crossed), then each ramp;
  // up20 has one vertical run, across30 none.
  const auto& rows = v["by_segment"];
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0]["profile"], "level");
  EXPECT_DOUBLE_EQ(rows[0]["angle_deg"].get<double>(), 0.0);
  EXPECT_NEAR(rows[0]["cot"]["mean"].get<double>(), 15.0, kRounding);
  EXPECT_EQ(rows[2]["name"], "up20");
  EXPECT_EQ(rows[2]["runs"], 1);
  EXPECT_EQ(rows[3]["name"], "across30");
  EXPECT_EQ(rows[3]["profile"], "cross");
  EXPECT_EQ(rows[3]["runs"], 0);
  EXPECT_TRUE(rows[3]["cot"]["mean"].is_null());
}

TEST(SlopeTableTest, NoTableWithoutRamps) {
  nlohmann::json j = nlohmann::json::object();
  AddSlopeTables({}, {"a"}, {{"start", "level", 0.0}, {"ridge", "ridge", 15.0}}, &j);
  EXPECT_TRUE(j.empty());
}

}  // namespace
}  // namespace weaver::experiments
