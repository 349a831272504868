// Camera-rate perception timings (DESIGN.md: bench --json stereo_frame_ms,
// perception_frame_ms). One 320 x 240 exact synthetic pair of textured flat ground seen from
// the simulator's camera mount; OpenCV limited to one thread.
#include <benchmark/benchmark.h>

#include <vector>

#include "weaver/perception/exteroceptive.h"
#include "weaver/perception/stereo.h"

namespace weaver::perception {
namespace {

struct BenchPair {
  StereoIntrinsics intrinsics = IntrinsicsFromFovy(320, 240, 1.0472, 0.1);
  Pose3 X_BC = CameraPoseInBody(Vec3(0.19, 0.05, 0.06), 0.70);
  Vec3 p_WB = Vec3(0.0, 0.0, 0.22);
  std::vector<std::uint8_t> left, right;
  BenchPair() {
    Pose3 X_WB = Pose3::Identity();
    X_WB.translation() = p_WB;
    RenderPlaneStereoPair(intrinsics, X_WB * X_BC, 1, 0.005, &left, &right);
  }
  StereoImages images() const { return {left.data(), right.data(), 1, false}; }
};

void BM_StereoFrame(benchmark::State& state) {
  SetVisionThreads(1);
  const BenchPair pair;
  StereoMatcher matcher{StereoConfig{}};
  for (auto _ : state) {
    matcher.Match(pair.images(), pair.intrinsics);
    benchmark::DoNotOptimize(matcher.points_C().data());
  }
  state.counters["valid_fraction"] = matcher.valid_fraction();
  state.counters["points"] = static_cast<double>(matcher.points_C().size());
}
BENCHMARK(BM_StereoFrame)->Unit(benchmark::kMillisecond);

void BM_PerceptionFrame(benchmark::State& state) {
  SetVisionThreads(1);
  const BenchPair pair;
  ExteroceptivePerception perception{ExteroceptiveConfig{}};
  ExteroceptiveResult result;
  for (auto _ : state) {
    result = perception.Process(pair.images(), pair.intrinsics, pair.X_BC, {}, pair.p_WB, 0.0);
    benchmark::DoNotOptimize(result);
  }
  state.counters["r_e"] = result.r_e;
  state.counters["h_e"] = result.h_e;
  state.counters["dem_valid"] = result.valid_fraction;
}
BENCHMARK(BM_PerceptionFrame)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace weaver::perception
