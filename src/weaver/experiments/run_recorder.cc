/// RunRecorder: what a run records for the viewer, sampled from the simulated world as it runs
/// (the format itself is recording.cc).

#include <stdexcept>
#include <string>

#include "weaver/experiments/recording.h"
#include "weaver/model/leg_id.h"
#include "weaver/perception/exteroceptive.h"
#include "weaver/sim/world.h"

namespace weaver::experiments {

RunRecorder::RunRecorder(const sim::World& world, const sim::Terrain& terrain,
                         const sim::CameraConfig& camera, double frame_rate, std::size_t max_frames)
    : poses_(world.model()), frames_(max_frames), patches_(max_frames), base_rate_(frame_rate) {
  if (!(frame_rate >= 1.0 && frame_rate <= 1000.0)) {
    throw std::invalid_argument("RunRecorder: frame rate " + std::to_string(frame_rate) +
                                " Hz is outside [1, 1000]");
  }
  recording_.model = sim::DescribeModel(world.model());
  recording_.terrain = terrain;
  recording_.mass = world.mass();
  recording_.camera_width = camera.width;
  recording_.camera_height = camera.height;
  recording_.camera_far = camera.far;
  recording_.frame_rate = frame_rate;
  next_frame_ = world.time();
}

RunRecorder::~RunRecorder() = default;

void RunRecorder::SetRun(const std::string& scenario, const std::string& mode, int seed,
                         const std::vector<std::string>& notes) {
  recording_.scenario = scenario;
  recording_.mode = mode;
  recording_.seed = seed;
  recording_.notes = notes;
}

void RunRecorder::Sample(const sim::World& world, const Vec3& p_WB_est,
                         const perception::ExteroceptiveResult& last_frame) {
  const bool new_patch = last_frame.valid && last_frame.stamp > last_patch_stamp_;
  if (new_patch) last_patch_stamp_ = last_frame.stamp;
  if (new_patch && patches_.Offer()) {
    const perception::PatchFootprint& f = last_frame.patch;
    recording_.patches.push_back(
        {static_cast<float>(last_frame.stamp), static_cast<float>(f.centre_W.x()),
         static_cast<float>(f.centre_W.y()), static_cast<float>(f.yaw),
         static_cast<float>(f.half_length), static_cast<float>(f.half_width),
         static_cast<float>(last_frame.r_e), static_cast<float>(last_frame.h_e)});
    if (patches_.Full(recording_.patches.size())) DropOddRows(&recording_.patches, 1);
  }
  const double t = world.time();
  if (t + 1e-9 < next_frame_) return;
  next_frame_ += 1.0 / base_rate_;
  if (!frames_.Offer()) return;
  recording_.t.push_back(static_cast<float>(t));
  poses_.Append(world.data_qpos(), &recording_.body_poses);
  const double* q = world.data_qpos();
  for (int i = 0; i < world.nq(); ++i) recording_.qpos.push_back(static_cast<float>(q[i]));
  for (int i = 0; i < 3; ++i) recording_.p_est.push_back(static_cast<float>(p_WB_est[i]));
  std::uint8_t bits = 0;
  const PerLeg<sim::FootContact> feet = world.foot_contacts();
  for (LegId leg : kAllLegs) {
    if (feet[leg].in_contact) bits = static_cast<std::uint8_t>(bits | (1u << Idx(leg)));
  }
  recording_.contacts.push_back(bits);
  if (frames_.Full(recording_.t.size())) DropOddFrames();
}

void RunRecorder::DropOddFrames() {
  Recording& r = recording_;
  DropOddRows(&r.t, 1);
  DropOddRows(&r.body_poses, static_cast<std::size_t>(r.bodies()) * kPoseFloats);
  DropOddRows(&r.qpos, static_cast<std::size_t>(r.model.nq));
  DropOddRows(&r.p_est, 3);
  DropOddRows(&r.contacts, 1);
  r.frame_rate = base_rate_ / static_cast<double>(frames_.stride());
}

}  // namespace weaver::experiments
