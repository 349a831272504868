#include "weaver/experiments/report.h"

#include <gtest/gtest.h>

#include <cmath>

#include "weaver/common/types.h"
#include "weaver/experiments/aggregate.h"
#include "weaver/experiments/slope_table.h"
#include "weaver/experiments/trajectory_error.h"

namespace weaver::experiments {
namespace {

Timeseries Walk(double v, double power) {
  Timeseries ts({"t", "x", "power", "roll", "pitch", "roll_rate", "pitch_rate", "c_virt",
                 "f_stride", "h_stride", "r_e", "r_p", "r_ep", "source"});
  for (double t = 0; t < 20.0; t += 0.05) {
    ts.Append({t, v * t, power, 0.02 * std::sin(3 * t), 0.01, 0.06 * std::cos(3 * t), 0.0, 1060.0,
               0.6, 0.0989, 0.3, 0.5, 0.5, 2.0});
  }
  return ts;
}

TEST(ReportTest, BinnedCotMatchesEquation23PerBin) {
  const Timeseries a = Walk(0.2, 100.0), b = Walk(0.2, 140.0);
  const BinnedSeries s = BinCot({&a, &b}, 4.0, 0.5, 10.0);
  ASSERT_EQ(s.x.size(), 8u);
  // Mean over runs of P / (m g v): (100 + 140) / 2 / (10 * 9.81 * 0.2).
  EXPECT_NEAR(s.mean[3], 120.0 / (10.0 * kGravity * 0.2), 1e-6);
  EXPECT_NEAR(s.std[3], std::sqrt(2.0) * 20.0 / (10.0 * kGravity * 0.2), 1e-6);
}

TEST(ReportTest, ColumnInPercentOfRange) {
  const Timeseries a = Walk(0.2, 100.0);
  const BinnedSeries s = BinColumn({&a}, "f_stride", 4.0, 0.5, 0.6, 1.1, true);
  EXPECT_NEAR(s.mean[0], 0.0, 1e-12);
  const BinnedSeries h = BinColumn({&a}, "h_stride", 4.0, 0.5, 0.0231, 0.1318, false);
  EXPECT_NEAR(h.mean[2], 0.0989, 1e-12);
}

TEST(ReportTest, HtmlIsSelfContainedAndHasTablesAndFigures) {
  std::vector<RunRecord> records;
  ReportInput in;
  in.title = "testbed";
  in.segments = {{"A", 0.0, 2.0}, {"B", 2.0, 4.0}};
  for (const char* mode : {"non-adaptive", "exteroceptive"}) {
    RunSummary s;
    s.mode = mode;
    s.scenario = "testbed";
    s.outcome = RunOutcome::kFinished;
    s.cot_mean = 40;
    for (const auto& seg : in.segments) {
      SegmentMetrics m;
      m.name = seg.name;
      m.visited = true;
      m.cot_mean = 40;
      m.var_roll = 1e-3;
      m.var_pitch = 1e-3;
      s.segments.push_back(m);
    }
    records.push_back({mode, 1, "d", s, ""});
    in.runs.push_back({mode, 1, true, Walk(0.2, 100.0)});
  }
  in.experiment_json =
      AggregateExperiment("testbed", 1, "non-adaptive", {"non-adaptive", "exteroceptive"}, records);
  in.notes = {"odometry: ground-truth pose"};
  const std::string html = BuildReportHtml(in);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("<ellipse"), std::string::npos);
  EXPECT_NE(html.find("Tables 3/4 style"), std::string::npos);
  EXPECT_NE(html.find("<th>CoT reduction [%]</th>"), std::string::npos);  // finished runs: a table
  EXPECT_EQ(html.find("Not computed: the criteria"), std::string::npos);
  EXPECT_NE(html.find("odometry: ground-truth pose"), std::string::npos);
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org/2000/svg"));  // no external refs
  EXPECT_EQ(html.find("<script"), std::string::npos);
  // The raw JSON is behind a link, not dumped into the page.
  EXPECT_NE(html.find("<a href='experiment.json'>"), std::string::npos);
  EXPECT_EQ(html.find("\"reductions\""), std::string::npos);
  EXPECT_NE(html.find("Figure 14 style"), std::string::npos);
  EXPECT_NE(html.find("exteroceptive: proprio. branch"), std::string::npos);
  EXPECT_EQ(html.find("course profile"), std::string::npos);  // none given
  // Navigation on ground truth: the odometry section says there is nothing to report.
  EXPECT_NE(html.find("Navigation on ground truth: no odometry error to report."),
            std::string::npos);
  // No ramps, no slope figures.
  EXPECT_EQ(html.find("id='slope-table'"), std::string::npos);
  EXPECT_EQ(html.find("id='torque-cot-vs-slope'"), std::string::npos);
  EXPECT_EQ(html.find("id='force-ellipsoid'"), std::string::npos);
}

// Number of <svg elements between `from` and the next <h2 (or the end).
std::size_t SvgsInSection(const std::string& html, const std::string& from) {
  const std::size_t begin = html.find(from);
  if (begin == std::string::npos) return 0;
  const std::size_t end = html.find("<h2", begin + 1);
  std::size_t n = 0;
  for (std::size_t at = html.find("<svg", begin); at < end; at = html.find("<svg", at + 1)) ++n;
  return n;
}

TEST(ReportTest, SlopeExperimentShowsItsTableAndBothFigures) {
  const std::vector<SlopeSegment> course = {{"flat", "level", 0.0},
                                            {"up10", "up", 10.0},
                                            {"down10", "down", 10.0},
                                            {"across10", "cross", 10.0}};
  ReportInput in;
  in.title = "slopes";
  in.segments = {
      {"flat", 0.0, 1.0}, {"up10", 1.0, 2.0}, {"down10", 2.0, 3.0}, {"across10", 3.0, 4.0}};
  std::vector<RunRecord> records;
  for (const char* set : {"aligned", "vertical"}) {
    RunSummary s;
    s.mode = set;
    s.outcome = RunOutcome::kTimeout;
    for (const auto& seg : in.segments) {
      SegmentMetrics m;
      m.name = seg.name;
      m.visited = m.crossed = true;
      m.cot_mean = 20;
      m.distance_m = m.time_s = 1.0;
      m.nesm_mean = m.nesm_min = 0.03;
      s.segments.push_back(m);
      SegmentPhysics p;
      p.name = seg.name;
      p.time_s = 1.0;
      p.torque_by_joint[2] = {1.0, 1.2, 3.0};
      s.physics.push_back(p);
    }
    records.push_back({set, 1, "d", s, ""});
    in.runs.push_back({set, 1, false, Walk(0.2, 100.0)});
  }
  in.experiment_json =
      AggregateExperiment("slopes", 1, "aligned", {"aligned", "vertical"}, records, course);
  StrokeVariant aligned{"aligned", {}, true}, vertical{"vertical", {}, true};
  vertical.inclination.foot_orientation = control::FootOrientationMode::kVertical;
  in.stroke_request.variants = {aligned, vertical};
  in.stroke_request.legs = {LegId::kLeftMiddle};  // not the figure's default leg (LF)
  in.strokes = AnalyseStanceStrokes(model::RobotModel(model::RobotConfig{}), in.stroke_request);
  const std::string html = BuildReportHtml(in);
  EXPECT_NE(html.find("id='slope-table'"), std::string::npos);
  EXPECT_NE(html.find("highest slope crossed [deg]"), std::string::npos);
  EXPECT_NE(html.find("femur torque: mean | peak [N m]"), std::string::npos);
  // CoT and five joint types, for the up, down and cross ramps.
  EXPECT_EQ(SvgsInSection(html, "id='torque-cot-vs-slope'"), 18u);
  EXPECT_NE(html.find("cross: femur mean |tau| [N m]"), std::string::npos);
  // Alignment, torque per newton and (2) for three slopes, then one drawing per set and slope.
  EXPECT_EQ(SvgsInSection(html, "id='force-ellipsoid'"), 9u + 6u);
  EXPECT_NE(html.find("30 deg: alignment |a.g|"), std::string::npos);
  EXPECT_NE(html.find("id='force-ellipsoid-drawing'"), std::string::npos);
  EXPECT_NE(html.find("Leg LM (paper leg 2)"), std::string::npos);  // the one analysed
  // No run finished: the Tables 3/4 criteria say why they are missing instead of dashes.
  EXPECT_NE(html.find("Not computed: the criteria compare finished runs"), std::string::npos);
  EXPECT_EQ(html.find("<th>CoT reduction [%]</th>"), std::string::npos);
}

TEST(ReportTest, LinksViewersShowsPicturesAndProfile) {
  ReportInput in;
  in.title = "t";
  in.segments = {{"A", 0.0, 2.0}, {"B", 2.0, 4.0}};
  RunSummary s;
  s.mode = "combined";
  s.outcome = RunOutcome::kFinished;
  std::vector<RunRecord> records = {{"combined", 1, "d", s, ""}};
  in.experiment_json = AggregateExperiment("t", 1, "combined", {"combined"}, records);
  in.runs.push_back({"combined", 1, true, Walk(0.2, 100.0)});
  in.run_links = {{"combined seed 1", "runs/combined-seed1/viewer.html", "finished"}};
  in.pictures = {{"A", "segment A at t = 3.0 s", {0x89, 'P', 'N', 'G'}}};
  in.profile.x = {0.0, 1.0, 2.0, 3.0, 4.0};
  in.profile.z_mid = {0.0, 0.0, 0.1, 0.05, 0.0};
  in.profile.z_max = {0.0, 0.02, 0.2, 0.1, 0.0};
  const std::string html = BuildReportHtml(in);
  EXPECT_NE(html.find("<a href='runs/combined-seed1/viewer.html'>combined seed 1</a> (finished)"),
            std::string::npos);
  EXPECT_NE(html.find("src='data:image/png;base64,iVBORw=='"), std::string::npos);
  EXPECT_NE(html.find("segment A at t = 3.0 s"), std::string::npos);
  // Under both along-course figures.
  const std::size_t first = html.find("course profile");
  ASSERT_NE(first, std::string::npos);
  EXPECT_NE(html.find("course profile", first + 1), std::string::npos);
}

TEST(ReportTest, BranchShareCountsTheProprioceptiveSamples) {
  Timeseries ts({"t", "x", "source"});
  for (int i = 0; i < 40; ++i) ts.Append({0.1 * i, 0.05 * i, i % 4 == 0 ? 2.0 : 1.0});
  const BinnedSeries s = BinShare({&ts}, "source", 2.0, 2.0, 1.0);
  ASSERT_EQ(s.mean.size(), 2u);
  EXPECT_NEAR(s.mean[0], 0.25, 1e-12);
  EXPECT_NEAR(s.mean[1], 0.25, 1e-12);
}

TEST(ReportTest, TimeseriesCsvRoundTripAndErrors) {
  const Timeseries a = Walk(0.2, 100.0);
  const Timeseries b = Timeseries::FromCsv(a.ToCsv());
  ASSERT_EQ(b.rows(), a.rows());
  EXPECT_NEAR(b.Column("x")[10], a.Column("x")[10], 1e-6);
  EXPECT_THROW(Timeseries::FromCsv("a,b\n1,2\n3\n"), std::runtime_error);
  EXPECT_THROW(Timeseries::FromCsv("a,b\n1,x\n"), std::runtime_error);
}

// Walk() with the pose columns and an estimate drifting sideways by `drift` of the distance.
Timeseries DriftingWalk(double v, double drift) {
  const Timeseries walk = Walk(v, 100.0);
  std::vector<std::string> names = walk.names();
  for (const char* extra : {"y", "z", "yaw", "est_x", "est_y", "est_z", "est_yaw", "est_valid"}) {
    names.emplace_back(extra);
  }
  Timeseries ts(names);
  for (std::size_t i = 0; i < walk.rows(); ++i) {
    std::vector<double> row;
    for (const std::string& name : walk.names()) row.push_back(walk.Column(name)[i]);
    const double x = walk.Column("x")[i];
    for (double value : {0.0, 0.2, 0.0, x, drift * x, 0.2, 0.0, 1.0}) row.push_back(value);
    ts.Append(row);
  }
  return ts;
}

TEST(ReportTest, OdometrySectionComparesDriftWithThePaper) {
  std::vector<RunRecord> records;
  ReportInput in;
  in.title = "testbed";
  in.segments = {{"A", 0.0, 4.0}};
  for (int seed : {1, 2}) {
    RunSummary s;
    s.mode = "non-adaptive";
    s.scenario = "testbed";
    s.seed = seed;
    s.outcome = RunOutcome::kFinished;
    const Timeseries ts = DriftingWalk(0.2, 0.01 * seed);
    const TrajectoryPair pair = TrajectoriesFromSeries(ts);
    s.odometry.source = "leg-inertial";
    s.odometry.evaluated = true;
    s.odometry.errors = EvaluateTrajectory(pair.estimate, pair.truth);
    s.odometry.front_end.leg_velocity_checked = 50;
    s.odometry.front_end.leg_velocity_forward_ratio = seed == 1 ? 1.0 : 1.1;
    records.push_back({"non-adaptive", seed, "d", s, ""});
    in.runs.push_back({"non-adaptive", seed, true, ts});
  }
  in.experiment_json = AggregateExperiment("testbed", 2, "non-adaptive", {"non-adaptive"}, records);
  const std::string html = BuildReportHtml(in);
  const std::string section = "<h2>Odometry: the navigation estimate against ground truth</h2>";
  ASSERT_NE(html.find(section), std::string::npos);
  EXPECT_NE(html.find("<td>OKVIS</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>1.50 &plusmn; 0.71</td>"), std::string::npos);    // drift 1 % and 2 %
  EXPECT_NE(html.find("<td>1.050 &plusmn; 0.071</td>"), std::string::npos);  // legs 1.0, 1.1
  EXPECT_EQ(html.find("no odometry error to report"), std::string::npos);
  // The first run from above and the error over distance of both runs.
  EXPECT_EQ(SvgsInSection(html, section), 2u);
  EXPECT_NE(html.find("(b) start-anchored error, 2 run(s)"), std::string::npos);
}

}  // namespace
}  // namespace weaver::experiments
