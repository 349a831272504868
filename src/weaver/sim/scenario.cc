#include "weaver/sim/scenario.h"

#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>
#include <utility>

#include "weaver/common/config.h"
#include "weaver/common/yaml_text.h"
#include "weaver/model/leg_id.h"

namespace weaver::sim {

/// Built-in course files, generated from scenarios/*.yaml by terrain.cmake.
struct BuiltinScenarioFile {
  const char* name;
  const char* text;
};
extern const BuiltinScenarioFile kBuiltinScenarioFiles[];
extern const std::size_t kBuiltinScenarioFileCount;

namespace {

struct SurfacePreset {
  const char* name;
  double friction;
};

// Coulomb friction of a rubber-tipped foot on each surface; the paper gives none. Plastic,
// wood, soil and rubber are textbook-order values for rubber on the named material. Concrete:
// rubber on concrete, mu_s 1.0 and mu_k 0.8 (Serway & Jewett, Physics for Scientists and
// Engineers, table of coefficients of friction); the kinetic value, since MuJoCo's single
// Coulomb coefficient is what a slipping foot meets.
// On loose granular ground the foot's grip is bounded by the shear strength of the grains
// themselves, mu = tan(phi) with phi the drained friction angle: loose sand 27-30 deg, gravel
// with sand 34-48 deg (B. M. Das, Principles of Geotechnical Engineering, table of typical
// friction angles of granular soils): sand tan(30 deg) = 0.58, gravel tan(40 deg) = 0.84.
constexpr std::array<SurfacePreset, 7> kSurfaces = {{{"plastic", 0.6},
                                                     {"wood", 0.7},
                                                     {"soil", 0.8},
                                                     {"concrete", 0.8},
                                                     {"sand", 0.58},
                                                     {"gravel", 0.84},
                                                     {"rubber", 1.0}}};

constexpr std::array<const char*, 4> kTypeNames = {"flat", "slope", "blocks", "rough"};

std::string Show(const YAML::Node& node) { return ShowYamlNode(node); }

std::string Num(double value) {
  std::ostringstream s;
  s.precision(12);
  s << value;
  return s.str();
}

bool ParseDouble(const YAML::Node& node, double* out) {
  if (!node.IsScalar() || node.Scalar().empty()) return false;
  const std::string& s = node.Scalar();
  char* end = nullptr;
  const double value = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return false;
  *out = value;
  return true;
}

/// Strict reader of one YAML mapping: records every problem with its key path and value.
class MapReader {
 public:
  MapReader(YAML::Node node, std::string path, std::vector<std::string>* problems)
      : node_(std::move(node)), path_(std::move(path)), problems_(problems) {}

