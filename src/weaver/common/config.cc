#include "weaver/common/config.h"

#include <yaml-cpp/yaml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include "weaver/common/yaml_text.h"

namespace weaver {

namespace {

// Length of the UTF-8 sequence that starts at s[i], or 0 when it is not valid UTF-8.
std::size_t Utf8Length(const std::string& s, std::size_t i) {
  const auto c = static_cast<unsigned char>(s[i]);
  std::size_t n = c < 0x80           ? 1
                  : (c >> 5) == 0x6  ? 2
                  : (c >> 4) == 0xE  ? 3
                  : (c >> 3) == 0x1E ? 4
                                     : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return 0;
  }
  return n;
}

// `text` with control characters and non-UTF-8 bytes as \xNN, cut after kMaxShownValue
// characters.
std::string Printable(const std::string& text) {
  std::string out;
  std::size_t chars = 0;
  std::size_t i = 0;
  while (i < text.size() && chars < kMaxShownValue) {
    const std::size_t n = Utf8Length(text, i);
    const auto c = static_cast<unsigned char>(text[i]);
    if (n == 0 || (n == 1 && (c < 0x20 || c == 0x7F))) {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02X", c);
      out += hex;
      i += 1;
    } else {
      out.append(text, i, n);
      i += n;
    }
    ++chars;
  }
  if (i < text.size()) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

}  // namespace

std::string ShowYamlNode(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "null";
  if (node.IsScalar()) return "'" + Printable(node.Scalar()) + "'";
  YAML::Emitter out;
  out << YAML::Flow << node;
  return Printable(out.c_str());
}

std::string NotTextReason(const std::string& text) {
  for (std::size_t i = 0; i < text.size();) {
    if (text[i] == '\0') return "binary data (a NUL byte at byte " + std::to_string(i) + ")";
    const std::size_t n = Utf8Length(text, i);
    if (n == 0) {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "0x%02X", static_cast<unsigned char>(text[i]));
      return std::string("not UTF-8 text (byte ") + hex + " at byte " + std::to_string(i) + ")";
    }
    i += n;
  }
  return "";
}

namespace config_internal {

/// One mapping being read: its node, key path and the keys visited so far.
struct ReaderState {
  YAML::Node node;
  std::string path;  ///< "" for the root, else "a.b".
  std::shared_ptr<std::vector<std::string>> problems;
  std::string source;
  std::set<std::string> visited;
  bool ok = true;
};

}  // namespace config_internal

namespace {

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Show(const YAML::Node& node) { return ShowYamlNode(node); }

/// A user's text cut to a length that keeps an error message on one readable line.
std::string ShowCut(const std::string& text) {
  constexpr std::size_t kMax = 80;
  return text.size() <= kMax ? text : text.substr(0, kMax - 3) + "...";
}

// The shortest text that reads back as the same double (std::to_chars), so that a config
// printed and loaded again (`weaver config`, `--set`) is the config it was, to the last bit.
std::string FormatNumber(double value) {
  std::array<char, 32> buffer{};
  const auto [end, error] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  std::string text = error == std::errc() ? std::string(buffer.data(), end) : "nan";
  // Keep doubles recognisable as floating point when printed back.
  if (text.find_first_of(".eE") == std::string::npos && text.find("inf") == std::string::npos &&
      text.find("nan") == std::string::npos) {
    text += ".0";
  }
  return text;
}

std::string FormatRange(const Range& r) {
  return "[" + FormatNumber(r.min) + ", " + FormatNumber(r.max) + "]";
}

/// Parses a scalar as a finite double; false if it is not a number.
bool ParseDouble(const YAML::Node& node, double* out) {
  if (!node.IsScalar()) return false;
  const std::string& s = node.Scalar();
  if (s.empty()) return false;
  char* end = nullptr;
  const double value = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return false;
  *out = value;
  return true;
}

}  // namespace

ConfigError::ConfigError(std::string source, std::vector<std::string> problems)
    : std::runtime_error([&] {
        std::string message = "invalid configuration in " + source + ":";
        for (const auto& p : problems) message += "\n  " + source + ": " + p;
        return message;
      }()),
      source_(std::move(source)),
      problems_(std::move(problems)) {}

