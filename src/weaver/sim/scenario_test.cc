#include "weaver/sim/scenario.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "weaver/common/config.h"

namespace weaver::sim {
namespace {

// Lengths in the built-in files are written with two decimals.
constexpr double kLengthTol = 1e-9;

const char* kGood = R"(
name: test
width: 1.0
seed: 3
waypoints: [[0, 0], [5, 0]]
segments:
  - {name: A, type: flat, length: 1.0, surface: wood}
  - {name: B, type: slope, length: 1.0, angle_deg: 10}
  - {name: C, type: blocks, length: 1.0, max_height: 0.2, block_size: 0.2}
  - {name: D, type: rough, length: 1.0, max_height: 0.05, feature_size: 0.1,
     grass: {height: 0.3, density: 100, drag: 1}}
)";

/// Parses `text` expecting a ConfigError; returns its full message.
std::string ErrorOf(const std::string& text, const std::string& source = "bad.yaml") {
  try {
    ParseScenario(text, source);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError for:\n" << text;
  return "";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

TEST(Scenario, ParsesAllSegmentTypes) {
  const Scenario s = ParseScenario(kGood, "good.yaml");
  EXPECT_EQ(s.name, "test");
  EXPECT_EQ(s.seed, 3u);
  ASSERT_EQ(s.segments.size(), 4u);
  EXPECT_EQ(s.segments[0].type, SegmentType::kFlat);
  EXPECT_DOUBLE_EQ(s.segments[0].friction, *SurfaceFriction("wood"));
  EXPECT_EQ(s.segments[1].type, SegmentType::kSlope);
  EXPECT_DOUBLE_EQ(s.segments[1].angle_deg, 10.0);
  EXPECT_EQ(s.segments[2].type, SegmentType::kBlocks);
  EXPECT_DOUBLE_EQ(s.segments[2].block_size, 0.2);
  EXPECT_EQ(s.segments[3].type, SegmentType::kRough);
  ASSERT_TRUE(s.segments[3].grass.has_value());
  EXPECT_DOUBLE_EQ(s.segments[3].grass->height, 0.3);
  EXPECT_FALSE(s.segments[2].grass.has_value());
  EXPECT_NEAR(s.length(), 4.0, kLengthTol);
  ASSERT_EQ(s.waypoints.size(), 2u);
  EXPECT_DOUBLE_EQ(s.waypoints[1].x(), 5.0);
}

TEST(Scenario, BuiltinTestbedMatchesFigure11) {
  const Scenario s = LoadScenario("testbed");
  EXPECT_EQ(s.source, "builtin:testbed");
  EXPECT_NEAR(s.length(), 8.6, kLengthTol);
  EXPECT_DOUBLE_EQ(s.width, 0.91);
  ASSERT_EQ(s.segments.size(), 7u);
  const char* names = "ABCDEFG";
  for (int i = 0; i < 7; ++i) EXPECT_EQ(s.segments[i].name, std::string(1, names[i]));
  EXPECT_EQ(s.segments[1].type, SegmentType::kSlope);
  EXPECT_DOUBLE_EQ(s.segments[2].max_height, 0.226);
  EXPECT_DOUBLE_EQ(s.segments[3].max_height, 0.056);
  EXPECT_DOUBLE_EQ(s.segments[4].max_height, 0.022);
  EXPECT_DOUBLE_EQ(s.segments[5].max_height, 0.144);
  EXPECT_EQ(s.waypoints.size(), 2u);
}

TEST(Scenario, BuiltinGrassHasGrassOverBAndC) {
  const Scenario s = LoadScenario("grass");
  ASSERT_EQ(s.segments.size(), 3u);
  EXPECT_EQ(s.segments[0].surface, "plastic");
  EXPECT_FALSE(s.segments[0].grass.has_value());
  ASSERT_TRUE(s.segments[1].grass.has_value());
  ASSERT_TRUE(s.segments[2].grass.has_value());
  EXPECT_GT(s.segments[1].max_height, s.segments[2].max_height);
}

TEST(Scenario, BuiltinNamesListed) {
  const auto names = BuiltinScenarioNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "testbed"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "grass"), names.end());
  EXPECT_TRUE(BuiltinScenarioText("nope").empty());
}

TEST(Scenario, LoadsUserFileByPath) {
  const std::string path = ::testing::TempDir() + "/weaver_user_scenario.yaml";
  std::ofstream(path) << kGood;
  const Scenario s = LoadScenario(path);
  EXPECT_EQ(s.source, path);
  EXPECT_EQ(s.segments.size(), 4u);
  std::remove(path.c_str());
}

TEST(Scenario, UnreadableFileNamesPathAndBuiltins) {
  try {
    LoadScenario("/nonexistent/course.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("/nonexistent/course.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("testbed"), std::string::npos) << msg;
  }
}

TEST(Scenario, UnknownKeyNamesPathAndValue) {
  const std::string msg =
      ErrorOf(Replace(kGood, "block_size: 0.2", "block_size: 0.2, colour: red"));
  EXPECT_NE(msg.find("bad.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("segments[2].colour: unknown key (value 'red')"), std::string::npos) << msg;
}

// Found by the scenario fuzzer (issue 14 item 5, tests/fuzz/regressions/scenario): a key that
// is not a scalar threw yaml-cpp's bad conversion instead of a ConfigError.
TEST(Scenario, KeyThatIsNotAScalarIsAnUnknownKey) {
  const std::string msg =
      ErrorOf(Replace(kGood, "block_size: 0.2", "block_size: 0.2, {surface: wood}: 1"));
  EXPECT_NE(msg.find("segments[2].{surface: wood}: unknown key (value '1')"), std::string::npos)
      << msg;
  EXPECT_NE(ErrorOf(std::string(kGood) + "[a, b]: c\n").find("[a, b]: unknown key (value 'c')"),
            std::string::npos);
}

TEST(Scenario, MissingKeyNamed) {
  const std::string msg = ErrorOf(Replace(kGood, ", max_height: 0.05", ""));
  EXPECT_NE(msg.find("segments[3].max_height: missing key"), std::string::npos) << msg;
  EXPECT_NE(ErrorOf(Replace(kGood, "seed: 3\n", "")).find("seed: missing key"), std::string::npos);
}

TEST(Scenario, WrongTypeNamesValue) {
  const std::string msg = ErrorOf(Replace(kGood, "angle_deg: 10", "angle_deg: steep"));
  EXPECT_NE(msg.find("segments[1].angle_deg: expected a number [deg], got 'steep'"),
            std::string::npos)
      << msg;
  const std::string msg2 = ErrorOf(Replace(kGood, "[5, 0]", "[5, x]"));
  EXPECT_NE(msg2.find("waypoints[1][1]: expected a number [m], got 'x'"), std::string::npos)
      << msg2;
}

TEST(Scenario, OutOfRangeNamesValueAndRange) {
  const std::string msg = ErrorOf(Replace(kGood, "max_height: 0.2,", "max_height: 0.9,"));
  EXPECT_NE(msg.find("segments[2].max_height: value '0.9' is out of range [0.001, 0.5] m"),
            std::string::npos)
      << msg;
}

TEST(Scenario, StonesAreParsedAndValidated) {
  const std::string with_stones =
      Replace(kGood, "grass: {height: 0.3, density: 100, drag: 1}}",
              "grass: {height: 0.3, density: 100, drag: 1}, stones: {density: 12, size_min: 0.02, "
              "size_max: 0.04}}");
  const Scenario sc = ParseScenario(with_stones, "s.yaml");
  ASSERT_TRUE(sc.segments[3].stones.has_value());
  EXPECT_DOUBLE_EQ(sc.segments[3].stones->density, 12.0);
  EXPECT_DOUBLE_EQ(sc.segments[3].stones->rock_density, 2650.0);
  EXPECT_FALSE(sc.segments[0].stones.has_value());
  const std::string msg = ErrorOf(Replace(with_stones, "size_max: 0.04", "size_max: 0.01"));
  EXPECT_NE(msg.find("segments[3].stones.size_max: value 0.01"), std::string::npos) << msg;
  const std::string msg2 = ErrorOf(Replace(with_stones, "density: 12,", "density: 900,"));
  EXPECT_NE(msg2.find("segments[3].stones.density: value '900' is out of range"), std::string::npos)
      << msg2;
  const std::string msg3 = ErrorOf(Replace(with_stones, "size_min: 0.02,", "colour: 3,"));
  EXPECT_NE(msg3.find("segments[3].stones.colour"), std::string::npos) << msg3;
}

TEST(Scenario, SlopeProfileIsOptionalAndValidated) {
  const std::string head = "name: p\nwidth: 0.9\nseed: 1\nwaypoints: [[0, 0], [2, 0]]\nsegments:\n";
  const Scenario ok =
      ParseScenario(head +
                        "  - {name: a, type: slope, angle_deg: 10, length: 1}\n"
                        "  - {name: b, type: slope, profile: cross, angle_deg: 40, length: 1}\n",
                    "ok.yaml");
  EXPECT_EQ(ok.segments[0].profile, SlopeProfile::kRidge);
  EXPECT_EQ(ok.segments[1].profile, SlopeProfile::kCross);
  try {
    ParseScenario(
        head + "  - {name: a, type: slope, profile: sideways, angle_deg: 10, length: 1}\n",
        "bad.yaml");
    FAIL() << "profile 'sideways' accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("segments[0].profile: value 'sideways'"),
              std::string::npos)
        << e.what();
  }
}

TEST(Scenario, UnknownSegmentTypeAndSurface) {
  const std::string msg = ErrorOf(Replace(kGood, "type: slope", "type: stairs"));
  EXPECT_NE(msg.find("segments[1].type: value 'stairs' is not one of"), std::string::npos) << msg;
  const std::string msg2 = ErrorOf(Replace(kGood, "surface: wood", "surface: ice"));
  EXPECT_NE(msg2.find("segments[0].surface: value 'ice' is not one of"), std::string::npos) << msg2;
}

TEST(Scenario, ReportsAllProblemsAtOnce) {
  std::string text = Replace(kGood, "width: 1.0", "width: -1");
  text = Replace(text, "drag: 1", "drag: lots");
  text = Replace(text, "length: 1.0, surface", "length: 0, surface");
  try {
    ParseScenario(text, "many.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 3u) << e.what();
    const std::string msg = e.what();
    EXPECT_NE(msg.find("width: value '-1'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("segments[3].grass.drag: expected a number"), std::string::npos) << msg;
    EXPECT_NE(msg.find("segments[0].length: value '0'"), std::string::npos) << msg;
  }
}

TEST(Scenario, DuplicateSegmentNameAndSyntaxError) {
  const std::string msg = ErrorOf(Replace(kGood, "{name: B,", "{name: A,"));
  EXPECT_NE(msg.find("segments[1].name: value 'A' is used by another segment"), std::string::npos)
      << msg;
  EXPECT_NE(ErrorOf("name: [unclosed").find("YAML syntax error"), std::string::npos);
}

TEST(Scenario, FaultsAreParsedAndStrictlyValidated) {
  const std::string with_faults = std::string(kGood) +
                                  "faults:\n"
                                  "  - {kind: imu_dropout, at: 4.0, duration: 0.5}\n"
                                  "  - {kind: camera_noise, segment: D, magnitude: 30}\n"
                                  "  - {kind: dead_leg, at: 2, target: 5}\n";
  const Scenario sc = ParseScenario(with_faults, "f.yaml");
  ASSERT_EQ(sc.faults.size(), 3u);
  EXPECT_EQ(sc.faults[0].spec.kind, stack::FaultKind::kImuDropout);
  EXPECT_DOUBLE_EQ(sc.faults[0].spec.at_s, 4.0);
  EXPECT_DOUBLE_EQ(sc.faults[0].spec.duration_s, 0.5);
  EXPECT_EQ(sc.faults[1].segment, "D");
  EXPECT_DOUBLE_EQ(sc.faults[1].spec.magnitude, 30.0);
  EXPECT_GT(sc.faults[1].spec.duration_s, 1e6);  // to the end
  EXPECT_EQ(sc.faults[2].spec.target, 5);
  EXPECT_TRUE(ParseScenario(kGood, "g.yaml").faults.empty());
  const auto bad = [&](const std::string& entry) {
    return ErrorOf(std::string(kGood) + "faults:\n  - " + entry + "\n");
  };
  std::string msg = bad("{kind: cosmic_ray, at: 1}");
  EXPECT_NE(msg.find("faults[0].kind: value 'cosmic_ray' is not one of {camera_blackout"),
            std::string::npos)
      << msg;
  msg = bad("{kind: imu_dropout}");
  EXPECT_NE(msg.find("faults[0]: needs exactly one of 'at'"), std::string::npos) << msg;
  msg = bad("{kind: imu_dropout, at: 1, segment: A}");
  EXPECT_NE(msg.find("needs exactly one of"), std::string::npos) << msg;
  msg = bad("{kind: imu_dropout, segment: Z}");
  EXPECT_NE(msg.find("faults[0].segment: value 'Z' is not a segment"), std::string::npos) << msg;
  msg = bad("{kind: dead_leg, at: 1, target: 7}");
  EXPECT_NE(msg.find("faults[0].target: value '7' is not a leg (paper number) in [1, 6]"),
            std::string::npos)
      << msg;
  msg = bad("{kind: bus_timeout, at: 1}");
  EXPECT_NE(msg.find("faults[0].target: missing key"), std::string::npos) << msg;
  msg = bad("{kind: camera_noise, at: 1, magnitude: 300}");
  EXPECT_NE(msg.find("faults[0].magnitude: value '300' is out of range [0, 255] grey levels"),
            std::string::npos)
      << msg;
  msg = bad("{kind: power_loss, at: 1, magnitude: 2}");
  EXPECT_NE(msg.find("faults[0].magnitude: unknown key"), std::string::npos) << msg;
  msg = bad("{kind: power_loss, at: -1}");
  EXPECT_NE(msg.find("faults[0].at: value '-1' is out of range"), std::string::npos) << msg;
  msg = ErrorOf(std::string(kGood) + "faults: {kind: power_loss}\n");
  EXPECT_NE(msg.find("faults: expected a list of faults"), std::string::npos) << msg;
}

}  // namespace
}  // namespace weaver::sim
