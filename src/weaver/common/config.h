#pragma once
/// Strict configuration loading and printing driven by one field list per struct.
///
/// A config struct lists its fields once, in a member template:
///
///   struct ImpedanceConfig {
///     double omega0 = 0.89;  ///< Natural frequency [rad/s].
///     template <class V> void VisitFields(V& v) {
///       v.Field("omega0", omega0, {"rad/s", {0.01, 100.0}, "natural frequency of (10)"});
///     }
///   };
///
/// The same list drives `ConfigReader` (strict YAML loading: unknown key, missing key, wrong
/// type and out-of-range value are all reported with their key path and value) and
/// `ConfigWriter` (commented YAML that loads back to the same values). A struct may add
///   void Check(ConfigProblems& problems) const;
/// for constraints between fields.

#include <array>
#include <cstddef>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace weaver {

/// Inclusive range of allowed values of a numeric field.
struct Range {
  /// lowest accepted value
  double min = -std::numeric_limits<double>::infinity();
  /// highest accepted value
  double max = std::numeric_limits<double>::infinity();
};

/// What a field means: unit (SI, "-" if dimensionless), allowed range and a one-line doc.
struct FieldInfo {
  const char* unit = "-";  ///< unit shown in the printed YAML
  Range range = {};        ///< accepted range (inclusive)
  const char* doc = "";    ///< one-line description printed as a comment
};

/// Every problem found in one configuration source, each naming key path and value.
class ConfigError : public std::runtime_error {
 public:
  /// All `problems` (key path and value each) found in `source`.
  ConfigError(std::string source, std::vector<std::string> problems);
  /// File or label of the configuration.
  const std::string& source() const { return source_; }
  /// One message per problem, each naming key and value.
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::string source_;
  std::vector<std::string> problems_;
};

/// Collects problems found by cross-field checks (`Check`), prefixed with the section path.
class ConfigProblems {
 public:
  /// Collects into `sink`, prefixing keys with `path`.
  ConfigProblems(std::vector<std::string>* sink, std::string path)
      : sink_(sink), path_(std::move(path)) {}
  /// Records "path.key: message".
  void Add(const std::string& key, const std::string& message) const;

 private:
  std::vector<std::string>* sink_;
  std::string path_;
};

namespace config_internal {
struct ReaderState;
/// A config struct with cross-field checks (a Check(ConfigProblems&) member).
template <class T>
concept HasCheck = requires(const T& t, ConfigProblems& p) {
  t.Check(p);
};
}  // namespace config_internal

/// Visitor that reads fields from one YAML mapping; see the file comment.
class ConfigReader {
 public:
  /// Parses `text`; a syntax error is recorded as a problem. `source` names the file.
  static ConfigReader Parse(const std::string& text, const std::string& source);
  /// Releases the buffers.
  ~ConfigReader();
  /// Movable (the YAML tree is owned).
  ConfigReader(ConfigReader&&) noexcept;
  ConfigReader& operator=(ConfigReader&&) noexcept;

  /// Reads a number; records a missing key, a wrong type or an out-of-range value.
  void Field(const char* key, double& value, const FieldInfo& info);
  /// Reads an integer (checked like a number).
  void Field(const char* key, int& value, const FieldInfo& info);
  /// Reads true/false.
  void Field(const char* key, bool& value, const FieldInfo& info);
  /// Reads a string.
  void Field(const char* key, std::string& value, const FieldInfo& info);
  /// Reads a list of numbers, each range-checked.
  void Field(const char* key, std::vector<double>& value, const FieldInfo& info);
  /// Reads exactly N numbers, each range-checked.
  template <std::size_t N>
  void Field(const char* key, std::array<double, N>& value, const FieldInfo& info) {
    ReadFixed(key, value.data(), N, info);
  }
  /// Enumeration stored as one of `names` (index = enumerator value).
  template <class E, std::size_t N>
  void Enum(const char* key, E& value, const std::array<const char*, N>& names, const char* doc) {
    int index = static_cast<int>(value);
    ReadEnum(key, index, names.data(), N, doc);
    value = static_cast<E>(index);
  }
  /// Reads a nested section through its own field list.
  template <class S>
  void Section(const char* key, S& section, const char* /*doc*/) {
    ConfigReader child = Child(key);
    if (!child.ok()) return;
    section.VisitFields(child);
    child.FinishSection();
    if constexpr (config_internal::HasCheck<S>) {
      ConfigProblems problems = child.problems();
      section.Check(problems);
    }
  }
  /// Reads the root struct, reporting unknown top-level keys.
  template <class S>
  void Root(S& root) {
    if (!ok()) return;
    root.VisitFields(*this);
    FinishSection();
    if constexpr (config_internal::HasCheck<S>) {
      ConfigProblems problems = this->problems();
      root.Check(problems);
    }
  }
  /// Throws ConfigError if any problem was found.
  void ThrowIfProblems() const;