  std::string Key(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  /// Looks up `key`; records a missing required key.
  YAML::Node Get(const std::string& key, bool required = true) {
    visited_.insert(key);
    YAML::Node child = node_[key];
    if (!child.IsDefined() && required) problems_->push_back(Key(key) + ": missing key");
    return child;
  }

  bool Has(const std::string& key) const { return node_[key].IsDefined(); }

  /// Reads a number in [min, max]; false (problem recorded) if absent or invalid.
  bool Number(const std::string& key, double min, double max, const char* unit, double* out,
              bool required = true) {
    const YAML::Node child = Get(key, required);
    if (!child.IsDefined()) return false;
    return CheckNumber(Key(key), child, min, max, unit, out);
  }

  bool CheckNumber(const std::string& path, const YAML::Node& child, double min, double max,
                   const char* unit, double* out) {
    double value = 0.0;
    if (!ParseDouble(child, &value)) {
      problems_->push_back(path + ": expected a number [" + unit + "], got " + Show(child));
      return false;
    }
    if (!std::isfinite(value) || value < min || value > max) {
      problems_->push_back(path + ": value " + Show(child) + " is out of range [" + Num(min) +
                           ", " + Num(max) + "] " + unit);
      return false;
    }
    *out = value;
    return true;
  }

  bool String(const std::string& key, std::string* out, bool required = true) {
    const YAML::Node child = Get(key, required);
    if (!child.IsDefined()) return false;
    if (!child.IsScalar()) {
      problems_->push_back(Key(key) + ": expected a string, got " + Show(child));
      return false;
    }
    *out = child.Scalar();
    return true;
  }

  /// Records every key that was never asked for.
  void Finish() {
    for (const auto& entry : node_) {
      // A key that is not a scalar ({a: 1}: 2, or an empty key) can name no field.
      const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : Show(entry.first);
      if (!entry.first.IsScalar() || visited_.count(key) == 0) {
        problems_->push_back(Key(key) + ": unknown key (value " + Show(entry.second) + ")");
      }
    }
  }

  std::vector<std::string>* problems() const { return problems_; }

 private:
  YAML::Node node_;
  std::string path_;
  std::vector<std::string>* problems_;
  std::set<std::string> visited_;
};

/// Reads `surface` (required or with a default) and its friction.
void ReadSurface(MapReader& r, bool required, const char* fallback, SegmentSpec* s) {
  s->surface = fallback;
  if (!required && !r.Has("surface")) {
    r.Get("surface", false);
  } else if (!r.String("surface", &s->surface, required)) {
    return;
  }
  const std::optional<double> mu = SurfaceFriction(s->surface);
  if (mu) {
    s->friction = *mu;
  } else {
    r.problems()->push_back(r.Key("surface") + ": value '" + s->surface + "' is not one of {" +
                            SurfaceNames() + "}");
  }
}

/// The optional mapping `key` of `parent`: an undefined node when absent, and a problem naming
/// the expected `fields` (also an undefined node) when it is not a mapping.
YAML::Node OptionalMapping(MapReader& parent, const char* key, const char* fields) {
  const YAML::Node node = parent.Get(key, false);
  if (!node.IsDefined() || node.IsMap()) return node;
  parent.problems()->push_back(parent.Key(key) + ": expected a mapping {" + fields + "}, got " +
                               Show(node));
  return YAML::Node(YAML::NodeType::Undefined);
}

void ReadGrass(MapReader& parent, SegmentSpec* s) {
  const YAML::Node node =
      OptionalMapping(parent, "grass", "height, density, drag, stem_rigidity, slip_angle_deg");
  if (!node.IsDefined()) return;
  MapReader r(node, parent.Key("grass"), parent.problems());
  GrassSpec g;
  r.Number("height", 0.01, 1.5, "m", &g.height);
  r.Number("density", 1.0, 20000.0, "1/m^2", &g.density);
  r.Number("drag", 0.0, 100.0, "N s/m", &g.drag);
  r.Number("stem_rigidity", 0.0, 1.0, "N m^2", &g.stem_rigidity, false);
  r.Number("slip_angle_deg", 1.0, 80.0, "deg", &g.slip_angle_deg, false);
  r.Finish();
  s->grass = g;
}

void ReadStones(MapReader& parent, SegmentSpec* s) {
  const YAML::Node node =
      OptionalMapping(parent, "stones", "density, size_min, size_max, rock_density");
  if (!node.IsDefined()) return;
  MapReader r(node, parent.Key("stones"), parent.problems());
  StonesSpec st;
  r.Number("density", 0.1, 200.0, "1/m^2", &st.density);
  r.Number("size_min", 0.005, 0.2, "m", &st.size_min);
  r.Number("size_max", 0.005, 0.3, "m", &st.size_max);
  r.Number("rock_density", 1000.0, 4000.0, "kg/m^3", &st.rock_density, false);
  r.Finish();
  if (st.size_max < st.size_min) {
    parent.problems()->push_back(parent.Key("stones") + ".size_max: value " +
                                 std::to_string(st.size_max) + " is below size_min " +
                                 std::to_string(st.size_min));
  }
  s->stones = st;
}

SegmentSpec ReadSegment(const YAML::Node& node, const std::string& path,
                        std::vector<std::string>* problems) {
  SegmentSpec s;
  if (!node.IsMap()) {
    problems->push_back(path + ": expected a mapping {name, type, length, ...}, got " + Show(node));
    return s;
  }
  MapReader r(node, path, problems);
  r.String("name", &s.name);
  r.Number("length", 0.05, 100.0, "m", &s.length);
  std::string type;
  if (r.String("type", &type)) {
    bool known = false;
    for (std::size_t i = 0; i < kTypeNames.size(); ++i) {
      if (type == kTypeNames[i]) {
        s.type = static_cast<SegmentType>(i);
        known = true;
      }
    }
    if (!known) {
      problems->push_back(r.Key("type") + ": value '" + type +
                          "' is not one of {flat, slope, blocks, rough}");
    }
    // The parameters of the type; the surface of non-flat segments defaults to their material.
    switch (s.type) {
      case SegmentType::kFlat:
        if (known) ReadSurface(r, true, "plastic", &s);
        break;
      case SegmentType::kSlope:
        ReadSurface(r, false, "wood", &s);
        r.Number("angle_deg", 0.0, 45.0, "deg", &s.angle_deg);
        if (r.Has("profile")) {
          std::string profile;
          if (r.String("profile", &profile)) {
            bool found = false;
            for (std::size_t k = 0; k < std::size(kSlopeProfileNames); ++k) {
              if (profile == kSlopeProfileNames[k]) {
                s.profile = static_cast<SlopeProfile>(k);
                found = true;
              }
            }
            if (!found) {
              problems->push_back(r.Key("profile") + ": value '" + profile +
                                  "' is not one of {ridge, up, down, cross}");
            }
          }
        }
        break;
      case SegmentType::kBlocks:
        ReadSurface(r, false, "wood", &s);
        r.Number("max_height", 0.001, 0.5, "m", &s.max_height);
        r.Number("block_size", 0.02, 2.0, "m", &s.block_size);
        s.max_step = s.max_height;
        r.Number("max_step", 0.001, 0.5, "m", &s.max_step, false);
        break;
      case SegmentType::kRough:
        ReadSurface(r, false, "gravel", &s);
        r.Number("max_height", 0.001, 0.5, "m", &s.max_height);
        r.Number("feature_size", 0.01, 2.0, "m", &s.feature_size);
        break;
    }
    // An unknown type has no parameters to check; do not report them as unknown keys too.
    if (!known) return s;
  }
  ReadGrass(r, &s);
  ReadStones(r, &s);
  r.Finish();
  return s;
}

void ReadWaypoints(MapReader& r, Scenario* sc) {
  const YAML::Node node = r.Get("waypoints");
  if (!node.IsDefined()) return;
  if (!node.IsSequence() || node.size() < 2) {
    r.problems()->push_back(r.Key("waypoints") +
                            ": expected a list of at least two [x, y] points, got " + Show(node));
    return;
  }
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string path = "waypoints[" + std::to_string(i) + "]";
    const YAML::Node p = node[i];
    if (!p.IsSequence() || p.size() != 2) {
      r.problems()->push_back(path + ": expected [x, y], got " + Show(p));
      continue;
    }
    Vec2 w = Vec2::Zero();
    r.CheckNumber(path + "[0]", p[0], -1000.0, 1000.0, "m", &w.x());
    r.CheckNumber(path + "[1]", p[1], -1000.0, 1000.0, "m", &w.y());
    sc->waypoints.push_back(w);
  }
}

// What a fault kind's `target` names, and its range; nullptr when it takes none.
const char* FaultTarget(stack::FaultKind k, int* lo, int* hi) {
  using K = stack::FaultKind;
  switch (k) {
    case K::kBusTimeout:
      *lo = 0;
      *hi = 1;
      return "bus";
    case K::kBusCorrupt:
    case K::kServoOverload:
    case K::kServoOverheat:
    case K::kNanReading:
    case K::kOutOfRange:
      *lo = 0;
      *hi = kNumJoints - 1;
      return "servo (JointIndex)";
    case K::kDeadLeg:
      *lo = 1;
      *hi = kNumLegs;
      return "leg (paper number)";
    default:
      return nullptr;
  }
}

// What a fault kind's `magnitude` means and its range; nullptr when it takes none.
const char* FaultMagnitude(stack::FaultKind k, double* lo, double* hi) {
  using K = stack::FaultKind;
  switch (k) {
    case K::kCameraNoise:
      *lo = 0.0;
      *hi = 255.0;
      return "grey levels";
    case K::kImuBias:
      *lo = -10.0;
      *hi = 10.0;
      return "rad/s";
    case K::kOutOfRange:
      *lo = -100.0;
      *hi = 100.0;
      return "rad";
    default:
      return nullptr;
  }
}

std::string FaultKindList() {
  std::string names;
  for (const char* n : stack::kFaultKindNames)
    names += (names.empty() ? "" : ", ") + std::string(n);
  return names;
}

ScheduledFault ReadFault(const YAML::Node& node, const std::string& path,
                         const std::set<std::string>& segment_names,
                         std::vector<std::string>* problems) {
  ScheduledFault f;
  if (!node.IsMap()) {
    problems->push_back(path +
                        ": expected a mapping {kind, at | segment, duration, target, "
                        "magnitude}, got " +
                        Show(node));
    return f;
  }
  MapReader r(node, path, problems);
  std::string kind;
  if (r.String("kind", &kind)) {
    const std::optional<stack::FaultKind> k = stack::ParseFaultKind(kind);
    if (!k) {
      problems->push_back(r.Key("kind") + ": value '" + kind + "' is not one of {" +
                          FaultKindList() + "}");
      r.Finish();
      return f;
    }
    f.spec.kind = *k;
  } else {
    r.Finish();
    return f;
  }
  const bool by_time = r.Has("at");
  const bool by_segment = r.Has("segment");
  if (by_time == by_segment) {
    problems->push_back(path + ": needs exactly one of 'at' (time [s]) or 'segment' (name)");
  }
  if (by_time) r.Number("at", 0.0, 1e6, "s", &f.spec.at_s);
  if (by_segment && r.String("segment", &f.segment) && segment_names.count(f.segment) == 0) {
    problems->push_back(r.Key("segment") + ": value '" + f.segment +
                        "' is not a segment of this course");
  }
  if (r.Has("duration")) r.Number("duration", 1e-3, 1e6, "s", &f.spec.duration_s);
  int lo = 0;
  int hi = 0;
  if (const char* what = FaultTarget(f.spec.kind, &lo, &hi)) {
    double target = 0.0;
    const YAML::Node t = r.Get("target");
    if (t.IsDefined()) {
      if (!ParseDouble(t, &target) || target != std::floor(target) || target < lo || target > hi) {
        problems->push_back(r.Key("target") + ": value " + Show(t) + " is not a " + what + " in [" +
                            std::to_string(lo) + ", " + std::to_string(hi) + "]");
      } else {
        f.spec.target = static_cast<int>(target);
      }
    }
  }
  double mlo = 0.0;
  double mhi = 0.0;
  if (const char* unit = FaultMagnitude(f.spec.kind, &mlo, &mhi)) {
    r.Number("magnitude", mlo, mhi, unit, &f.spec.magnitude);
  }
  r.Finish();
  return f;
}

}  // namespace

const char* SegmentTypeName(SegmentType type) { return kTypeNames[static_cast<std::size_t>(type)]; }

double Scenario::length() const {
  double total = 0.0;
  for (const auto& s : segments) total += s.length;
  return total;
}

std::optional<double> SurfaceFriction(std::string_view surface) {
  for (const auto& p : kSurfaces) {
    if (surface == p.name) return p.friction;
  }
  return std::nullopt;
}

std::string SurfaceNames() {
  std::string names;
  for (const auto& p : kSurfaces) names += (names.empty() ? "" : ", ") + std::string(p.name);
  return names;
}

Scenario ParseScenario(const std::string& text, const std::string& source) {
  std::vector<std::string> problems;
  Scenario sc;
  sc.source = source;
  YAML::Node root;
  if (const std::string why = NotTextReason(text); !why.empty()) {
    throw ConfigError(source, {"not a scenario file: " + why});
  }
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source, {"YAML syntax error at line " + std::to_string(e.mark.line + 1) +
                               ", column " + std::to_string(e.mark.column + 1) + ": " + e.msg});
  }
  if (!root.IsMap()) throw ConfigError(source, {"top level must be a mapping, got " + Show(root)});

  MapReader r(root, "", &problems);
  r.String("name", &sc.name);
  r.Number("width", 0.2, 20.0, "m", &sc.width);
  double seed = 0.0;
  const YAML::Node seed_node = r.Get("seed");
  if (seed_node.IsDefined()) {
    if (!ParseDouble(seed_node, &seed) || seed != std::floor(seed) || seed < 0.0 ||
        seed > 4294967295.0) {
      problems.push_back("seed: expected an integer in [0, 4294967295], got " + Show(seed_node));
    } else {
      sc.seed = static_cast<std::uint32_t>(seed);
    }
  }
  ReadWaypoints(r, &sc);
  const YAML::Node segments = r.Get("segments");
  if (segments.IsDefined()) {
    if (!segments.IsSequence() || segments.size() == 0) {
      problems.push_back("segments: expected a non-empty list of segments, got " + Show(segments));
    } else {
      std::set<std::string> names;
      for (std::size_t i = 0; i < segments.size(); ++i) {
        const std::string path = "segments[" + std::to_string(i) + "]";
        SegmentSpec s = ReadSegment(segments[i], path, &problems);
        if (!s.name.empty() && !names.insert(s.name).second) {
          problems.push_back(path + ".name: value '" + s.name + "' is used by another segment");
        }
        sc.segments.push_back(std::move(s));
      }
    }
  }
  const YAML::Node faults = r.Get("faults", false);
  if (faults.IsDefined()) {
    if (!faults.IsSequence()) {
      problems.push_back("faults: expected a list of faults, got " + Show(faults));
    } else {
      std::set<std::string> names;
      for (const SegmentSpec& s : sc.segments) names.insert(s.name);
      for (std::size_t i = 0; i < faults.size(); ++i) {
        sc.faults.push_back(
            ReadFault(faults[i], "faults[" + std::to_string(i) + "]", names, &problems));
      }
    }
  }
  r.Finish();
  if (!problems.empty()) throw ConfigError(source, problems);
  return sc;
}

std::vector<std::string> BuiltinScenarioNames() {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < kBuiltinScenarioFileCount; ++i) {
    names.emplace_back(kBuiltinScenarioFiles[i].name);
  }
  return names;
}

std::string_view BuiltinScenarioText(std::string_view name) {
  for (std::size_t i = 0; i < kBuiltinScenarioFileCount; ++i) {
    if (name == kBuiltinScenarioFiles[i].name) return kBuiltinScenarioFiles[i].text;
  }
  return {};
}

Scenario LoadScenario(const std::string& name_or_path) {
  const std::string_view builtin = BuiltinScenarioText(name_or_path);
  if (!builtin.empty()) return ParseScenario(std::string(builtin), "builtin:" + name_or_path);
  std::string text;
  try {
    text = ReadConfigFileText(name_or_path);
  } catch (const ConfigError&) {
    std::string names;
    for (const auto& n : BuiltinScenarioNames()) names += (names.empty() ? "" : ", ") + n;
    throw ConfigError(name_or_path,
                      {"not a built-in scenario (" + names + ") and not a readable file"});
  }
  return ParseScenario(text, name_or_path);
}

}  // namespace weaver::sim
