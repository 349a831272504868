#include "weaver/experiments/recording.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <utility>

#include "weaver/experiments/base64.h"
#include "weaver/experiments/recording_blocks.h"
#include "weaver/experiments/recording_poses.h"
#include "weaver/model/leg_id.h"
#include "weaver/perception/exteroceptive.h"
#include "weaver/sim/world.h"

namespace weaver::experiments {

using nlohmann::json;

using namespace recording_blocks;  // NOLINT: the file's own vocabulary

namespace {

json ModelJson(const sim::ModelDescription& m) {
  json bodies = json::array();
  for (const auto& b : m.bodies) bodies.push_back({{"name", b.name}, {"parent", b.parent}});
  json geoms = json::array();
  for (const auto& g : m.geoms) {
    geoms.push_back({{"name", g.name},
                     {"body", g.body},
                     {"type", g.type},
                     {"size", g.size},
                     {"pos", g.p_BG},
                     {"quat", g.q_BG},
                     {"rgba", g.rgba}});
  }
  json cameras = json::array();
  for (const auto& c : m.cameras) {
    cameras.push_back({{"name", c.name},
                       {"body", c.body},
                       {"pos", c.p_BC},
                       {"quat", c.q_BC},
                       {"fovy_deg", c.fovy_deg}});
  }
  return {{"bodies", bodies}, {"geoms", geoms}, {"cameras", cameras}, {"nq", m.nq}};
}

sim::ModelDescription ModelFromJson(const json& j) {
  sim::ModelDescription m;
  m.nq = Get<int>(j, "nq", "model.");
  for (const json& b : Sub(j, "bodies", "model.")) {
    m.bodies.push_back(
        {Get<std::string>(b, "name", "model.bodies[]."), Get<int>(b, "parent", "model.bodies[].")});
  }
  const std::string gp = "model.geoms[].";
  for (const json& g : Sub(j, "geoms", "model.")) {
    sim::GeomDescription d;
    d.name = Get<std::string>(g, "name", gp);
    d.body = Get<int>(g, "body", gp);
    d.type = Get<std::string>(g, "type", gp);
    d.size = ToArray<3>(g, "size", gp);
    d.p_BG = ToArray<3>(g, "pos", gp);
    d.q_BG = ToArray<4>(g, "quat", gp);
    d.rgba = ToArray<4>(g, "rgba", gp);
    if (d.body < 0 || d.body >= static_cast<int>(m.bodies.size())) {
      throw std::runtime_error("recording: key 'model.geoms[].body' value " +
                               std::to_string(d.body) + " is not a body index");
    }
    m.geoms.push_back(d);
  }
  const std::string cp = "model.cameras[].";
  for (const json& c : Sub(j, "cameras", "model.")) {
    sim::CameraDescription d;
    d.name = Get<std::string>(c, "name", cp);
    d.body = Get<int>(c, "body", cp);
    d.p_BC = ToArray<3>(c, "pos", cp);
    d.q_BC = ToArray<4>(c, "quat", cp);
    d.fovy_deg = Get<double>(c, "fovy_deg", cp);
    m.cameras.push_back(d);
  }
  return m;
}

/// Heights as u16 steps of (max - min) / 65535 above the minimum: 2 bytes a sample instead of 4,
/// with a worst error of half a step (3.5 um for 0.45 m of relief).
json TerrainJson(const sim::Terrain& t) {
  const sim::Heightfield& hf = t.hfield;
  const double z_min = hf.heights.empty() ? 0.0 : hf.MinHeight();
  const double z_max = hf.heights.empty() ? 0.0 : hf.MaxHeight();
  const double step = z_max > z_min ? (z_max - z_min) / 65535.0 : 0.0;
  std::vector<std::uint16_t> q(hf.heights.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    q[i] = step > 0 ? static_cast<std::uint16_t>(std::lround((hf.heights[i] - z_min) / step)) : 0;
  }
  json heights = Block(q, {static_cast<std::size_t>(hf.rows), static_cast<std::size_t>(hf.cols)});
  heights["offset"] = z_min;
  heights["scale"] = step;
  json segments = json::array();
  for (const auto& s : t.segments) {
    segments.push_back({{"name", s.name},
                        {"type", s.type},
                        {"x_begin", s.x_begin},
                        {"x_end", s.x_end},
                        {"max_height", s.max_height},
                        {"roughness", s.roughness},
                        {"friction", s.friction},
                        {"has_grass", s.has_grass}});
  }
  json grass = json::array();
  for (const auto& g : t.grass) {
    grass.push_back({{"x_begin", g.x_begin},
                     {"x_end", g.x_end},
                     {"height", g.height},
                     {"density", g.density},
                     {"drag", g.drag}});
  }
  json waypoints = json::array();
  for (const Vec2& w : t.waypoints) waypoints.push_back({w.x(), w.y()});
  return {{"name", t.name},
          {"width", t.width},
          {"seed", t.seed},
          {"hfield",
           {{"rows", hf.rows},
            {"cols", hf.cols},
            {"x_min", hf.x_min},
            {"y_min", hf.y_min},
            {"spacing", hf.spacing},
            {"heights", heights}}},
          {"segments", segments},
          {"grass", grass},
          {"waypoints", waypoints}};
}

sim::Terrain TerrainFromJson(const json& j) {
  sim::Terrain t;
  const std::string p = "terrain.";
  t.name = Get<std::string>(j, "name", p);
  t.width = Get<double>(j, "width", p);
  t.seed = Get<std::uint32_t>(j, "seed", p);
  const json& h = Sub(j, "hfield", p);
  const std::string hp = "terrain.hfield.";
  sim::Heightfield& hf = t.hfield;
  hf.rows = Get<int>(h, "rows", hp);
  hf.cols = Get<int>(h, "cols", hp);
  hf.x_min = Get<double>(h, "x_min", hp);
  hf.y_min = Get<double>(h, "y_min", hp);
  hf.spacing = Get<double>(h, "spacing", hp);
  if (hf.rows < 0 || hf.cols < 0) throw std::runtime_error("recording: negative hfield size");
  const auto q =
      ReadBlock<std::uint16_t>(h, "heights", hp, static_cast<std::size_t>(hf.rows) * hf.cols);
  const double offset = Get<double>(Sub(h, "heights", hp), "offset", hp + "heights.");
  const double scale = Get<double>(Sub(h, "heights", hp), "scale", hp + "heights.");
  hf.heights.resize(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) hf.heights[i] = offset + scale * q[i];
  const std::string sp = "terrain.segments[].";
  for (const json& s : Sub(j, "segments", p)) {
    sim::SegmentInfo info;
    info.name = Get<std::string>(s, "name", sp);
    info.type = Get<std::string>(s, "type", sp);
    info.x_begin = Get<double>(s, "x_begin", sp);
    info.x_end = Get<double>(s, "x_end", sp);
    info.max_height = Get<double>(s, "max_height", sp);
    info.roughness = Get<double>(s, "roughness", sp);
    info.friction = Get<double>(s, "friction", sp);
    info.has_grass = Get<bool>(s, "has_grass", sp);
    t.segments.push_back(info);
  }
  const std::string gp = "terrain.grass[].";
  for (const json& g : Sub(j, "grass", p)) {
    t.grass.push_back({Get<double>(g, "x_begin", gp), Get<double>(g, "x_end", gp),
                       Get<double>(g, "height", gp), Get<double>(g, "density", gp),
                       Get<double>(g, "drag", gp)});
  }
  for (const json& w : Sub(j, "waypoints", p)) {
    if (!w.is_array() || w.size() != 2 || !w[0].is_number() || !w[1].is_number()) {
      throw std::runtime_error("recording: 'terrain.waypoints[]' needs [x, y], got " +
                               w.dump().substr(0, 40));
    }
    t.waypoints.emplace_back(w[0].get<double>(), w[1].get<double>());
  }
  return t;
}

/// A signal column: u8 or u16 with `offset` (the lowest value) when every value is a whole
/// number of steps above the lowest and reads back to the same float (counters, flags, indices,
/// constant parameters), f32 otherwise (NaN included).
json SignalBlock(const std::vector<double>& column) {
  const std::vector<float> v(column.begin(), column.end());
  const auto [lo_it, hi_it] = std::minmax_element(v.begin(), v.end());
  const bool finite = std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
  if (v.empty() || !finite || double{*hi_it} - *lo_it > 65535.0) return Block(v, {v.size()});
  const double lo = *lo_it;
  const bool whole = std::all_of(v.begin(), v.end(), [lo](float x) {
    const double d = x - lo;
    return d == std::floor(d) && static_cast<float>(lo + d) == x;
  });
  if (!whole) return Block(v, {v.size()});
  const auto raw = [&v, lo]<class T>(T) {
    std::vector<T> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) out[i] = static_cast<T>(v[i] - lo);
    return out;
  };
  json b = double{*hi_it} - lo <= 255.0 ? Block(raw(std::uint8_t{}), {v.size()})
                                        : Block(raw(std::uint16_t{}), {v.size()});
  if (lo != 0.0) b["offset"] = lo;
  return b;
}

/// A signal column of any version: f32, or u8 / u16 read as offset + scale * raw (both
/// optional, 0 and 1).
std::vector<float> ReadSignalColumn(const json& columns, const std::string& name,
                                    std::size_t rows) {
  const std::string path = "signals.columns.";
  const json& b = Sub(columns, name, path);
  const std::string where = path + name + ".";
  const std::string dtype = Get<std::string>(b, "dtype", where);
  if (dtype == "f32") return ReadBlock<float>(columns, name, path, rows);
  const double offset = b.contains("offset") ? Get<double>(b, "offset", where) : 0.0;
  const double scale = b.contains("scale") ? Get<double>(b, "scale", where) : 1.0;
  const auto values = [&](const auto& raw) {
    std::vector<float> out(raw.size());
    for (std::size_t i = 0; i < raw.size(); ++i) {
      out[i] = static_cast<float>(offset + scale * raw[i]);
    }
    return out;
  };
  if (dtype == "u8") return values(ReadBlock<std::uint8_t>(columns, name, path, rows));
  if (dtype == "u16") return values(ReadBlock<std::uint16_t>(columns, name, path, rows));
  throw std::runtime_error("recording: block '" + path + name + "' has dtype '" + dtype +
                           "', expected 'f32', 'u16' or 'u8'");
}

}  // namespace

