#include "weaver/sim/mjcf_export.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <filesystem>

#include "weaver/sim/hfield.h"
#include "weaver/sim/mjcf.h"
#include "weaver/sim/scenario.h"

namespace weaver::sim {
namespace {

// MuJoCo stores the hfield as float; the written file holds the same floats.
constexpr float kDataTol = 1e-6f;

/// Loads DIR/weaver.xml from disk as `simulate` would; returns the model or fails the test.
mjModel* LoadFromDisk(const std::filesystem::path& xml, std::string* error) {
  char message[1024] = "";
  mjModel* m = mj_loadXML(xml.c_str(), nullptr, message, sizeof(message));
  if (!m) *error = message;
  return m;
}

void ExpectSameHeightfield(const std::string& scenario_name) {
  const model::RobotModel robot{model::RobotConfig{}};
  const SimConfig config;
  const CameraConfig camera;
  const Terrain terrain = BuildTerrain(LoadScenario(scenario_name));
  const auto dir = std::filesystem::temp_directory_path() /
                   ("weaver_mjcf_export_" + std::to_string(::getpid()) + "_" + terrain.name);
  // Free joint (7) + 30 hinges, then 7 per loose stone.
  const std::vector<double> stand(37 + 7 * terrain.stones.size(), 0.25);
  WriteMjcfExport(ExportMjcf(robot, config, terrain, camera, stand), dir.string(), "weaver.xml");

  std::string error;
  mjModel* from_file = LoadFromDisk(dir / "weaver.xml", &error);
  ASSERT_NE(from_file, nullptr) << error;
  // The in-memory model the simulator runs, filled the usual way.
  mjModel* in_memory =
      LoadMjcfString(BuildWorldMjcf(robot, config, terrain, camera, false), &error);
  ASSERT_NE(in_memory, nullptr) << error;
  const int h = mj_name2id(in_memory, mjOBJ_HFIELD, kTerrainHfieldName);
  FillHeightfield(terrain, in_memory, h);

  const int hf = mj_name2id(from_file, mjOBJ_HFIELD, kTerrainHfieldName);
  ASSERT_GE(hf, 0);
  ASSERT_EQ(from_file->hfield_nrow[hf], terrain.hfield.rows);
  ASSERT_EQ(from_file->hfield_ncol[hf], terrain.hfield.cols);
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(from_file->hfield_size[4 * hf + i], in_memory->hfield_size[4 * h + i]);
  const float* a = from_file->hfield_data + from_file->hfield_adr[hf];
  const float* b = in_memory->hfield_data + in_memory->hfield_adr[h];
  int differing = 0;
  for (int i = 0; i < terrain.hfield.rows * terrain.hfield.cols; ++i) {
    if (std::abs(a[i] - b[i]) > kDataTol) ++differing;
  }
  EXPECT_EQ(differing, 0) << "of " << terrain.hfield.rows * terrain.hfield.cols << " samples";
  EXPECT_EQ(from_file->nbody, in_memory->nbody);
  EXPECT_EQ(from_file->nq, in_memory->nq);
  EXPECT_EQ(from_file->nu, in_memory->nu);
  ASSERT_EQ(from_file->nkey, 1);
  ASSERT_EQ(from_file->nq, static_cast<int>(stand.size()));
  EXPECT_EQ(from_file->key_qpos[from_file->nq - 1], 0.25);
  mj_deleteModel(from_file);
  mj_deleteModel(in_memory);
  std::filesystem::remove_all(dir);
}

TEST(MjcfExportTest, TestbedLoadsFromDiskWithTheSameHeightfield) {
  ExpectSameHeightfield("testbed");
}

TEST(MjcfExportTest, FlatCourseLoadsToo) {
  ExpectSameHeightfield(std::string(WEAVER_SOURCE_DIR) + "/tests/data/flat_1m.yaml");
}

TEST(MjcfExportTest, UnwritableDirectoryNamesIt) {
  const model::RobotModel robot{model::RobotConfig{}};
  const Terrain terrain = BuildTerrain(LoadScenario("testbed"));
  const MjcfExport files = ExportMjcf(robot, SimConfig{}, terrain, CameraConfig{});
  try {
    WriteMjcfExport(files, "/proc/weaver_cannot_be_here", "weaver.xml");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/weaver_cannot_be_here"), std::string::npos);
  }
}

}  // namespace
}  // namespace weaver::sim