void ConfigProblems::Add(const std::string& key, const std::string& message) const {
  sink_->push_back(Join(path_, key) + ": " + message);
}

ConfigReader::ConfigReader(std::unique_ptr<config_internal::ReaderState> state)
    : state_(std::move(state)) {}
ConfigReader::~ConfigReader() = default;
ConfigReader::ConfigReader(ConfigReader&&) noexcept = default;
ConfigReader& ConfigReader::operator=(ConfigReader&&) noexcept = default;

ConfigReader ConfigReader::Parse(const std::string& text, const std::string& source) {
  auto state = std::make_unique<config_internal::ReaderState>();
  state->problems = std::make_shared<std::vector<std::string>>();
  state->source = source;
  if (const std::string why = NotTextReason(text); !why.empty()) {
    state->problems->push_back("not a configuration file: " + why);
    state->ok = false;
    return ConfigReader(std::move(state));
  }
  try {
    state->node = YAML::Load(text);
    if (!state->node.IsMap()) {
      state->problems->push_back("top level must be a mapping of sections, got " +
                                 Show(state->node));
      state->ok = false;
    }
  } catch (const YAML::Exception& e) {
    state->problems->push_back("YAML syntax error at line " + std::to_string(e.mark.line + 1) +
                               ", column " + std::to_string(e.mark.column + 1) + ": " +
                               Printable(e.msg));
    state->ok = false;
  }
  return ConfigReader(std::move(state));
}

bool ConfigReader::ok() const { return state_->ok; }

ConfigProblems ConfigReader::problems() {
  return ConfigProblems(state_->problems.get(), state_->path);
}

void ConfigReader::ThrowIfProblems() const {
  if (!state_->problems->empty()) throw ConfigError(state_->source, *state_->problems);
}

ConfigReader ConfigReader::Child(const char* key) {
  auto child = std::make_unique<config_internal::ReaderState>();
  child->problems = state_->problems;
  child->source = state_->source;
  child->path = Join(state_->path, key);
  state_->visited.insert(key);
  const YAML::Node node = state_->node[key];
  if (!node.IsDefined()) {
    state_->problems->push_back(child->path + ": missing section");
    child->ok = false;
  } else if (!node.IsMap()) {
    state_->problems->push_back(child->path + ": expected a mapping, got " + Show(node));
    child->ok = false;
  } else {
    child->node = node;
  }
  return ConfigReader(std::move(child));
}

void ConfigReader::FinishSection() {
  for (const auto& entry : state_->node) {
    // A key that is not a scalar ({a: 1}: 2, or an empty key) can name no field.
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : Show(entry.first);
    if (!entry.first.IsScalar() || state_->visited.count(key) == 0) {
      state_->problems->push_back(Join(state_->path, key) + ": unknown key (value " +
                                  Show(entry.second) + ")");
    }
  }
}

namespace {

/// Looks up `key`, recording a missing key. Returns an undefined node on failure.
YAML::Node Lookup(config_internal::ReaderState& s, const char* key) {
  s.visited.insert(key);
  YAML::Node node = s.node[key];
  if (!node.IsDefined()) s.problems->push_back(Join(s.path, key) + ": missing key");
  return node;
}

void CheckRange(config_internal::ReaderState& s, const char* key, double value,
                const FieldInfo& info) {
  if (!std::isfinite(value)) {
    s.problems->push_back(Join(s.path, key) + ": value " + FormatNumber(value) +
                          " is not a finite number");
  } else if (value < info.range.min || value > info.range.max) {
    s.problems->push_back(Join(s.path, key) + ": value " + FormatNumber(value) +
                          " is out of range " + FormatRange(info.range) + " " + info.unit);
  }
}

}  // namespace

void ConfigReader::Field(const char* key, double& value, const FieldInfo& info) {
  const YAML::Node node = Lookup(*state_, key);
  if (!node.IsDefined()) return;
  double parsed = 0.0;
  if (!ParseDouble(node, &parsed)) {
    state_->problems->push_back(Join(state_->path, key) + ": expected a number [" + info.unit +
                                "], got " + Show(node));
    return;
  }
  CheckRange(*state_, key, parsed, info);
  value = parsed;
}