int Recording::TorsoIndex() const {
  for (int b = 0; b < bodies(); ++b) {
    if (model.bodies[static_cast<std::size_t>(b)].name == "torso") return b;
  }
  return 0;
}

Vec3 Recording::body_position(int frame, int body) const {
  const float* p = body_poses.data() + (static_cast<std::size_t>(frame) * model.bodies.size() +
                                        static_cast<std::size_t>(body)) *
                                           kPoseFloats;
  return {p[0], p[1], p[2]};
}

int Recording::FrameAt(double time) const {
  const auto it = std::upper_bound(t.begin(), t.end(), static_cast<float>(time));
  return it == t.begin() ? 0 : static_cast<int>(it - t.begin()) - 1;
}

std::string RecordingToJson(const Recording& r, const RecordingJsonOptions& options) {
  const auto n = static_cast<std::size_t>(r.frames());
  const auto nb = static_cast<std::size_t>(r.bodies());
  json frames = {{"rate", r.frame_rate},
                 {"count", n},
                 {"t", Block(r.t, {n})},
                 {"p_est", Block(r.p_est, {n, 3})},
                 {"contacts", Block(r.contacts, {n})}};
  if (json q = QuantisedPosesJson(r.body_poses, n, nb); !q.is_null()) {
    frames["body_pose_q"] = std::move(q);
  } else {
    frames["body_pose"] = Block(r.body_poses, {n, nb, std::size_t{kPoseFloats}});
  }
  if (options.include_qpos) {
    frames["qpos"] = Block(r.qpos, {n, static_cast<std::size_t>(r.model.nq)});
  }
  std::vector<float> patch_values;
  patch_values.reserve(r.patches.size() * 8);
  for (const RecordedPatch& p : r.patches) {
    patch_values.insert(patch_values.end(),
                        {p.t, p.x, p.y, p.yaw, p.half_length, p.half_width, p.r_e, p.h_e});
  }
  json patches = {{"count", r.patches.size()},
                  {"fields", {"t", "x", "y", "yaw", "half_length", "half_width", "r_e", "h_e"}},
                  {"data", Block(patch_values, {r.patches.size(), 8})}};
  json columns = json::object();
  for (const std::string& name : r.signals.names()) {
    columns[name] = SignalBlock(r.signals.Column(name));
  }
  const json doc = {
      {"format", kRecordingFormat},
      {"version", kRecordingVersion},
      {"scenario", r.scenario},
      {"mode", r.mode},
      {"seed", r.seed},
      {"notes", r.notes},
      {"model", ModelJson(r.model)},
      {"mass", r.mass},
      {"legs", kLegNames},  // bit l of a contacts byte is leg kLegNames[l]
      {"camera", {{"width", r.camera_width}, {"height", r.camera_height}, {"far", r.camera_far}}},
      {"terrain", TerrainJson(r.terrain)},
      {"frames", frames},
      {"patches", patches},
      {"signals",
       {{"count", r.signals.rows()}, {"names", r.signals.names()}, {"columns", columns}}}};
  return doc.dump();
}

