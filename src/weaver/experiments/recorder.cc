#include "weaver/experiments/recorder.h"

namespace weaver::experiments {

namespace {

double Flag(bool b) { return b ? 1.0 : 0.0; }

const estimation::PoseEstimate& Estimate(const TickView& v) {
  return v.estimate != nullptr ? *v.estimate : v.c->pose;
}

// Mean over the stance legs of the share of the foot alignment reached (1 aligned, 0 vertical).
double StanceAlignment(const stack::ControllerData& c) {
  double sum = 0.0;
  int n = 0;
  for (LegId leg : kAllLegs) {
    if (!c.stance[leg]) continue;
    sum += c.alignment[leg];
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

// The columns of timeseries.csv, in order (names are part of the CLI/JSON contract).
const std::array<Column, kNumColumns> kColumns = {{
    {"t", [](const TickView& v) { return v.t; }, &MetricSample::t},
    {"x", [](const TickView& v) { return v.X_WB.translation().x(); }, &MetricSample::x},
    {"y", [](const TickView& v) { return v.X_WB.translation().y(); }, &MetricSample::y},
    {"z", [](const TickView& v) { return v.X_WB.translation().z(); }, nullptr},
    {"roll", [](const TickView& v) { return v.rpy_WB.roll; }, &MetricSample::roll},
    {"pitch", [](const TickView& v) { return v.rpy_WB.pitch; }, &MetricSample::pitch},
    {"yaw", [](const TickView& v) { return v.rpy_WB.yaw; }, nullptr},
    {"roll_rate", [](const TickView& v) { return v.m->imu.omega_I.x(); }, nullptr},
    {"pitch_rate", [](const TickView& v) { return v.m->imu.omega_I.y(); }, nullptr},
    {"speed", [](const TickView& v) { return v.speed; }, nullptr},
    {"power", [](const TickView& v) { return v.power; }, &MetricSample::power},
    {"voltage", [](const TickView& v) { return v.voltage; }, nullptr},
    {"current", [](const TickView& v) { return v.current; }, nullptr},
    {"v_x_cmd", [](const TickView& v) { return v.c->path.v_x; }, nullptr},
    {"v_y_cmd", [](const TickView& v) { return v.c->path.v_y; }, nullptr},
    {"yaw_rate_cmd", [](const TickView& v) { return v.c->path.yaw_rate; }, nullptr},
    {"cross_track", [](const TickView& v) { return v.c->path.e; }, nullptr},
    {"r_e", [](const TickView& v) { return v.c->terrain.r_e; }, &MetricSample::r_e},
    {"h_e", [](const TickView& v) { return v.c->terrain.h_e; }, &MetricSample::h_e},
    {"terrain_known", [](const TickView& v) { return Flag(v.c->terrain_known); }, nullptr},
    {"r_p", [](const TickView& v) { return v.c->terrain.r_p; }, &MetricSample::r_p},
    {"h_p", [](const TickView& v) { return v.c->terrain.h_p; }, &MetricSample::h_p},
    {"r_ft", [](const TickView& v) { return v.c->proprio.r_ft; }, nullptr},
    {"r_imu", [](const TickView& v) { return v.c->proprio.r_imu; }, nullptr},
    {"b_p", [](const TickView& v) { return v.c->proprio.b_p; }, nullptr},
    {"r_ep", [](const TickView& v) { return v.c->adaptation.r_ep; }, nullptr},
    {"source", [](const TickView& v) { return static_cast<double>(v.c->adaptation.source); },
     nullptr},
    {"c_virt", [](const TickView& v) { return v.c->adaptation.c_virt; }, &MetricSample::c_virt},
    {"f_stride", [](const TickView& v) { return v.c->adaptation.f_stride; },
     &MetricSample::f_stride},
    {"h_stride", [](const TickView& v) { return v.c->adaptation.h_stride; },
     &MetricSample::h_stride},
    {"f_p2", [](const TickView& v) { return v.c->proprio.f_p2; }, nullptr},
    {"f_p3", [](const TickView& v) { return v.c->proprio.f_p3; }, nullptr},
    {"f_p6", [](const TickView& v) { return v.c->proprio.f_p6; }, nullptr},
    {"num_stance", [](const TickView& v) { return static_cast<double>(v.c->num_stance); }, nullptr},
    {"nesm", [](const TickView& v) { return v.c->nesm; }, &MetricSample::nesm},
    {"nesm_step_min", [](const TickView& v) { return v.c->nesm_step_min; }, nullptr},
    {"speed_scale", [](const TickView& v) { return v.c->speed_scale; }, nullptr},
    {"alignment", [](const TickView& v) { return StanceAlignment(*v.c); }, nullptr},
    {"toe_strikes", [](const TickView& v) { return static_cast<double>(v.toe_strikes); }, nullptr},
    {"stumbles", [](const TickView& v) { return static_cast<double>(v.stumbles); }, nullptr},
    {"stance_slip_m", [](const TickView& v) { return v.stance_slip_m; }, nullptr},
    {"servos_at_limit", [](const TickView& v) { return static_cast<double>(v.servos_at_limit); },
     nullptr},
    {"segment", [](const TickView& v) { return static_cast<double>(v.segment); }, nullptr},
    {"frame_r_e", [](const TickView& v) { return v.frame->r_e; }, nullptr},
    {"frame_h_e", [](const TickView& v) { return v.frame->h_e; }, nullptr},
    {"frame_valid", [](const TickView& v) { return Flag(v.frame->valid); }, nullptr},
    {"frame_patch_x", [](const TickView& v) { return v.frame->patch.centre_W.x(); }, nullptr},
    // The estimate judged against the ground truth above (trajectory_error.h).
    {"est_x", [](const TickView& v) { return Estimate(v).p_WB.x(); }, nullptr},
    {"est_y", [](const TickView& v) { return Estimate(v).p_WB.y(); }, nullptr},
    {"est_z", [](const TickView& v) { return Estimate(v).p_WB.z(); }, nullptr},
    {"est_yaw", [](const TickView& v) { return Estimate(v).yaw; }, nullptr},
    {"est_valid", [](const TickView& v) { return Flag(Estimate(v).valid); }, nullptr},
    // The IMU's on-board attitude the controller reads (roll, pitch, yaw above are the truth).
    {"imu_roll", [](const TickView& v) { return v.c->roll; }, nullptr},
    {"imu_pitch", [](const TickView& v) { return v.c->pitch; }, nullptr},
    {"imu_yaw", [](const TickView& v) { return v.c->imu_yaw; }, nullptr},
}};

}  // namespace

const std::array<Column, kNumColumns>& Columns() { return kColumns; }

std::vector<std::string> ColumnNames() {
  std::vector<std::string> names;
  for (const Column& c : kColumns) names.emplace_back(c.name);
  return names;
}

std::vector<std::pair<std::string, long>> FaultList(const stack::ControllerFaults& faults) {
  std::vector<std::pair<std::string, long>> list;
  auto add = [&](const char* name, std::uint64_t value) {
    list.emplace_back(name, static_cast<long>(value));
  };
  faults.VisitFields(add);
  return list;
}

AlignmentSummary AlignmentOf(const stack::Controller& controller) {
  AlignmentSummary a;
  const stack::StackConfig& config = controller.config();
  a.foot_orientation = control::kFootOrientationModeNames[static_cast<std::size_t>(
      config.inclination.foot_orientation)];
  if (!config.controller.inclination_enabled) a.foot_orientation = "vertical (inclination off)";
  a.stance_ticks = controller.faults().stance_aligned_ticks;
  a.fallback_ticks = controller.faults().orientation_fallback;
  return a;
}

Recorder::Recorder(const RecorderOptions& options)
    : series_(ColumnNames()),
      metrics_(options.segments, options.mass),
      row_(kNumColumns, 0.0),
      halver_(options.max_rows) {
  if (!options.csv_path.empty()) {
    csv_ = std::make_unique<CsvStreamWriter>(options.csv_path, series_.names());
  }
}

void Recorder::Record(const TickView& view, bool walking) {
  MetricSample sample;
  for (std::size_t i = 0; i < kNumColumns; ++i) {
    row_[i] = kColumns[i].get(view);
    if (kColumns[i].metric != nullptr) sample.*(kColumns[i].metric) = row_[i];
  }
  if (csv_) csv_->Append(row_);
  // The in-memory copy (viewer signals) keeps a bounded number of evenly spaced rows.
  if (halver_.Offer()) {
    series_.Append(row_);
    if (halver_.Full(series_.rows())) series_.DropOddRows();
  }
  if (walking) metrics_.Add(sample);
}

void Recorder::Finish() {
  if (csv_) csv_->Finish();
}

}  // namespace weaver::experiments