void ConfigReader::Field(const char* key, int& value, const FieldInfo& info) {
  const YAML::Node node = Lookup(*state_, key);
  if (!node.IsDefined()) return;
  double parsed = 0.0;
  if (!ParseDouble(node, &parsed) || parsed != std::floor(parsed) || std::abs(parsed) > 1e9) {
    state_->problems->push_back(Join(state_->path, key) + ": expected an integer, got " +
                                Show(node));
    return;
  }
  CheckRange(*state_, key, parsed, info);
  value = static_cast<int>(parsed);
}

void ConfigReader::Field(const char* key, bool& value, const FieldInfo& /*info*/) {
  const YAML::Node node = Lookup(*state_, key);
  if (!node.IsDefined()) return;
  if (node.IsScalar() && (node.Scalar() == "true" || node.Scalar() == "false")) {
    value = node.Scalar() == "true";
  } else {
    state_->problems->push_back(Join(state_->path, key) + ": expected true or false, got " +
                                Show(node));
  }
}

void ConfigReader::Field(const char* key, std::string& value, const FieldInfo& /*info*/) {
  const YAML::Node node = Lookup(*state_, key);
  if (!node.IsDefined()) return;
  if (!node.IsScalar()) {
    state_->problems->push_back(Join(state_->path, key) + ": expected a string, got " + Show(node));
    return;
  }
  value = node.Scalar();
}

void ConfigReader::Field(const char* key, std::vector<double>& value, const FieldInfo& info) {
  const YAML::Node node = Lookup(*state_, key);
  if (!node.IsDefined()) return;
  if (!node.IsSequence()) {
    state_->problems->push_back(Join(state_->path, key) + ": expected a list of numbers, got " +
                                Show(node));
    return;
  }
  std::vector<double> parsed;
  for (std::size_t i = 0; i < node.size(); ++i) {
    double x = 0.0;
    const std::string item_key = std::string(key) + "[" + std::to_string(i) + "]";
    if (!ParseDouble(node[i], &x)) {
      state_->problems->push_back(Join(state_->path, item_key) + ": expected a number, got " +
                                  Show(node[i]));
      return;
    }
    CheckRange(*state_, item_key.c_str(), x, info);
    parsed.push_back(x);
  }
  value = std::move(parsed);
}

void ConfigReader::ReadFixed(const char* key, double* values, std::size_t n,
                             const FieldInfo& info) {
  const YAML::Node node = Lookup(*state_, key);
  if (!node.IsDefined()) return;
  if (!node.IsSequence() || node.size() != n) {
    state_->problems->push_back(Join(state_->path, key) + ": expected a list of " +
                                std::to_string(n) + " numbers, got " + Show(node));
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    double x = 0.0;
    const std::string item_key = std::string(key) + "[" + std::to_string(i) + "]";
    if (!ParseDouble(node[i], &x)) {
      state_->problems->push_back(Join(state_->path, item_key) + ": expected a number, got " +
                                  Show(node[i]));
      continue;
    }
    CheckRange(*state_, item_key.c_str(), x, info);
    values[i] = x;
  }
}

void ConfigReader::ReadEnum(const char* key, int& index, const char* const* names, std::size_t n,
                            const char* /*doc*/) {
  const YAML::Node node = Lookup(*state_, key);
  if (!node.IsDefined()) return;
  if (node.IsScalar()) {
    for (std::size_t i = 0; i < n; ++i) {
      if (node.Scalar() == names[i]) {
        index = static_cast<int>(i);
        return;
      }
    }
  }
  std::string allowed;
  for (std::size_t i = 0; i < n; ++i) allowed += (i ? ", " : "") + std::string(names[i]);
  state_->problems->push_back(Join(state_->path, key) + ": value " + Show(node) +
                              " is not one of {" + allowed + "}");
}

std::string ReadConfigFileText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, {"cannot open file"});
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// ---- ConfigWriter ----

