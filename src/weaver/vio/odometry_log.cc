#include "weaver/vio/odometry_log.h"

#include <array>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string_view>

#include "weaver/common/config.h"
#include "weaver/vio/visual_inertial_odometry.h"

namespace weaver::vio {
namespace {

constexpr const char* kLogFile = "log.csv";
constexpr const char* kHeader = "# weaver vio log v1";

// Fields of a <state> (see the header).
constexpr int kStateFields = 17;

struct StatusName {
  EstimatorStatus status;
  const char* name;
};
constexpr std::array<StatusName, 5> kStatusNames = {{
    {EstimatorStatus::kOk, "ok"},
    {EstimatorStatus::kVisionLost, "vision-lost"},
    {EstimatorStatus::kNotInitialized, "not-initialized"},
    {EstimatorStatus::kRejected, "rejected"},
    {EstimatorStatus::kDiverged, "diverged"},
}};

std::string FramePath(const std::string& dir, int frame, char side) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d_%c.png", frame, side);
  return (std::filesystem::path(dir) / "frames" / name).string();
}

// A line of numbers in their shortest exact text.
class Line {
 public:
  explicit Line(const char* kind) : text_(kind) {}
  Line& operator<<(double value) {
    std::array<char, 32> buffer{};
    const auto [end, error] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
    text_ += ',';
    text_.append(buffer.data(), error == std::errc() ? end : buffer.data());
    return *this;
  }
  Line& operator<<(const Vec3& v) { return *this << v.x() << v.y() << v.z(); }
  Line& operator<<(const Eigen::Quaterniond& q) {
    return *this << q.w() << q.x() << q.y() << q.z();
  }
  Line& operator<<(const Mat3& m) {
    for (int r = 0; r < 3; ++r) *this << Vec3(m.row(r).transpose());
    return *this;
  }
  Line& operator<<(const NavState& s) {
    return *this << s.stamp << s.p_WB << s.q_WB << s.v_WB << s.gyro_bias << s.accel_bias;
  }
  Line& operator<<(const char* word) {
    text_ += ',';
    text_ += word;
    return *this;
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

// Reads the numbers of one line, naming the file and line on any problem.
class Fields {
 public:
  Fields(const std::string& file, int line_number, std::vector<std::string_view> fields)
      : file_(file), line_(line_number), fields_(std::move(fields)) {}
  void Expect(std::size_t count) const {
    if (fields_.size() != count) {
      Fail("expected " + std::to_string(count - 1) + " values after '" + std::string(fields_[0]) +
           "', found " + std::to_string(fields_.size() - 1));
    }
  }
  std::string_view Word(std::size_t i) const { return fields_[i]; }
  void Skip() { ++next_; }
  double Number() {
    const std::string_view f = fields_[next_++];
    double value = 0.0;
    const auto [end, error] = std::from_chars(f.data(), f.data() + f.size(), value);
    if (error != std::errc() || end != f.data() + f.size()) {
      Fail("value '" + std::string(f) + "' is not a number");
    }
    return value;
  }
  int Integer() {
    const double value = Number();
    if (value != static_cast<double>(static_cast<int>(value))) {
      Fail("value '" + std::string(fields_[next_ - 1]) + "' is not an integer");
    }
    return static_cast<int>(value);
  }
  Vec3 Vector() {
    const double x = Number();
    const double y = Number();
    return Vec3(x, y, Number());
  }
  Eigen::Quaterniond Quaternion() {
    const double w = Number();
    const double x = Number();
    const double y = Number();
    const Eigen::Quaterniond q(w, x, y, Number());
    if (std::abs(q.norm() - 1.0) > 1e-6) Fail("quaternion is not of unit length");
    return q;
  }
  NavState State() {
    NavState s;
    s.stamp = Number();
    s.p_WB = Vector();
    s.q_WB = Quaternion();
    s.v_WB = Vector();
    s.gyro_bias = Vector();
    s.accel_bias = Vector();
    return s;
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw ConfigError(file_, {"line " + std::to_string(line_) + ": " + what});
  }

 private:
  const std::string& file_;
  int line_;
  std::vector<std::string_view> fields_;
  std::size_t next_ = 1;
};

std::vector<std::string_view> Split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    fields.push_back(line.substr(begin, comma - begin));
    if (comma == std::string_view::npos) return fields;
    begin = comma + 1;
  }
}

EstimatorStatus ParseStatus(const Fields& f, std::string_view word) {
  for (const StatusName& s : kStatusNames) {
    if (word == s.name) return s.status;
  }
  f.Fail("unknown status '" + std::string(word) + "'");
}

// One event line (kind in field 0) into `log`.
void ParseEvent(Fields& f, std::string_view kind, OdometryLog* log) {
  LogEvent e;
  if (kind == "rig") {
    f.Expect(20);
    StereoRig& r = log->rig;
    r.width = f.Integer();
    r.height = f.Integer();
    r.fx = f.Number();
    r.fy = f.Number();
    r.cx = f.Number();
    r.cy = f.Number();
    r.baseline = f.Number();
    r.X_BC = Pose3::Identity();
    r.X_BC.translation() = f.Vector();
    Mat3 R;
    for (int row = 0; row < 3; ++row) R.row(row) = f.Vector().transpose();
    if ((R.transpose() * R - Mat3::Identity()).norm() > 1e-6) f.Fail("X_BC is not a rotation");
    r.X_BC.linear() = R;
    return;
  }
  if (kind == "imu_mount") {
    f.Expect(4);
    log->p_BI = f.Vector();
    return;
  }
  if (kind == "start" || kind == "restart") {
    f.Expect(1 + kStateFields);
    e.kind = kind == "start" ? LogEvent::Kind::kStart : LogEvent::Kind::kRestart;
    e.state = f.State();
  } else if (kind == "imu") {
    f.Expect(8);
    e.kind = LogEvent::Kind::kImu;
    e.imu.stamp = f.Number();
    e.imu.omega_I = f.Vector();
    e.imu.f_I = f.Vector();
  } else if (kind == "leg") {
    f.Expect(8);
    e.kind = LogEvent::Kind::kLeg;
    e.leg.stamp = f.Number();
    e.leg.span = f.Number();
    e.leg.v_WB_B = f.Vector();
    e.leg.sigma = f.Number();
    e.leg.num_stance = f.Integer();
  } else if (kind == "frame") {
    f.Expect(4);
    e.kind = LogEvent::Kind::kFrame;
    e.frame = f.Integer();
    e.stamp = f.Number();
    e.images = f.Integer() != 0;
  } else if (kind == "result") {
    f.Expect(2 + kStateFields);
    e.kind = LogEvent::Kind::kResult;
    e.status = ParseStatus(f, f.Word(1));
    f.Skip();
    e.state = f.State();
  } else if (kind == "truth") {
    f.Expect(9);
    e.kind = LogEvent::Kind::kTruth;
    e.stamp = f.Number();
    e.p_WB = f.Vector();
    e.q_WB = f.Quaternion();
  } else {
    f.Fail("unknown event '" + std::string(kind) + "'");
  }
  log->events.push_back(e);
}

cv::Mat ReadGray(const std::string& path) {
  if (!std::filesystem::exists(path)) throw ConfigError(path, {"frame image missing"});
  cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (image.empty() || image.type() != CV_8UC1) {
    throw ConfigError(path, {"not a readable 8-bit gray image"});
  }
  return image;
}

}  // namespace