std::string RecordingChunkJson(const Recording& r, int from_frame, int from_patch, int from_signal,
                               bool done) {
  const auto clamp = [](int v, std::size_t n) {
    return std::min(static_cast<std::size_t>(std::max(v, 0)), n);
  };
  const std::size_t f0 = clamp(from_frame, r.t.size());
  const std::size_t n = r.t.size() - f0;
  const auto nb = static_cast<std::size_t>(r.bodies());
  auto tail = [](const auto& v, std::size_t from) {
    return std::vector<typename std::decay_t<decltype(v)>::value_type>(
        v.begin() + static_cast<std::ptrdiff_t>(from), v.end());
  };
  json frames = {{"from", f0},
                 {"count", n},
                 {"t", Block(tail(r.t, f0), {n})},
                 {"body_pose", Block(tail(r.body_poses, f0 * nb * kPoseFloats),
                                     {n, nb, std::size_t{kPoseFloats}})},
                 {"p_est", Block(tail(r.p_est, f0 * 3), {n, 3})},
                 {"contacts", Block(tail(r.contacts, f0), {n})}};
  const std::size_t p0 = clamp(from_patch, r.patches.size());
  std::vector<float> patch_values;
  for (std::size_t i = p0; i < r.patches.size(); ++i) {
    const RecordedPatch& p = r.patches[i];
    patch_values.insert(patch_values.end(),
                        {p.t, p.x, p.y, p.yaw, p.half_length, p.half_width, p.r_e, p.h_e});
  }
  const std::size_t np = r.patches.size() - p0;
  const std::size_t s0 = clamp(from_signal, r.signals.rows());
  json columns = json::object();
  for (const std::string& name : r.signals.names()) {
    const std::vector<double>& c = r.signals.Column(name);
    columns[name] = Block(std::vector<float>(c.begin() + static_cast<std::ptrdiff_t>(s0), c.end()),
                          {c.size() - s0});
  }
  const json chunk = {{"done", done},
                      {"frames", frames},
                      {"patches", {{"count", np}, {"data", Block(patch_values, {np, 8})}}},
                      {"signals", {{"count", r.signals.rows() - s0}, {"columns", columns}}}};
  return chunk.dump();
}

