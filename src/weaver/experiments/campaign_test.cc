#include "weaver/experiments/campaign.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <fstream>
#include <random>

#include "weaver/common/config.h"
#include "weaver/experiments/campaign_backends.h"
#include "weaver/experiments/run_summary.h"

namespace weaver::experiments {
namespace {

namespace fs = std::filesystem;

class CampaignTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("weaver_campaign_test_" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static Campaign TwoModes() {
    return MakeExperimentCampaign("testbed", "testbed", {"non-adaptive", "exteroceptive"}, 3, 5,
                                  "non-adaptive", "", 12.5);
  }
  void WriteFile(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
  }
  fs::path dir_;
};

TEST_F(CampaignTest, ExperimentCampaignListsModesTimesSeedsWithStableIds) {
  const Campaign c = TwoModes();
  ASSERT_EQ(c.entries.size(), 6u);
  EXPECT_EQ(c.entries[0].id, "non-adaptive-seed5");
  EXPECT_EQ(c.entries[2].id, "non-adaptive-seed7");
  EXPECT_EQ(c.entries[3].id, "exteroceptive-seed5");
  EXPECT_EQ(c.entries[3].mode, "exteroceptive");
  EXPECT_EQ(c.entries[3].set, "exteroceptive");
  EXPECT_DOUBLE_EQ(c.entries[5].max_time_s, 12.5);
  EXPECT_EQ(c.runs_per_set, 3);
}

TEST_F(CampaignTest, ManifestRoundTripsThroughJson) {
  Campaign c = TwoModes();
  c.entries[1].overrides = {"adaptation.c_virt_const=2000", "gait.duty_factor=0.5"};
  c.entries[1].config_path = "/tmp/x.yaml";
  const Campaign back = CampaignFromJson(CampaignToJson(c), "m.json");
  ASSERT_EQ(back.entries.size(), c.entries.size());
  EXPECT_EQ(back.entries[1].overrides, c.entries[1].overrides);
  EXPECT_EQ(back.entries[1].config_path, "/tmp/x.yaml");
  EXPECT_EQ(back.sets, c.sets);
  EXPECT_EQ(back.baseline, "non-adaptive");
  EXPECT_EQ(CampaignToJson(back), CampaignToJson(c));
}

TEST_F(CampaignTest, WriteAndReadManifestInADirectory) {
  const Campaign c = TwoModes();
  WriteManifest(dir_, c);
  EXPECT_TRUE(fs::exists(dir_ / "manifest.json"));
  EXPECT_FALSE(fs::exists(dir_ / "manifest.json.tmp"));
  EXPECT_EQ(CampaignToJson(ReadManifest(dir_)), CampaignToJson(c));
}

TEST_F(CampaignTest, MalformedManifestsNameTheKeyAndValue) {
  const auto message = [](const std::string& text) {
    try {
      CampaignFromJson(text, "bad.json");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{not json").find("bad.json"), std::string::npos);
  EXPECT_NE(message(R"({"version": 7})").find("version: value 7"), std::string::npos);
  Campaign c = TwoModes();
  std::string text = CampaignToJson(c);
  const auto replace = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  EXPECT_NE(message(replace("\"mode\": \"exteroceptive\"", "\"mode\": \"turbo\""))
                .find("entries[3].mode: value 'turbo'"),
            std::string::npos);
  EXPECT_NE(message(replace("\"id\": \"non-adaptive-seed6\"", "\"id\": \"non-adaptive-seed5\""))
                .find("used twice"),
            std::string::npos);
  EXPECT_NE(message(replace("\"id\": \"non-adaptive-seed6\"", "\"id\": \"../escape\""))
                .find("not usable as a directory name"),
            std::string::npos);
  EXPECT_NE(message(replace("\"seed\": 5", "\"seed\": \"five\"")).find("wrong type"),
            std::string::npos);
  EXPECT_NE(message(R"({"version": 1})").find("entries: missing"), std::string::npos);
}

TEST_F(CampaignTest, EntryStateComesFromTheRunDirectory) {
  const Campaign c = TwoModes();
  const CampaignEntry& e = c.entries[0];
  EXPECT_EQ(EntryStateOf(dir_, e), EntryState::kMissing);
  // A summary without an exit code: still running, or killed with the campaign.
  RunSummary s;
  s.scenario = "testbed";
  s.mode = e.mode;
  s.seed = e.seed;
  s.outcome = RunOutcome::kFell;
  WriteFile(EntryDir(dir_, e) / "summary.json", ToJson(s));
  EXPECT_EQ(EntryStateOf(dir_, e), EntryState::kMissing);
  WriteExitCode(dir_, e, 0);  // wait status of a normal exit with code 0
  EXPECT_EQ(EntryStateOf(dir_, e), EntryState::kFinished);  // fell, but has results
  WriteFile(EntryDir(dir_, e) / "summary.json", "{truncated");
  EXPECT_EQ(EntryStateOf(dir_, e), EntryState::kFailed);
  const CampaignEntry& f = c.entries[1];
  WriteExitCode(dir_, f, 6);  // killed by SIGABRT
  EXPECT_EQ(EntryStateOf(dir_, f), EntryState::kFailed);
  EXPECT_NE(EntryError(dir_, f).find("signal 6"), std::string::npos);
  const std::vector<std::size_t> todo =
      EntriesIn(dir_, c, {EntryState::kFailed, EntryState::kMissing});
  EXPECT_EQ(todo.size(), 6u);
  ClearEntry(dir_, f);
  EXPECT_EQ(EntryStateOf(dir_, f), EntryState::kMissing);
}

TEST_F(CampaignTest, RunArgumentsCarryEverythingTheEntrySays) {
  Campaign c = TwoModes();
  c.entries[0].overrides = {"adaptation.f_stride_const=0.7"};
  c.entries[0].config_path = "/cfg.yaml";
  const std::vector<std::string> args = RunArguments(dir_, c.entries[0]);
  const auto has = [&](const std::string& a, const std::string& b) {
    for (std::size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i] == a && args[i + 1] == b) return true;
    return false;
  };
  EXPECT_EQ(args[0], "run");
  EXPECT_TRUE(has("--mode", "non-adaptive"));
  EXPECT_TRUE(has("--seed", "5"));
  EXPECT_TRUE(has("--config", "/cfg.yaml"));
  EXPECT_TRUE(has("--max-time", "12.5"));
  EXPECT_TRUE(has("--set", "adaptation.f_stride_const=0.7"));
  EXPECT_TRUE(has("--out", (dir_ / "runs" / "non-adaptive-seed5").string()));
  EXPECT_EQ(std::count(args.begin(), args.end(), "--fixed-terrain"), 0);
  c.entries[0].fixed_terrain = true;
  const std::vector<std::string> fixed = RunArguments(dir_, c.entries[0]);
  EXPECT_EQ(std::count(fixed.begin(), fixed.end(), "--fixed-terrain"), 1);
}

TEST_F(CampaignTest, FixedTerrainIsAnOptionalManifestKey) {
  Campaign c = TwoModes();
  c.entries[1].fixed_terrain = true;
  const Campaign back = CampaignFromJson(CampaignToJson(c), "m.json");
  EXPECT_FALSE(back.entries[0].fixed_terrain);
  EXPECT_TRUE(back.entries[1].fixed_terrain);
  // Manifests written before the key existed still load (the terrain is then drawn per seed).
  std::string text = CampaignToJson(c);
  for (std::size_t at; (at = text.find("\"fixed_terrain\"")) != std::string::npos;) {
    const std::size_t end = text.find(',', at);
    text.erase(at, end - at + 1);
  }
  const Campaign old = CampaignFromJson(text, "old.json");
  EXPECT_FALSE(old.entries[1].fixed_terrain);
}

TEST_F(CampaignTest, SlurmScriptIsAJobArrayOverTheRequestedEntries) {
  const Campaign c = TwoModes();
  SlurmOptions o;
  o.partition = "short";
  o.throttle = 4;
  o.mem_mb = 1500;
  o.cpus_per_task = 2;
  const std::string script = SlurmScript(dir_, c, {1, 4}, o, "/opt/weaver bin/weaver");
  EXPECT_NE(script.find("#SBATCH --array=0-1%4"), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --partition=short"), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --mem=1500"), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --cpus-per-task=2"), std::string::npos);
  EXPECT_NE(script.find("weaver='/opt/weaver bin/weaver'"), std::string::npos);
  // Task 0 runs entry 1, task 1 runs entry 4, and nothing else.
  EXPECT_NE(script.find("runs/non-adaptive-seed6'"), std::string::npos);
  EXPECT_NE(script.find("runs/exteroceptive-seed6'"), std::string::npos);
  EXPECT_EQ(script.find("runs/non-adaptive-seed5'"), std::string::npos);
  EXPECT_NE(script.find("exit_code"), std::string::npos);
}

TEST_F(CampaignTest, MissingSbatchIsAClearError) {
  const Campaign c = TwoModes();
  SlurmOptions o;
  o.sbatch = "/nonexistent/sbatch";
  try {
    SubmitSlurm(dir_, c, {0}, o);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/sbatch' not found"), std::string::npos);
  }
}

TEST_F(CampaignTest, RejectedSubmissionQuotesSbatch) {
  const Campaign c = TwoModes();
  const fs::path fake = dir_ / "sbatch";
  WriteFile(fake,
            "#!/bin/sh\necho 'sbatch: error: invalid partition specified: nope' >&2\nexit 1\n");
  fs::permissions(fake, fs::perms::owner_all);
  SlurmOptions o;
  o.sbatch = fake.string();
  try {
    SubmitSlurm(dir_, c, {0}, o);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("invalid partition specified: nope"), std::string::npos);
  }
}

}  // namespace
}  // namespace weaver::experiments