const char* EstimatorStatusName(EstimatorStatus status) {
  for (const StatusName& s : kStatusNames) {
    if (s.status == status) return s.name;
  }
  return "unknown";
}

OdometryLogWriter::OdometryLogWriter(const std::string& dir) : dir_(dir) {
  std::error_code error;
  std::filesystem::create_directories(std::filesystem::path(dir) / "frames", error);
  const std::string path = (std::filesystem::path(dir) / kLogFile).string();
  file_ = error ? nullptr : std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error("cannot write the odometry log " + path);
  std::fprintf(file_, "%s\n", kHeader);
}

OdometryLogWriter::~OdometryLogWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

namespace {
void Put(std::FILE* file, const Line& line) {
  std::fputs(line.text().c_str(), file);
  std::fputc('\n', file);
}
}  // namespace

void OdometryLogWriter::Setup(const StereoRig& rig, const Vec3& p_BI) {
  Put(file_, Line("rig") << static_cast<double>(rig.width) << static_cast<double>(rig.height)
                         << rig.fx << rig.fy << rig.cx << rig.cy << rig.baseline
                         << Vec3(rig.X_BC.translation()) << Mat3(rig.X_BC.linear()));
  Put(file_, Line("imu_mount") << p_BI);
}

void OdometryLogWriter::Start(const NavState& state, bool restart) {
  Put(file_, Line(restart ? "restart" : "start") << state);
}