namespace {

/// Parses a recording's text, with JSON errors reported as recording errors.
json ParseRecordingText(const std::string& text) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for a number beyond double (1e400)
    throw std::runtime_error(std::string("recording: not JSON: ") + e.what());
  }
}

/// Checks the recording's format tag and returns its version, rejecting unsupported ones.
int RecordingVersion(const json& j) {
  if (Get<std::string>(j, "format", "") != kRecordingFormat) {
    throw std::runtime_error("recording: key 'format' is not '" + std::string(kRecordingFormat) +
                             "'");
  }
  const int version = Get<int>(j, "version", "");
  if (version < kRecordingOldestVersion || version > kRecordingVersion) {
    throw std::runtime_error("recording: key 'version' value " + std::to_string(version) +
                             " is not a supported one (" + std::to_string(kRecordingOldestVersion) +
                             " to " + std::to_string(kRecordingVersion) + ")");
  }
  return version;
}

/// Reads the `frames` object into `r` (whose model is already read).
void ReadFrames(const json& f, int version, Recording& r) {
  r.frame_rate = Get<double>(f, "rate", "frames.");
  const auto n = Get<std::size_t>(f, "count", "frames.");
  const auto nb = static_cast<std::size_t>(r.bodies());
  r.t = ReadBlock<float>(f, "t", "frames.", n);
  // Version 1 has f32 poses only; version 2 quantised ones unless they did not fit.
  r.body_poses = version >= 2 && !f.contains("body_pose")
                     ? ReadQuantisedPoses(Sub(f, "body_pose_q", "frames."), n, nb)
                     : ReadBlock<float>(f, "body_pose", "frames.", n * nb * kPoseFloats);
  r.p_est = ReadBlock<float>(f, "p_est", "frames.", n * 3);
  r.contacts = ReadBlock<std::uint8_t>(f, "contacts", "frames.", n);
  if (f.contains("qpos")) {
    r.qpos = ReadBlock<float>(f, "qpos", "frames.", n * static_cast<std::size_t>(r.model.nq));
  }
}

