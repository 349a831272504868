#include "weaver/common/config.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "weaver/common/yaml_text.h"

namespace weaver {
namespace {

enum class Color { kRed, kGreen };
constexpr std::array<const char*, 2> kColorNames = {"red", "green"};

struct Inner {
  double gain = 0.5;
  std::array<double, 3> offset = {0.1, 0.2, 0.3};
  template <class V>
  void VisitFields(V& v) {
    v.Field("gain", gain, {"-", {0.0, 1.0}, "a gain"});
    v.Field("offset", offset, {"m", {-1.0, 1.0}, "an offset"});
  }
};

struct Outer {
  int count = 3;
  bool enabled = true;
  std::string name = "weaver";
  Color color = Color::kGreen;
  double min_value = 1.0;
  double max_value = 2.0;
  Inner inner;
  template <class V>
  void VisitFields(V& v) {
    v.Field("count", count, {"-", {1, 10}, "a count"});
    v.Field("enabled", enabled, {"-", {}, "a switch"});
    v.Field("name", name, {"-", {}, "a name"});
    v.Enum("color", color, kColorNames, "a colour");
    v.Field("min_value", min_value, {"m", {}, "lower"});
    v.Field("max_value", max_value, {"m", {}, "upper"});
    v.Section("inner", inner, "nested");
  }
  void Check(ConfigProblems& problems) const {
    if (min_value >= max_value) problems.Add("min_value", "must be below max_value");
  }
};

constexpr const char* kGood = R"(
count: 4
enabled: false
name: hexapod
color: red
min_value: 0.5
max_value: 3
inner:
  gain: 0.25
  offset: [0.0, -0.5, 1.0]
)";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

/// Loads text expected to be bad and returns the error message.
std::string ErrorOf(const std::string& text) {
  try {
    LoadConfigText<Outer>(text, "test.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return "";
}

TEST(ConfigTest, LoadsEveryFieldType) {
  const Outer c = LoadConfigText<Outer>(kGood, "test.yaml");
  EXPECT_EQ(c.count, 4);
  EXPECT_FALSE(c.enabled);
  EXPECT_EQ(c.name, "hexapod");
  EXPECT_EQ(c.color, Color::kRed);
  EXPECT_DOUBLE_EQ(c.max_value, 3.0);
  EXPECT_DOUBLE_EQ(c.inner.gain, 0.25);
  EXPECT_DOUBLE_EQ(c.inner.offset[1], -0.5);
}

TEST(ConfigTest, WriterOutputLoadsBackToSameValues) {
  Outer c = LoadConfigText<Outer>(kGood, "test.yaml");
  const std::string text = ConfigToYaml(c);
  const Outer back = LoadConfigText<Outer>(text, "printed.yaml");
  EXPECT_EQ(ConfigToYaml(back), text);
  EXPECT_NE(text.find("[m] an offset"), std::string::npos) << text;
}

// A printed config loads back to the same doubles, bit for bit: values derived from datasheet
// units (300 deg/s in rad/s, 0.03 deg/s/sqrt(Hz)) do not lose their last digits, so `--set`
// and `weaver config > file` give the run that the built-in defaults give.
TEST(ConfigTest, PrintedDoublesLoadBackBitForBit) {
  Outer c;
  c.min_value = 300.0 * std::acos(-1.0) / 180.0;
  c.max_value = 1e300;
  c.inner.gain = 0.1 + 0.2;
  c.inner.offset = {-1.0 / 3.0, 6.796567368900275e-05, 5e-324};
  const Outer back = LoadConfigText<Outer>(ConfigToYaml(c), "printed.yaml");
  EXPECT_EQ(back.min_value, c.min_value);
  EXPECT_EQ(back.max_value, c.max_value);
  EXPECT_EQ(back.inner.gain, c.inner.gain);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(back.inner.offset[i], c.inner.offset[i]) << i;
  // The shortest such text: a short value prints as written.
  c.inner.gain = 0.25;
  EXPECT_NE(ConfigToYaml(c).find("gain: 0.25 "), std::string::npos) << ConfigToYaml(c);
}

TEST(ConfigTest, UnknownKeyIsNamedWithItsValue) {
  const std::string e = ErrorOf(Replace(kGood, "  gain: 0.25", "  gain: 0.25\n  gian: 7"));
  EXPECT_NE(e.find("test.yaml: inner.gian: unknown key (value '7')"), std::string::npos) << e;
}

TEST(ConfigTest, MissingKeyAndSectionAreNamed) {
  EXPECT_NE(ErrorOf(Replace(kGood, "count: 4\n", "")).find("count: missing key"),
            std::string::npos);
  const std::string e = ErrorOf(Replace(kGood, "inner:", "other:"));
  EXPECT_NE(e.find("inner: missing section"), std::string::npos) << e;
  EXPECT_NE(e.find("other: unknown key"), std::string::npos) << e;
}

TEST(ConfigTest, WrongTypesAreNamedWithValue) {
  EXPECT_NE(ErrorOf(Replace(kGood, "count: 4", "count: four"))
                .find("count: expected an integer, got 'four'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "count: 4", "count: 4.5")).find("count: expected an integer"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "enabled: false", "enabled: maybe"))
                .find("enabled: expected true or false, got 'maybe'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "gain: 0.25", "gain: [1]"))
                .find("inner.gain: expected a number [-], got [1]"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "[0.0, -0.5, 1.0]", "[0.0, 1.0]"))
                .find("inner.offset: expected a list of 3 numbers"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "[0.0, -0.5, 1.0]", "[0.0, x, 1.0]"))
                .find("inner.offset[1]: expected a number, got 'x'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kGood, "inner:\n  gain: 0.25\n  offset: [0.0, -0.5, 1.0]", "inner: 3"))
                .find("inner: expected a mapping, got '3'"),
            std::string::npos);
}

TEST(ConfigTest, OutOfRangeValueQuotesValueAndRange) {
  const std::string e = ErrorOf(Replace(kGood, "gain: 0.25", "gain: 1.5"));
  EXPECT_NE(e.find("inner.gain: value 1.5 is out of range [0.0, 1.0]"), std::string::npos) << e;
  EXPECT_NE(
      ErrorOf(Replace(kGood, "count: 4", "count: 0")).find("count: value 0.0 is out of range"),
      std::string::npos);
  EXPECT_NE(
      ErrorOf(Replace(kGood, "gain: 0.25", "gain: .nan")).find("inner.gain: expected a number"),
      std::string::npos);
}

TEST(ConfigTest, BadEnumListsAllowedValues) {
  const std::string e = ErrorOf(Replace(kGood, "color: red", "color: blue"));
  EXPECT_NE(e.find("color: value 'blue' is not one of {red, green}"), std::string::npos) << e;
}

TEST(ConfigTest, CrossFieldCheckRuns) {
  const std::string e = ErrorOf(Replace(kGood, "min_value: 0.5", "min_value: 5"));
  EXPECT_NE(e.find("min_value: must be below max_value"), std::string::npos) << e;
}

TEST(ConfigTest, EveryProblemIsListedAtOnce) {
  std::string text = Replace(kGood, "count: 4", "count: 99");
  text = Replace(text, "gain: 0.25", "gain: -1");
  text = Replace(text, "name: hexapod", "name: hexapod\nbogus: 1");
  try {
    LoadConfigText<Outer>(text, "test.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.problems().size(), 3u) << e.what();
    EXPECT_EQ(e.source(), "test.yaml");
  }
}

TEST(ConfigTest, SyntaxErrorAndNonMappingAreReported) {
  EXPECT_NE(ErrorOf("count: [1, 2").find("YAML syntax error at line"), std::string::npos);
  EXPECT_NE(ErrorOf("- 1\n- 2\n").find("top level must be a mapping"), std::string::npos);
}

// Issue 14 item 6: a quoted bad value is cut to a readable length, control characters and
// non-UTF-8 bytes are escaped, and binary or non-UTF-8 files are named as such.
TEST(ConfigTest, ErrorMessagesStayReadable) {
  const std::string huge = ErrorOf(std::string(5000, 'x'));
  EXPECT_NE(huge.find("... (5000 bytes)"), std::string::npos) << huge;
  EXPECT_LT(huge.size(), 300u) << huge;
  EXPECT_NE(ErrorOf(Replace(kGood, "count: 4",
                            "count: \"\x01"
                            "ab\""))
                .find("'\\x01ab'"),
            std::string::npos);
  const std::string binary = ErrorOf(std::string("count: 4\0\x7f", 11));
  EXPECT_NE(binary.find("binary data (a NUL byte at byte 8)"), std::string::npos) << binary;
  const std::string latin1 = ErrorOf("name: caf\xe9\n");
  EXPECT_NE(latin1.find("not UTF-8 text (byte 0xE9 at byte 9)"), std::string::npos) << latin1;
  EXPECT_EQ(NotTextReason("gain: 0.25 # \xc3\xa9t\xc3\xa9\n"), "");  // UTF-8 is text
}

// Found by the config fuzzer (issue 14 item 5, tests/fuzz/regressions/config): a key that is
// not a scalar threw yaml-cpp's bad conversion instead of a ConfigError.
TEST(ConfigTest, KeyThatIsNotAScalarIsAnUnknownKey) {
  const std::string msg = ErrorOf(Replace(kGood, "inner:\n", "inner:\n  ? {x: 1}\n  : 2\n"));
  EXPECT_NE(msg.find("inner.{x: 1}: unknown key (value '2')"), std::string::npos) << msg;
  EXPECT_NE(ErrorOf(std::string(kGood) + "{}: [1]\n").find("{}: unknown key (value [1])"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kGood) + ": 3\n").find("null: unknown key (value '3')"),
            std::string::npos);
}

TEST(ConfigTest, MissingFileIsAConfigError) {
  try {
    LoadConfigFile<Outer>("/nonexistent/weaver.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/weaver.yaml: cannot open file"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace weaver

namespace weaver {
namespace {

TEST(ConfigOverrideTest, ReplacesExistingValuesOnly) {
  const std::string text = "a:\n  x: 1.0\n  y: [1, 2]\nb:\n  name: fast\n";
  const std::string out =
      ApplyConfigOverrides(text, {"a.x=2.5", "a.y=[3, 4]", "b.name=slow"}, "--set");
  EXPECT_NE(out.find("x: 2.5"), std::string::npos);
  EXPECT_NE(out.find("name: slow"), std::string::npos);
  EXPECT_NE(out.find("3"), std::string::npos);
  EXPECT_EQ(ApplyConfigOverrides(text, {}, "--set"), text);
}

// Found by the config fuzzer: overrides on a file that is not YAML threw yaml-cpp's parser
// exception (`weaver run --config bad.yaml --set ...` exited 1 with "yaml-cpp: error");
// now the text comes back unchanged and its load reports it with the file's name.
TEST(ConfigOverrideTest, TextThatIsNotAMappingIsLeftToTheLoad) {
  for (const std::string text : {"count: [1,\n", "- 1\n", "just words"}) {
    EXPECT_EQ(ApplyConfigOverrides(text, {"count=2"}, "--set"), text);
  }
  EXPECT_NE(ErrorOf(ApplyConfigOverrides("count: [1,\n", {"count=2"}, "--set"))
                .find("test.yaml: YAML syntax error at line"),
            std::string::npos);
}

TEST(ConfigOverrideTest, UnknownKeysSectionsAndSyntaxAreErrorsNamingThem) {
  const std::string text = "a:\n  x: 1.0\n";
  try {
    ApplyConfigOverrides(text, {"a.z=1", "a=3", "nokey", "a.x=[1,"}, "--set");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("--set"), std::string::npos);
    EXPECT_NE(m.find("a.z: unknown key (value '1')"), std::string::npos) << m;
    EXPECT_NE(m.find("a: is a section"), std::string::npos) << m;
    EXPECT_NE(m.find("'nokey' is not of the form key.path=value"), std::string::npos) << m;
    EXPECT_NE(m.find("a.x: value '[1,' is not valid YAML"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace weaver