void OdometryLogWriter::Imu(const ImuMeasurement& m) {
  Put(file_, Line("imu") << m.stamp << m.omega_I << m.f_I);
}

void OdometryLogWriter::Leg(const LegVelocity& v) {
  Put(file_,
      Line("leg") << v.stamp << v.span << v.v_WB_B << v.sigma << static_cast<double>(v.num_stance));
}

void OdometryLogWriter::Frame(const cv::Mat& left, const cv::Mat& right, double stamp) {
  const bool images = !left.empty() && !right.empty();
  if (images) {
    const std::string l = FramePath(dir_, frames_, 'l');
    const std::string r = FramePath(dir_, frames_, 'r');
    if (!cv::imwrite(l, left) || !cv::imwrite(r, right)) {
      throw std::runtime_error("cannot write the odometry log's frame " + l);
    }
  }
  Put(file_, Line("frame") << static_cast<double>(frames_) << stamp << (images ? 1.0 : 0.0));
  ++frames_;
}

void OdometryLogWriter::Result(EstimatorStatus status, const NavState& state) {
  Put(file_, Line("result") << EstimatorStatusName(status) << state);
}

void OdometryLogWriter::Truth(double t, const Vec3& p_WB, const Eigen::Quaterniond& q_WB) {
  Put(file_, Line("truth") << t << p_WB << q_WB);
}

OdometryLog ReadOdometryLog(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / kLogFile).string();
  std::ifstream in(path);
  if (!in) throw ConfigError(path, {"cannot read the odometry log (runner.vio_log writes one)"});
  OdometryLog log;
  log.dir = dir;
  std::string line;
  int number = 0;
  bool has_rig = false;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1) {
      if (line != kHeader) {
        throw ConfigError(path, {"line 1: expected '" + std::string(kHeader) + "'"});
      }
      continue;
    }
    if (line.empty()) continue;
    Fields f(path, number, Split(line));
    const std::string_view kind = f.Word(0);
    if (kind == "rig") has_rig = true;
    if (!has_rig) f.Fail("the rig line must come before any event");
    ParseEvent(f, kind, &log);
  }
  if (number == 0) throw ConfigError(path, {"empty file"});
  if (!has_rig) throw ConfigError(path, {"no rig line"});
  return log;
}

std::vector<ReplayedFrame> ReplayOdometryLog(const OdometryLog& log, const VioConfig& config_in) {
  VioConfig config = config_in;
  config.estimator.p_BI = {log.p_BI.x(), log.p_BI.y(), log.p_BI.z()};
  VisualInertialOdometry odometry(log.rig, config);
  std::vector<ReplayedFrame> frames;
  for (const LogEvent& e : log.events) {
    switch (e.kind) {
      case LogEvent::Kind::kStart:
        odometry.Initialize(e.state);
        break;
      case LogEvent::Kind::kRestart:
        odometry.Restart(e.state);
        break;
      case LogEvent::Kind::kImu:
        odometry.QueueImu(e.imu);
        break;
      case LogEvent::Kind::kLeg: {
        LegVelocity v = e.leg;
        v.sigma = config.leg_velocity_sigma;  // what the feed sets (stack/vio_feed.h)
        odometry.QueueLegVelocity(v);
        break;
      }
      case LogEvent::Kind::kFrame: {
        ReplayedFrame r;
        r.frame = e.frame;
        r.stamp = e.stamp;
        const cv::Mat left = e.images ? ReadGray(FramePath(log.dir, e.frame, 'l')) : cv::Mat();
        const cv::Mat right = e.images ? ReadGray(FramePath(log.dir, e.frame, 'r')) : cv::Mat();
        r.status = odometry.ProcessFrame(left, right, e.stamp);
        r.state = odometry.state();
        const FrameFeatures& features = odometry.last_features();
        r.features = static_cast<int>(features.features.size());
        for (const FeatureObservation& o : features.features) r.matched += o.disparity > 0.0;
        r.tracked = features.tracked;
        r.rejected = features.rejected;
        r.observations = features.features;
        frames.push_back(r);
        break;
      }
      case LogEvent::Kind::kResult:
        if (!frames.empty()) {
          frames.back().has_online = true;
          frames.back().online_status = e.status;
          frames.back().online = e.state;
        }
        break;
      case LogEvent::Kind::kTruth:
        if (!frames.empty()) {
          frames.back().has_truth = true;
          frames.back().p_truth = e.p_WB;
          frames.back().q_truth = e.q_WB;
        }
        break;
    }
  }
  return frames;
}

}  // namespace weaver::vio