/// Reads the `patches` object into `r.patches`.
void ReadPatches(const json& p, Recording& r) {
  const auto np = Get<std::size_t>(p, "count", "patches.");
  const auto pv = ReadBlock<float>(p, "data", "patches.");
  // Eight values a patch, compared by division: a count of 2^61 times 8 wraps to 0.
  if (pv.size() % 8 != 0 || pv.size() / 8 != np) {
    throw std::runtime_error("recording: block 'patches.data' holds " + std::to_string(pv.size()) +
                             " values, not 8 for each of 'patches.count' " + std::to_string(np));
  }
  for (std::size_t i = 0; i < np; ++i) {
    const float* v = pv.data() + 8 * i;
    r.patches.push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]});
  }
}

/// Reads the `signals` object back into a timeseries.
Timeseries ReadSignals(const json& s) {
  const auto names = Get<std::vector<std::string>>(s, "names", "signals.");
  const auto rows = Get<std::size_t>(s, "count", "signals.");
  // Without columns nothing bounds the rows by the data.
  if (names.empty() && rows != 0) {
    throw std::runtime_error("recording: key 'signals.count' is " + std::to_string(rows) +
                             " but 'signals.names' is empty");
  }
  std::vector<std::vector<float>> cols;
  for (const std::string& name : names) {
    cols.push_back(ReadSignalColumn(Sub(s, "columns", "signals."), name, rows));
  }
  Timeseries signals(names);
  std::vector<double> row(names.size());
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::size_t c = 0; c < names.size(); ++c) row[c] = cols[c][i];
    signals.Append(row);
  }
  return signals;
}

}  // namespace

Recording RecordingFromJson(const std::string& text) {
  const json j = ParseRecordingText(text);
  const int version = RecordingVersion(j);
  Recording r;
  r.scenario = Get<std::string>(j, "scenario", "");
  r.mode = Get<std::string>(j, "mode", "");
  r.seed = Get<int>(j, "seed", "");
  r.notes = Get<std::vector<std::string>>(j, "notes", "");
  r.model = ModelFromJson(Sub(j, "model", ""));
  r.mass = Get<double>(j, "mass", "");
  const json& cam = Sub(j, "camera", "");
  r.camera_width = Get<int>(cam, "width", "camera.");
  r.camera_height = Get<int>(cam, "height", "camera.");
  r.camera_far = Get<double>(cam, "far", "camera.");
  r.terrain = TerrainFromJson(Sub(j, "terrain", ""));
  ReadFrames(Sub(j, "frames", ""), version, r);
  ReadPatches(Sub(j, "patches", ""), r);
  r.signals = ReadSignals(Sub(j, "signals", ""));
  return r;
}

}  // namespace weaver::experiments