 private:
  explicit ConfigReader(std::unique_ptr<config_internal::ReaderState> state);
  bool ok() const;
  ConfigReader Child(const char* key);
  ConfigProblems problems();
  void FinishSection();
  void ReadFixed(const char* key, double* values, std::size_t n, const FieldInfo& info);
  void ReadEnum(const char* key, int& index, const char* const* names, std::size_t n,
                const char* doc);

  std::unique_ptr<config_internal::ReaderState> state_;
};

/// Visitor that prints fields as commented YAML (loads back with ConfigReader).
class ConfigWriter {
 public:
  /// Prints a number with its unit, range and doc.
  void Field(const char* key, const double& value, const FieldInfo& info);
  /// Prints an integer.
  void Field(const char* key, const int& value, const FieldInfo& info);
  /// Prints true/false.
  void Field(const char* key, const bool& value, const FieldInfo& info);
  /// Prints a quoted string.
  void Field(const char* key, const std::string& value, const FieldInfo& info);
  /// Prints a flow list of numbers.
  void Field(const char* key, const std::vector<double>& value, const FieldInfo& info);
  /// Prints a fixed-size list of numbers.
  template <std::size_t N>
  void Field(const char* key, const std::array<double, N>& value, const FieldInfo& info) {
    WriteSequence(key, value.data(), N, info);
  }
  /// Prints an enumerator by name, with the accepted names.
  template <class E, std::size_t N>
  void Enum(const char* key, const E& value, const std::array<const char*, N>& names,
            const char* doc) {
    WriteEnum(key, static_cast<int>(value), names.data(), N, doc);
  }
  /// Prints a nested section under its doc comment.
  template <class S>
  void Section(const char* key, const S& section, const char* doc) {
    BeginSection(key, doc);
    const_cast<S&>(section).VisitFields(*this);
    --depth_;
  }
  /// The YAML printed so far.
  const std::string& text() const { return text_; }

 private:
  void BeginSection(const char* key, const char* doc);
  void WriteSequence(const char* key, const double* values, std::size_t n, const FieldInfo& info);
  void WriteEnum(const char* key, int index, const char* const* names, std::size_t n,
                 const char* doc);
  void WriteLine(const char* key, const std::string& value, const FieldInfo& info);

  std::string text_;
  int depth_ = 0;
};

/// Parses YAML text into a config struct; throws ConfigError listing every problem.
template <class T>
T LoadConfigText(const std::string& text, const std::string& source) {
  T config{};
  ConfigReader reader = ConfigReader::Parse(text, source);
  reader.Root(config);
  reader.ThrowIfProblems();
  return config;
}

/// Reads a YAML file into a config struct; an unreadable file is a ConfigError too.
std::string ReadConfigFileText(const std::string& path);
/// Defaults, or the complete strict file at `path` (ConfigError listing every problem).
template <class T>
T LoadConfigFile(const std::string& path) {
  return LoadConfigText<T>(ReadConfigFileText(path), path);
}

/// Applies command-line overrides ("key.path=value", e.g. "adaptation.c_virt_const=2000") to
/// the YAML text of a complete config and returns the new text. The key path must name an
/// existing value (not a section); the value is read as YAML (a number, a word, or a flow list
/// "[1, 2]"). Throws ConfigError with source `source` listing every unknown key or malformed
/// override; the value itself is checked when the text is loaded (LoadConfigText). Text that is
/// not a YAML mapping comes back unchanged, for that load to report.
std::string ApplyConfigOverrides(const std::string& yaml_text,
                                 const std::vector<std::string>& overrides,
                                 const std::string& source);

/// Prints a config struct as commented YAML.
template <class T>
std::string ConfigToYaml(const T& config, const std::string& header = "") {
  ConfigWriter writer;
  const_cast<T&>(config).VisitFields(writer);
  return header + writer.text();
}

}  // namespace weaver
