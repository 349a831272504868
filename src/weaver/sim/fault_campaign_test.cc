#include "weaver/sim/fault_campaign.h"

#include <gtest/gtest.h>

#include <string>

#include "weaver/common/config.h"
#include "weaver/sim/scenario.h"

namespace weaver::sim {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseFaultCampaign(text, "faults.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ConfigError for:\n" << text;
  return "";
}

TEST(FaultCampaign, EveryCaseIsTheCourseWithItsFaults) {
  const FaultCampaignFile f = ParseFaultCampaign(
      "scenario: grass\nmode: combined\ncases:\n"
      "  - {name: blind, faults: [{kind: camera_blackout, segment: B}]}\n"
      "  - {name: imu, faults: [{kind: imu_dropout, at: 4}, {kind: power_loss, at: 5}]}\n",
      "faults.yaml");
  EXPECT_EQ(f.scenario, "grass");
  EXPECT_EQ(f.mode, "combined");
  ASSERT_EQ(f.cases.size(), 2u);
  const Scenario blind = ParseScenario(f.cases[0].scenario_text, "x");
  EXPECT_EQ(blind.name, "grass");
  EXPECT_EQ(blind.segments.size(), LoadScenario("grass").segments.size());
  ASSERT_EQ(blind.faults.size(), 1u);
  EXPECT_EQ(blind.faults[0].segment, "B");
  EXPECT_EQ(ParseScenario(f.cases[1].scenario_text, "x").faults.size(), 2u);
}

TEST(FaultCampaign, ProblemsNameTheCaseKeyAndValue) {
  const std::string head = "scenario: grass\nmode: combined\n";
  std::string msg = ErrorOf(head +
                            "cases:\n  - {name: a, faults: [{kind: dead_leg, at: 1, "
                            "target: 9}]}\n");
  EXPECT_NE(msg.find("cases[0] (a): faults[0].target: value '9'"), std::string::npos) << msg;
  msg = ErrorOf(head + "cases:\n  - {name: a, faults: []}\n  - {name: a, faults: []}\n");
  EXPECT_NE(msg.find("cases[1].name: value 'a' is used by another case"), std::string::npos) << msg;
  msg = ErrorOf(head + "cases:\n  - {name: ../x, faults: []}\n");
  EXPECT_NE(msg.find("cases[0].name: value '../x' must be"), std::string::npos) << msg;
  msg = ErrorOf(head + "colour: red\ncases:\n  - {name: a, faults: []}\n");
  EXPECT_NE(msg.find("colour: unknown key"), std::string::npos) << msg;
  msg = ErrorOf("scenario: nowhere.yaml\nmode: combined\ncases:\n  - {name: a, faults: []}\n");
  EXPECT_NE(msg.find("scenario: value 'nowhere.yaml' is not a built-in course"), std::string::npos)
      << msg;
  msg = ErrorOf(head + "cases: []\n");
  EXPECT_NE(msg.find("cases: expected a non-empty list"), std::string::npos) << msg;
}

}  // namespace
}  // namespace weaver::sim
