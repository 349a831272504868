/// libFuzzer harness: the recording reader (RecordingFromJson) fed arbitrary text as a
/// recording.json. It promises std::runtime_error for every bad document (recording.h); any
/// other exception, a crash, a hang or a sanitizer report is a finding, and so is a recording
/// it accepts whose blocks disagree in size (the viewers index them by frame and body) or that
/// does not write back (RecordingToJson) to JSON that reads again.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "weaver/experiments/recording.h"

namespace {

using weaver::experiments::Recording;

// The block sizes every reader of a Recording relies on.
void CheckSizes(const Recording& r) {
  const auto n = static_cast<std::size_t>(r.frames());
  const auto nb = static_cast<std::size_t>(r.bodies());
  if (r.body_poses.size() != n * nb * weaver::experiments::kPoseFloats) std::abort();
  if (r.p_est.size() != n * 3 || r.contacts.size() != n) std::abort();
  if (!r.qpos.empty() &&
      (r.model.nq < 0 || r.qpos.size() != n * static_cast<std::size_t>(r.model.nq))) {
    std::abort();
  }
  const weaver::sim::Heightfield& hf = r.terrain.hfield;
  if (hf.rows < 0 || hf.cols < 0 ||
      hf.heights.size() != static_cast<std::size_t>(hf.rows) * static_cast<std::size_t>(hf.cols)) {
    std::abort();
  }
  for (const std::string& name : r.signals.names()) {
    if (r.signals.Column(name).size() != r.signals.rows()) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Recording r;
  try {
    r = weaver::experiments::RecordingFromJson(text);
  } catch (const std::runtime_error&) {
    return 0;  // the promised error for a bad document
  }
  CheckSizes(r);
  // What was read writes back to a document that reads again, to the same sizes.
  weaver::experiments::RecordingJsonOptions options;
  options.include_qpos = !r.qpos.empty();
  const Recording again =
      weaver::experiments::RecordingFromJson(weaver::experiments::RecordingToJson(r, options));
  if (again.frames() != r.frames() || again.bodies() != r.bodies() ||
      again.patches.size() != r.patches.size() || again.signals.rows() != r.signals.rows()) {
    std::abort();
  }
  return 0;
}