void ConfigWriter::WriteLine(const char* key, const std::string& value, const FieldInfo& info) {
  std::string line(static_cast<std::size_t>(2 * depth_), ' ');
  line += std::string(key) + ": " + value;
  std::string comment;
  if (info.unit && std::string(info.unit) != "-") comment += "[" + std::string(info.unit) + "] ";
  comment += info.doc;
  if (!comment.empty()) {
    if (line.size() < 40) line.resize(40, ' ');
    line += "  # " + comment;
  }
  text_ += line + "\n";
}

void ConfigWriter::BeginSection(const char* key, const char* doc) {
  if (depth_ == 0 && !text_.empty()) text_ += "\n";
  std::string line(static_cast<std::size_t>(2 * depth_), ' ');
  line += std::string(key) + ":";
  if (doc && *doc) line += "  # " + std::string(doc);
  text_ += line + "\n";
  ++depth_;
}

void ConfigWriter::Field(const char* key, const double& value, const FieldInfo& info) {
  WriteLine(key, FormatNumber(value), info);
}
void ConfigWriter::Field(const char* key, const int& value, const FieldInfo& info) {
  WriteLine(key, std::to_string(value), info);
}
void ConfigWriter::Field(const char* key, const bool& value, const FieldInfo& info) {
  WriteLine(key, value ? "true" : "false", info);
}
void ConfigWriter::Field(const char* key, const std::string& value, const FieldInfo& info) {
  YAML::Emitter out;
  out << YAML::DoubleQuoted << value;
  WriteLine(key, out.c_str(), info);
}
void ConfigWriter::Field(const char* key, const std::vector<double>& value, const FieldInfo& info) {
  WriteSequence(key, value.data(), value.size(), info);
}
void ConfigWriter::WriteSequence(const char* key, const double* values, std::size_t n,
                                 const FieldInfo& info) {
  std::string text = "[";
  for (std::size_t i = 0; i < n; ++i) text += (i ? ", " : "") + FormatNumber(values[i]);
  WriteLine(key, text + "]", info);
}
void ConfigWriter::WriteEnum(const char* key, int index, const char* const* names, std::size_t n,
                             const char* doc) {
  std::string allowed;
  for (std::size_t i = 0; i < n; ++i) allowed += (i ? "|" : "") + std::string(names[i]);
  const std::string full_doc = std::string(doc) + " (" + allowed + ")";
  WriteLine(key, names[index], FieldInfo{"-", {}, full_doc.c_str()});
}

std::string ApplyConfigOverrides(const std::string& yaml_text,
                                 const std::vector<std::string>& overrides,
                                 const std::string& source) {
  if (overrides.empty()) return yaml_text;
  // Text that is not a YAML mapping has nothing to apply overrides to: it goes back unchanged
  // for the strict load that follows to report, naming the file as it does without overrides.
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception&) {
    return yaml_text;
  }
  if (!root.IsMap()) return yaml_text;
  std::vector<std::string> problems;
  for (const std::string& o : overrides) {
    const std::size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0) {
      problems.push_back("'" + ShowCut(o) + "' is not of the form key.path=value");
      continue;
    }
    const std::string key = o.substr(0, eq);
    const std::string value = o.substr(eq + 1);
    // Walk the key path through existing mappings only: a typo is an error, never a new key.
    std::vector<std::string> parts;
    std::stringstream ss(key);
    for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
    YAML::Node node = root;
    std::string walked;
    bool found = true;
    for (const std::string& part : parts) {
      if (!node.IsMap() || part.empty() || !node[part]) {
        found = false;
        break;
      }
      walked = Join(walked, part);
      node.reset(node[part]);
    }
    if (!found) {
      problems.push_back(key + ": unknown key (value '" + ShowCut(value) + "')");
      continue;
    }
    if (node.IsMap()) {
      problems.push_back(key + ": is a section, not a value (value '" + ShowCut(value) + "')");
      continue;
    }
    try {
      node = YAML::Load(value);
    } catch (const YAML::Exception& e) {
      problems.push_back(key + ": value '" + ShowCut(value) + "' is not valid YAML: " + e.msg);
    }
  }
  if (!problems.empty()) throw ConfigError(source, problems);
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

}  // namespace weaver
