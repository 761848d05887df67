#include "cooptraj/config/config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cooptraj/common/error.hpp"

namespace {

namespace config = cooptraj::config;
using cooptraj::ConfigError;
using cooptraj::DurationNs;

// ---------------------------------------------------------------- fixtures --

struct DdsConfig {
  std::string vendor = "fastdds";
  int domain_id = 0;
  std::string profile_file;  // empty = built-in QoS
};
void bind(config::Node& n, DdsConfig& c) {
  n.optional("vendor", c.vendor, {"fastdds", "cyclonedds"});
  n.optional("domain_id", c.domain_id, config::Range{0, 232});
  n.optional("profile_file", c.profile_file);
}

enum class Mode { kLive, kReplay };

struct LidarConfig {
  std::string name;                     // required
  std::array<double, 3> translation{};  // T_base_lidar [m]
  std::uint16_t port = 2368;
};
void bind(config::Node& n, LidarConfig& c) {
  n.required("name", c.name);
  n.optional("translation", c.translation);
  n.optional("port", c.port, config::Range{1024, 65535});
}

struct AppConfig {
  std::string agent_id;  // required
  Mode mode = Mode::kLive;
  bool verbose = false;
  double rate_hz = 10.0;  // (0, 100] [Hz]
  DdsConfig dds;
  std::vector<LidarConfig> lidars;
  std::vector<int> ports;
  std::optional<double> max_range_m;
  DurationNs timeout_ns = 100 * cooptraj::kNsPerMs;
  std::chrono::milliseconds period{50};
  std::map<std::string, double> gains;
  std::int8_t offset = 0;
};
void bind(config::Node& n, AppConfig& c) {
  n.required("agent_id", c.agent_id);
  n.optional("mode", c.mode, {{"live", Mode::kLive}, {"replay", Mode::kReplay}});
  n.optional("verbose", c.verbose);
  n.optional("rate_hz", c.rate_hz, config::Range{0.0, 100.0, true});
  n.optional("dds", c.dds);
  n.optional("lidars", c.lidars);
  n.optional("ports", c.ports, config::Range{1, 65535});
  n.optional("max_range_m", c.max_range_m);
  n.optional_duration("timeout", c.timeout_ns);
  n.optional("period", c.period);
  n.optional("gains", c.gains);
  n.optional("offset", c.offset);
}

struct WindowConfig {
  double min = 0.0;  // [m]
  double max = 1.0;  // [m]
};
void bind(config::Node& n, WindowConfig& c) {
  n.optional("min", c.min);
  n.optional("max", c.max);
  if (c.max < c.min) n.fail("max", "must not be below min");
}

/// The message of the ConfigError `f` throws ("" and a test failure if none).
template <typename F>
std::string config_error(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError";
  return {};
}

::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

std::string app_error(const std::string& yaml) {
  return config_error([&] { (void)config::load_string<AppConfig>(yaml, "app.yaml"); });
}

std::string app_error_audit(const std::string& yaml) {
  return config_error(
      [&] { (void)config::audit_yaml<AppConfig>(config::parse_string(yaml, "app.yaml"), "app.yaml"); });
}

/// A file in the temp directory, removed at the end of the test.
class TempFile {
 public:
  TempFile(const std::string& name, const std::string& text)
      : path_(std::filesystem::temp_directory_path() /
              ("cooptraj_test_config_" + std::to_string(::getpid()) + "_" + name)) {
    std::ofstream(path_) << text;
  }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// ------------------------------------------------------------------ values --

TEST(Config, EmptyDocumentKeepsDefaults) {
  const auto dds = config::load_string<DdsConfig>("", "empty.yaml");
  EXPECT_EQ(dds.vendor, "fastdds");
  EXPECT_EQ(dds.domain_id, 0);
  EXPECT_EQ(dds.profile_file, "");
}

TEST(Config, ReadsEverySupportedType) {
  const auto c = config::load_string<AppConfig>(R"(
agent_id: cav1
mode: replay
verbose: true
rate_hz: 20
dds:
  vendor: cyclonedds
  domain_id: 0x10
  profile_file: qos.xml
lidars:
  - name: front
    translation: [1.5, 0, 2.0]
    port: 2370
  - name: rear
ports: [2368, 2369]
max_range_m: 120.5
timeout: 1.5s
period: 2s
gains: {kp: 1.0, kd: 0.25}
offset: -128
)",
                                                "app.yaml");
  EXPECT_EQ(c.agent_id, "cav1");
  EXPECT_EQ(c.mode, Mode::kReplay);
  EXPECT_TRUE(c.verbose);
  EXPECT_DOUBLE_EQ(c.rate_hz, 20.0);
  EXPECT_EQ(c.dds.vendor, "cyclonedds");
  EXPECT_EQ(c.dds.domain_id, 16);
  EXPECT_EQ(c.dds.profile_file, "qos.xml");
  ASSERT_EQ(c.lidars.size(), 2U);
  EXPECT_EQ(c.lidars[0].name, "front");
  EXPECT_DOUBLE_EQ(c.lidars[0].translation[0], 1.5);
  EXPECT_DOUBLE_EQ(c.lidars[0].translation[2], 2.0);
  EXPECT_EQ(c.lidars[0].port, 2370);
  EXPECT_EQ(c.lidars[1].name, "rear");
  EXPECT_EQ(c.lidars[1].port, 2368);  // default of each element
  EXPECT_EQ(c.ports, (std::vector<int>{2368, 2369}));
  ASSERT_TRUE(c.max_range_m.has_value());
  EXPECT_DOUBLE_EQ(*c.max_range_m, 120.5);
  EXPECT_EQ(c.timeout_ns, 1'500'000'000);
  EXPECT_EQ(c.period, std::chrono::seconds(2));
  EXPECT_EQ(c.gains, (std::map<std::string, double>{{"kd", 0.25}, {"kp", 1.0}}));
  EXPECT_EQ(c.offset, -128);
}

TEST(Config, AbsentOptionalKeysKeepDefaults) {
  const auto c = config::load_string<AppConfig>("agent_id: rsu1\n", "app.yaml");
  EXPECT_EQ(c.mode, Mode::kLive);
  EXPECT_EQ(c.dds.vendor, "fastdds");
  EXPECT_TRUE(c.lidars.empty());
  EXPECT_FALSE(c.max_range_m.has_value());
  EXPECT_EQ(c.timeout_ns, 100 * cooptraj::kNsPerMs);
  EXPECT_EQ(c.period, std::chrono::milliseconds(50));
}

TEST(Config, NullValueReadsAsEmptyContainerAndUnsetOptional) {
  const auto c = config::load_string<AppConfig>("agent_id: a\ndds:\nports:\nmax_range_m: ~\n", "app.yaml");
  EXPECT_EQ(c.dds.vendor, "fastdds");
  EXPECT_TRUE(c.ports.empty());
  EXPECT_FALSE(c.max_range_m.has_value());
}

enum class Color { kRed, kGreen };
constexpr std::array<config::EnumName<Color>, 2> kColorNames = {{{"red", Color::kRed}, {"green", Color::kGreen}}};
constexpr std::array<std::string_view, 2> kShapes = {"box", "cylinder"};

struct ListsConfig {
  std::vector<Color> colors;
  std::vector<std::string> shapes;
  std::vector<double> weights;
  std::optional<Color> accent;
  double gain = 1.0;
  bool has_extra = false;
};
void bind(config::Node& n, ListsConfig& c) {
  n.optional("colors", c.colors, kColorNames);
  n.optional("shapes", c.shapes, kShapes);
  n.optional("weights", c.weights, config::at_least(0.0));
  n.optional("accent", c.accent, kColorNames);
  n.required("gain", c.gain, config::greater_than(0.0));
  c.has_extra = n.has("extra");
}

TEST(Config, ConstraintsApplyToContainerElements) {
  const auto c = config::load_string<ListsConfig>(
      "colors: [red, green]\nshapes: [box]\nweights: [0, 2.5]\naccent: green\ngain: 2\nextra: 1\n", "l.yaml");
  EXPECT_EQ(c.colors, (std::vector<Color>{Color::kRed, Color::kGreen}));
  EXPECT_EQ(c.shapes, (std::vector<std::string>{"box"}));
  EXPECT_EQ(c.weights, (std::vector<double>{0.0, 2.5}));
  EXPECT_EQ(c.accent, Color::kGreen);
  EXPECT_TRUE(c.has_extra);  // has() marks the key as known

  const auto error = [](const std::string& yaml) {
    return config_error([&] { (void)config::load_string<ListsConfig>("gain: 1\n" + yaml, "l.yaml"); });
  };
  EXPECT_TRUE(contains(error("colors: [red, blue]\n"), "l.yaml:2:15: colors[1]: 'blue' is not one of: red, green"));
  EXPECT_TRUE(contains(error("shapes: [sphere]\n"), "shapes[0]: 'sphere' is not one of: box, cylinder"));
  EXPECT_TRUE(contains(error("weights: [1, -1]\n"), "weights[1]: -1 is out of range [0, inf)"));
  EXPECT_TRUE(contains(config_error([] { (void)config::load_string<ListsConfig>("gain: 0\n", "l.yaml"); }),
                       "gain: 0 is out of range (0, inf)"));
}

// ------------------------------------------------------------ unknown keys --

TEST(Config, UnknownKeyNamesFileLineAndKey) {
  const TempFile file("unknown.yaml", "agent_id: cav1\ndds:\n  vendor: fastdds\n  vendr: x\n");
  const std::string message = config_error([&] { (void)config::load_file<AppConfig>(file.path()); });
  EXPECT_TRUE(contains(message, file.path().string() + ":4:3: unknown key 'dds.vendr'"));
  EXPECT_TRUE(contains(message, "did you mean 'vendor'?"));
  EXPECT_TRUE(contains(message, "valid keys here: vendor, domain_id, profile_file"));
}

TEST(Config, UnknownTopLevelKeyIsReported) {
  const std::string message = app_error("agent_id: a\nverbos: true\n");
  EXPECT_TRUE(contains(message, "app.yaml:2:1: unknown key 'verbos' (did you mean 'verbose'?)"));
}

TEST(Config, UnknownKeyInSequenceElementNamesIndex) {
  const std::string message = app_error("agent_id: a\nlidars:\n  - name: f\n  - name: r\n    prot: 1\n");
  EXPECT_TRUE(contains(message, "app.yaml:5:5: unknown key 'lidars[1].prot'"));
}

TEST(Config, DuplicateKeyIsAnError) {
  const std::string message = app_error("agent_id: a\ndds:\n  domain_id: 1\n  domain_id: 2\n");
  EXPECT_TRUE(contains(message, "app.yaml:4:3: duplicate key 'dds.domain_id' (first at line 3)"));
}

// ----------------------------------------------------------- mistyped keys --

TEST(Config, StringForIntIsMistyped) {
  const std::string message = app_error("agent_id: a\ndds:\n  domain_id: seven\n");
  EXPECT_TRUE(contains(message, "app.yaml:3:14: dds.domain_id: expected an integer, got 'seven'"));
}

TEST(Config, FractionForIntIsMistyped) {
  EXPECT_TRUE(contains(app_error("agent_id: a\ndds: {domain_id: 3.5}\n"),
                       "app.yaml:2:18: dds.domain_id: expected an integer, got '3.5'"));
  EXPECT_TRUE(contains(app_error("agent_id: a\ndds: {domain_id: 1e2}\n"), "expected an integer"));
}

TEST(Config, QuotedNumberIsAString) {
  EXPECT_TRUE(contains(app_error("agent_id: a\ndds: {domain_id: \"3\"}\n"),
                       "dds.domain_id: expected an integer, got the quoted string \"3\""));
  EXPECT_TRUE(contains(app_error("agent_id: a\nverbose: 'true'\n"), "expected true or false"));
}

TEST(Config, OutOfRangeIntNamesRange) {
  EXPECT_TRUE(contains(app_error("agent_id: a\ndds:\n  domain_id: 233\n"),
                       "app.yaml:3:14: dds.domain_id: 233 is out of range [0, 232]"));
  EXPECT_TRUE(contains(app_error("agent_id: a\ndds:\n  domain_id: -1\n"), "-1 is out of range [0, 232]"));
}

TEST(Config, IntegerThatDoesNotFitTheFieldIsRejected) {
  // No silent narrowing: the type's own range is checked before the binding's.
  EXPECT_TRUE(contains(app_error("agent_id: a\nlidars: [{name: f, port: 70000}]\n"),
                       "lidars[0].port: 70000 is out of range [0, 65535]"));
  EXPECT_TRUE(contains(app_error("agent_id: a\nlidars: [{name: f, port: 80}]\n"),
                       "lidars[0].port: 80 is out of range [1024, 65535]"));
  EXPECT_TRUE(contains(app_error("agent_id: a\noffset: 128\n"), "128 is out of range [-128, 127]"));
  EXPECT_TRUE(contains(app_error("agent_id: a\noffset: 99999999999999999999\n"), "out of range"));
}

TEST(Config, BadChoiceListsValidChoices) {
  EXPECT_TRUE(
      contains(app_error("agent_id: a\ndds: {vendor: rti}\n"), "dds.vendor: 'rti' is not one of: fastdds, cyclonedds"));
  EXPECT_TRUE(contains(app_error("agent_id: a\nmode: lve\n"),
                       "mode: 'lve' is not one of: live, replay (did you mean 'live'?)"));
}

TEST(Config, DoubleMustBeFiniteAndInRange) {
  EXPECT_TRUE(contains(app_error("agent_id: a\nrate_hz: .inf\n"), "rate_hz: expected a finite number, got '.inf'"));
  EXPECT_TRUE(contains(app_error("agent_id: a\nrate_hz: nan\n"), "expected a finite number"));
  EXPECT_TRUE(contains(app_error("agent_id: a\nrate_hz: fast\n"), "rate_hz: expected a number, got 'fast'"));
  EXPECT_TRUE(contains(app_error("agent_id: a\nrate_hz: 0\n"), "rate_hz: 0 is out of range (0, 100]"));
  EXPECT_TRUE(contains(app_error("agent_id: a\nrate_hz: 100.5\n"), "100.5 is out of range (0, 100]"));
}

TEST(Config, BoolAcceptsOnlyTrueAndFalse) {
  EXPECT_TRUE(contains(app_error("agent_id: a\nverbose: yes\n"), "verbose: expected true or false, got 'yes'"));
}

TEST(Config, WrongShapeIsMistyped) {
  EXPECT_TRUE(contains(app_error("agent_id: a\ndds: 5\n"), "app.yaml:2:6: dds: expected a mapping, got '5'"));
  EXPECT_TRUE(contains(app_error("agent_id: a\nports: 5\n"), "ports: expected a sequence, got '5'"));
  EXPECT_TRUE(contains(app_error("agent_id: [a]\n"), "agent_id: expected a string, got a sequence"));
  EXPECT_TRUE(contains(app_error("- a\n- b\n"), "app.yaml:1:1: top level: expected a mapping, got a sequence"));
}

TEST(Config, ScalarWithoutValueIsAnError) {
  // The key's line is named, not the line after it where YAML puts the missing value.
  EXPECT_TRUE(
      contains(app_error("agent_id:\nverbose: true\n"), "app.yaml:1:1: agent_id: expected a string, got no value"));
}

TEST(Config, SequenceElementErrorNamesIndex) {
  EXPECT_TRUE(
      contains(app_error("agent_id: a\nports: [1, x, 3]\n"), "app.yaml:2:12: ports[1]: expected an integer, got 'x'"));
  EXPECT_TRUE(contains(app_error("agent_id: a\nports: [1, 0]\n"), "ports[1]: 0 is out of range [1, 65535]"));
}

TEST(Config, FixedSizeArrayNeedsExactLength) {
  EXPECT_TRUE(contains(app_error("agent_id: a\nlidars: [{name: f, translation: [1, 2]}]\n"),
                       "lidars[0].translation: expected a sequence of 3 elements, got 2"));
}

TEST(Config, DurationsNeedAUnitAndAreExact) {
  const auto timeout = [](const std::string& text) {
    return config::load_string<AppConfig>("agent_id: a\ntimeout: " + text + "\n", "app.yaml").timeout_ns;
  };
  EXPECT_EQ(timeout("250ms"), 250'000'000);
  EXPECT_EQ(timeout("0.1s"), 100'000'000);
  EXPECT_EQ(timeout("20 us"), 20'000);
  EXPECT_EQ(timeout("2min"), 120 * cooptraj::kNsPerSecond);
  EXPECT_EQ(timeout("-5ns"), -5);
  EXPECT_EQ(timeout("0"), 0);
  EXPECT_TRUE(contains(app_error("agent_id: a\ntimeout: 100\n"), "timeout: duration '100' needs a unit"));
  EXPECT_TRUE(contains(app_error("agent_id: a\ntimeout: 5 parsecs\n"), "expected a duration with a unit"));
  EXPECT_TRUE(contains(app_error("agent_id: a\ntimeout: 1.5ns\n"), "not a whole number of ns"));
  EXPECT_TRUE(contains(app_error("agent_id: a\nperiod: 1500us\n"), "period: duration '1500us' is not a whole number"));
}

// ------------------------------------------------------------ missing keys --

TEST(Config, MissingRequiredKeyIsNamed) {
  EXPECT_TRUE(contains(app_error("verbose: true\n"), "app.yaml:1:1: missing required key 'agent_id'"));
}

TEST(Config, MissingRequiredKeyInNestedStructNamesFullPath) {
  EXPECT_TRUE(contains(app_error("agent_id: a\nlidars:\n  - port: 3000\n"),
                       "app.yaml:3:5: missing required key 'lidars[0].name'"));
}

TEST(Config, MissingRequiredKeyInEmptyDocumentNamesFile) {
  EXPECT_EQ(app_error(""), "app.yaml: missing required key 'agent_id'");
}

TEST(Config, BindingCanFailOnCrossFieldChecks) {
  const std::string message =
      config_error([] { (void)config::load_string<WindowConfig>("min: 2.0\nmax: 1.0\n", "window.yaml"); });
  EXPECT_EQ(message, "window.yaml:2:6: max: must not be below min");
}

// ------------------------------------------------------------------- files --

TEST(Config, MissingFileNamesFile) {
  const std::string message =
      config_error([] { (void)config::load_file<AppConfig>("/nonexistent/cooptraj/edge.yaml"); });
  EXPECT_EQ(message, "config file '/nonexistent/cooptraj/edge.yaml' does not exist");
}

TEST(Config, DirectoryIsNotAConfigFile) {
  const auto dir = std::filesystem::temp_directory_path();
  EXPECT_TRUE(contains(config_error([&] { (void)config::load_file<AppConfig>(dir); }), "is a directory"));
}

TEST(Config, SyntaxErrorNamesFileAndLine) {
  const TempFile file("syntax.yaml", "agent_id: a\nports: [1, 2\nverbose: true\n");
  const std::string message = config_error([&] { (void)config::load_file<AppConfig>(file.path()); });
  EXPECT_TRUE(contains(message, file.path().string() + ":3:"));
  EXPECT_TRUE(contains(message, "YAML syntax error"));
}

TEST(Config, SyntaxErrorInStringNamesSourceAndLine) {
  EXPECT_TRUE(contains(app_error("agent_id: a\n  bad: indentation\n"), "app.yaml:2:6: YAML syntax error: "));
}

TEST(Config, StrayCommaIsASyntaxErrorNotEndlessDocuments) {
  // Found by fuzz_config: yaml-cpp 0.7's LoadAll read empty documents at a stray ',' until memory ran out.
  EXPECT_TRUE(contains(app_error(", y: 0}\nagent_id: a\n"), "app.yaml:1:1: YAML syntax error: the parser cannot go on at ','"))
      << app_error(", y: 0}\nagent_id: a\n");
  EXPECT_TRUE(contains(app_error("agent_id: a\n---\n,\n"), "YAML syntax error"));
}

TEST(Config, SeveralDocumentsAreAnError) {
  EXPECT_TRUE(contains(app_error("agent_id: a\n---\nagent_id: b\n"), "expected one YAML document, found 2"));
}

TEST(Config, RootKeySelectsOneSection) {
  const TempFile file("sections.yaml",
                      "edge_agent:\n  agent_id: cav1\n  dds: {domain_id: 5}\nfusion_server:\n  anything: 1\n");
  const auto c = config::load_file<AppConfig>(file.path(), "edge_agent");
  EXPECT_EQ(c.agent_id, "cav1");
  EXPECT_EQ(c.dds.domain_id, 5);
  const auto dds = config::load_file<DdsConfig>(file.path(), "edge_agent.dds");
  EXPECT_EQ(dds.domain_id, 5);
}

TEST(Config, RootKeyErrorsNameFullPath) {
  const std::string yaml = "edge_agent:\n  agent_id: cav1\n  dds: {domian_id: 5}\n";
  EXPECT_TRUE(contains(config_error([&] { (void)config::load_string<AppConfig>(yaml, "s.yaml", "edge_agent"); }),
                       "s.yaml:3:9: unknown key 'edge_agent.dds.domian_id'"));
  EXPECT_TRUE(contains(config_error([&] { (void)config::load_string<AppConfig>(yaml, "s.yaml", "fusion"); }),
                       "s.yaml:1:1: missing section 'fusion'"));
  EXPECT_EQ(config_error([] { (void)config::load_string<DdsConfig>("", "e.yaml", "edge.dds"); }),
            "e.yaml: missing section 'edge'");
}

// --------------------------------------------------------------- overrides --

TEST(Config, OverridesReplaceAndCreateValues) {
  const TempFile file("overrides.yaml", "agent_id: cav1\nlidars:\n  - name: front\n");
  const auto c = config::load_file<AppConfig>(file.path(), {},
                                              {"dds.domain_id=7", "dds.vendor=cyclonedds", "lidars[0].port=3000",
                                               "ports=[1, 2]", "agent_id=\"42\"", "verbose=true", "timeout=2s"});
  EXPECT_EQ(c.dds.domain_id, 7);
  EXPECT_EQ(c.dds.vendor, "cyclonedds");
  ASSERT_EQ(c.lidars.size(), 1U);
  EXPECT_EQ(c.lidars[0].name, "front");
  EXPECT_EQ(c.lidars[0].port, 3000);
  EXPECT_EQ(c.ports, (std::vector<int>{1, 2}));
  EXPECT_EQ(c.agent_id, "42");
  EXPECT_TRUE(c.verbose);
  EXPECT_EQ(c.timeout_ns, 2 * cooptraj::kNsPerSecond);
}

TEST(Config, OverridesApplyToAnEmptyDocument) {
  YAML::Node root = config::parse_string("", "empty.yaml");
  config::apply_overrides(root, {"a.b.c=1"});
  ASSERT_TRUE(root["a"]["b"]["c"].IsScalar());
  EXPECT_EQ(root["a"]["b"]["c"].Scalar(), "1");
}

TEST(Config, BadOverrideSyntaxIsAnError) {
  YAML::Node root = config::parse_string("agent_id: a\nports: [1]\n", "app.yaml");
  const auto error = [&](const std::string& text) {
    return config_error([&] { config::apply_overrides(root, {text}); });
  };
  EXPECT_EQ(error("dds.domain_id"), "command-line override 'dds.domain_id': expected KEY=VALUE, e.g. dds.domain_id=3");
  EXPECT_TRUE(contains(error("dds..domain_id=3"), "is not a key path"));
  EXPECT_TRUE(contains(error("=3"), "is not a key path"));
  EXPECT_TRUE(contains(error("dds.domain_id="), "no value after '='"));
  EXPECT_TRUE(contains(error("agent_id.x=1"), "'agent_id' is not a mapping"));
  EXPECT_TRUE(contains(error("ports[3]=1"), "index 3 is out of range: 'ports' has 1 elements"));
  EXPECT_TRUE(contains(error("agent_id[0]=1"), "'agent_id' is not a sequence"));
  EXPECT_TRUE(contains(error("ports=[1, 2"), "value is not valid YAML"));
}

TEST(Config, OverriddenValueErrorNamesKeyWithoutLine) {
  const std::string message = config_error(
      [] { (void)config::load_string<AppConfig>("agent_id: a\n", "app.yaml", {}, {"dds.domain_id=abc"}); });
  EXPECT_EQ(message, "app.yaml: dds.domain_id (--set): expected an integer, got 'abc'");
  // A key the file has too: not at the file's line, whose value the override replaced.
  const std::string replaced = config_error([] {
    (void)config::load_string<AppConfig>("agent_id: a\ndds:\n  domain_id: 3\n", "app.yaml", {}, {"dds.domain_id=abc"});
  });
  EXPECT_EQ(replaced, "app.yaml: dds.domain_id (--set): expected an integer, got 'abc'");
  const std::string from_file = config_error(
      [] { (void)config::load_string<AppConfig>("agent_id: a\ndds:\n  domain_id: abc\n", "app.yaml"); });
  EXPECT_EQ(from_file, "app.yaml:3:14: dds.domain_id: expected an integer, got 'abc'");
}

TEST(Config, OverriddenUnknownKeyIsReported) {
  const std::string message =
      config_error([] { (void)config::load_string<AppConfig>("agent_id: a\n", "app.yaml", {}, {"dds.vendr=x"}); });
  EXPECT_TRUE(contains(message, "unknown key 'dds.vendr' (did you mean 'vendor'?)"));
}

TEST(Config, ConfigErrorIsTheProjectError) {
  try {
    (void)config::load_string<AppConfig>("", "app.yaml");
    FAIL() << "expected an error";
  } catch (const cooptraj::Error& e) {
    EXPECT_NE(dynamic_cast<const ConfigError*>(&e), nullptr);
  }
  EXPECT_EQ(cooptraj::exit_code::kConfigError, 2);
}

// ------------------------------------------------------------------ paths --

struct FilesConfig {
  std::filesystem::path map;
  std::filesystem::path absolute;
  std::filesystem::path parent;
  std::vector<std::filesystem::path> list;
  std::optional<std::filesystem::path> maybe;
  std::filesystem::path recording;                   // relative to a data folder: kept as written
  std::filesystem::path overridden;
  std::filesystem::path untouched = "default.txt";  // a default: relative to the working directory
};
void bind(config::Node& n, FilesConfig& c) {
  n.optional("map", c.map);
  n.optional("absolute", c.absolute);
  n.optional("parent", c.parent);
  n.optional("list", c.list);
  n.optional("maybe", c.maybe);
  n.optional("recording", c.recording, config::kAsWritten);
  n.optional("overridden", c.overridden);
  n.optional("untouched", c.untouched);
}

constexpr const char* kFilesYaml =
    "map: maps/road.osm\n"
    "absolute: /opt/road.osm\n"
    "parent: ../shared/./profiles.xml\n"
    "list: [a.csv, /b.csv]\n"
    "maybe: m.yaml\n"
    "recording: cav1/lidar.pcap\n"
    "overridden: from_file.txt\n";

TEST(ConfigPaths, PathsWrittenInAFileResolveAgainstItsFolder) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("cooptraj_config_paths_" + std::to_string(::getpid())) / "etc";
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "files.yaml");
    f << kFilesYaml;
  }
  const auto c = config::load_file<FilesConfig>(dir / "files.yaml", {}, {"overridden=typed/here.txt"});
  EXPECT_EQ(c.map, dir / "maps/road.osm");
  EXPECT_EQ(c.absolute, std::filesystem::path("/opt/road.osm"));
  EXPECT_EQ(c.parent, dir.parent_path() / "shared/profiles.xml");
  EXPECT_EQ(c.list, (std::vector<std::filesystem::path>{dir / "a.csv", "/b.csv"}));
  EXPECT_EQ(c.maybe, std::optional<std::filesystem::path>(dir / "m.yaml"));
  EXPECT_EQ(c.recording, std::filesystem::path("cav1/lidar.pcap"));
  // A value typed on the command line is relative to the working directory; a default stays as it is.
  EXPECT_EQ(c.overridden, std::filesystem::path("typed/here.txt"));
  EXPECT_EQ(c.untouched, std::filesystem::path("default.txt"));
  std::filesystem::remove_all(dir.parent_path());
}

TEST(ConfigPaths, AConfigNamedByARelativePathResolvesToAnAbsoluteFolder) {
  const std::filesystem::path base = std::filesystem::temp_directory_path() /
                                     ("cooptraj_config_rel_" + std::to_string(::getpid()));
  std::filesystem::create_directories(base / "cfg");
  {
    std::ofstream f(base / "cfg" / "files.yaml");
    f << kFilesYaml;
  }
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(base);
  const auto c = config::load_file<FilesConfig>("cfg/files.yaml");
  std::filesystem::current_path(cwd);
  EXPECT_EQ(c.map, base / "cfg/maps/road.osm");
  EXPECT_TRUE(c.map.is_absolute());
  std::filesystem::remove_all(base);
}

TEST(ConfigPaths, TextWithoutABaseFolderKeepsPathsAsWritten) {
  const auto c = config::load_string<FilesConfig>(kFilesYaml, "files.yaml");
  EXPECT_EQ(c.map, std::filesystem::path("maps/road.osm"));
  const auto based = config::load_string<FilesConfig>(kFilesYaml, "files.yaml", {}, {}, "/etc/cooptraj");
  EXPECT_EQ(based.map, std::filesystem::path("/etc/cooptraj/maps/road.osm"));
  EXPECT_EQ(based.recording, std::filesystem::path("cav1/lidar.pcap"));
}

TEST(ConfigPaths, AMissingConfigFileIsNamed) {
  const std::string message = config_error([] { (void)config::load_file<FilesConfig>("/nonexistent/dir/files.yaml"); });
  EXPECT_EQ(message, "config file '/nonexistent/dir/files.yaml' does not exist");
}

// ------------------------------------------------------------------ audit --

/// The audit problems of `yaml` as AppConfig, relative paths against /etc/cooptraj.
std::vector<std::string> app_problems(const std::string& yaml) {
  return config::audit_yaml<AppConfig>(config::parse_string(yaml, "app.yaml"), "app.yaml").problems();
}

/// Every AppConfig key at its default (agent_id is required: any value).
constexpr const char* kAppDefaults =
    "agent_id: cav1\n"
    "mode: live\n"
    "verbose: false\n"
    "rate_hz: 10.0\n"
    "dds: {vendor: fastdds, domain_id: 0, profile_file: \"\"}\n"
    "lidars: []\n"
    "ports: []\n"
    "max_range_m: ~\n"
    "timeout: 100ms\n"
    "period: 50ms\n"
    "gains: {}\n"
    "offset: 0\n";

TEST(ConfigAudit, AFileWithEveryKeyAtItsDefaultHasNoProblem) {
  EXPECT_EQ(app_problems(kAppDefaults), std::vector<std::string>{});
  // The same durations in other units are the same values.
  std::string yaml = kAppDefaults;
  yaml.replace(yaml.find("100ms"), 5, "0.1s");
  EXPECT_EQ(app_problems(yaml), std::vector<std::string>{});
}

TEST(ConfigAudit, ListsEveryKeyTheFileLacksWithItsDefault) {
  const auto problems = app_problems("agent_id: cav1\ndds: {vendor: fastdds}\n");
  EXPECT_EQ(problems, (std::vector<std::string>{
                          "app.yaml:1:1: missing key 'mode' (default: live)",
                          "app.yaml:1:1: missing key 'verbose' (default: false)",
                          "app.yaml:1:1: missing key 'rate_hz' (default: 10)",
                          "app.yaml:2:1: missing key 'dds.domain_id' (default: 0)",
                          "app.yaml:2:1: missing key 'dds.profile_file' (default: \"\")",
                          "app.yaml:1:1: missing key 'lidars' (default: [])",
                          "app.yaml:1:1: missing key 'ports' (default: [])",
                          "app.yaml:1:1: missing key 'max_range_m' (default: ~)",
                          "app.yaml:1:1: missing key 'timeout' (default: 100ms)",
                          "app.yaml:1:1: missing key 'period' (default: 50ms)",
                          "app.yaml:1:1: missing key 'gains' (default: {})",
                          "app.yaml:1:1: missing key 'offset' (default: 0)",
                      }));
}

TEST(ConfigAudit, NamesEveryValueThatIsNotTheDefault) {
  std::string yaml = kAppDefaults;
  yaml.replace(yaml.find("mode: live"), 10, "mode: replay");
  yaml.replace(yaml.find("timeout: 100ms"), 14, "timeout: 2s");
  yaml.replace(yaml.find("domain_id: 0"), 12, "domain_id: 7");
  yaml.replace(yaml.find("ports: []"), 9, "ports: [1, 2]");
  EXPECT_EQ(app_problems(yaml), (std::vector<std::string>{
                                    "app.yaml:2:1: mode: replay is not the default live",
                                    "app.yaml:5:24: dds.domain_id: 7 is not the default 0",
                                    "app.yaml:7:1: ports: [1, 2] is not the default []",
                                    "app.yaml:9:1: timeout: 2s is not the default 100ms",
                                }));
}

TEST(ConfigAudit, RequiredKeysHaveNoDefaultAndAUnknownKeyStaysAnError) {
  // agent_id is set to something: no problem; a key no binding asks for throws as in loading.
  const auto audit = config::audit_yaml<AppConfig>(config::parse_string(kAppDefaults, "app.yaml"), "app.yaml");
  const auto& keys = audit.keys();
  ASSERT_FALSE(keys.empty());
  EXPECT_EQ(keys.front().key, "agent_id");
  EXPECT_TRUE(keys.front().required);
  EXPECT_TRUE(keys.front().present);
  EXPECT_TRUE(contains(app_error_audit(std::string(kAppDefaults) + "rate: 3\n"), "unknown key 'rate'"));
}

TEST(ConfigAudit, ElementsOfSequencesAndMapsAreTheContainersValue) {
  // lidars[0].port and gains.a are not keys of their own: the sequence is not its default [].
  std::string yaml = kAppDefaults;
  yaml.replace(yaml.find("lidars: []"), 10, "lidars: [{name: front}]");
  yaml.replace(yaml.find("gains: {}"), 9, "gains: {a: 0.5}");
  EXPECT_EQ(app_problems(yaml), (std::vector<std::string>{
                                    "app.yaml:6:1: lidars: [{...}] is not the default []",
                                    "app.yaml:11:1: gains: {a: 0.5} is not the default {}",
                                }));
}

TEST(ConfigAudit, APathIsTheDefaultWhenWrittenAsItOrResolvingToIt) {
  // `untouched` defaults to "default.txt" (relative to the working directory): written so, it is the default
  // although the loader resolves it against the file's folder.
  const std::string yaml = std::string(kFilesYaml) + "untouched: default.txt\n";
  const auto audit =
      config::audit_yaml<FilesConfig>(config::parse_string(yaml, "files.yaml"), "files.yaml", {}, "/etc/cooptraj");
  EXPECT_EQ(audit.problems(), (std::vector<std::string>{
                                  "files.yaml:1:1: map: maps/road.osm is not the default \"\"",
                                  "files.yaml:2:1: absolute: /opt/road.osm is not the default \"\"",
                                  "files.yaml:3:1: parent: ../shared/./profiles.xml is not the default \"\"",
                                  "files.yaml:4:1: list: [/etc/cooptraj/a.csv, /b.csv] is not the default []",
                                  "files.yaml:5:1: maybe: m.yaml is not the default ~",
                                  "files.yaml:6:1: recording: cav1/lidar.pcap is not the default \"\"",
                                  "files.yaml:7:1: overridden: from_file.txt is not the default \"\"",
                              }));
}

TEST(ConfigAudit, DefaultTextsReadBackAsTheSameValue) {
  EXPECT_EQ(config::detail::duration_text(0), "0s");
  EXPECT_EQ(config::detail::duration_text(1'500'000), "1500us");
  EXPECT_EQ(config::detail::duration_text(90 * cooptraj::kNsPerSecond), "90s");
  EXPECT_EQ(config::detail::duration_text(120 * cooptraj::kNsPerSecond), "2min");
  EXPECT_EQ(config::detail::duration_text(7), "7ns");
  EXPECT_EQ(config::detail::float_text(0.1F), "0.1");
  EXPECT_EQ(config::detail::string_text("fastdds"), "fastdds");
  EXPECT_EQ(config::detail::string_text(""), "\"\"");
  EXPECT_EQ(config::detail::string_text("0.0.0.0"), "\"0.0.0.0\"");
  EXPECT_EQ(config::detail::string_text("true"), "\"true\"");
  EXPECT_EQ(config::detail::string_text("a: b"), "\"a: b\"");
}

// ------------------------------------------------- a struct's own checks --

struct RetryConfig {
  int retries = 0;
};
void bind(config::Node& n, RetryConfig& c) { n.optional("retries", c.retries); }

/// A struct with a cross-key rule, checked by one function for files and code alike.
struct BandConfig {
  double low_hz = 1.0;
  double high_hz = 10.0;
  cooptraj::DurationNs hold_ns = 0;
  RetryConfig window;
};

config::Problems problems(const BandConfig& c) {
  config::Problems out;
  config::require_in(out, "low_hz", c.low_hz, config::greater_than(0.0));
  config::require(out, c.high_hz > c.low_hz, "high_hz", "must be above low_hz");
  config::require_duration_in(out, "hold", c.hold_ns, config::at_least<cooptraj::DurationNs>(0));
  config::Problems window;
  config::require(window, c.window.retries < 10, "retries", "must be below 10");
  config::add_problems(out, "window", std::move(window));
  return out;
}

void bind(config::Node& n, BandConfig& c) {
  n.optional("low_hz", c.low_hz);
  n.optional("high_hz", c.high_hz);
  n.optional_duration("hold", c.hold_ns);
  n.optional("window", c.window);
  n.check(problems(c));
}

struct BandFile {
  BandConfig band;
};
void bind(config::Node& n, BandFile& f) { n.optional("band", f.band); }

std::string band_error(const std::string& yaml) {
  try {
    (void)config::load_string<BandFile>(yaml, "band.yaml");
  } catch (const cooptraj::ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ConfigCheck, ProblemsAreReportedAtTheKeyWithTheFullKey) {
  EXPECT_EQ(band_error("band:\n  low_hz: 5\n  high_hz: 2\n"), "band.yaml:3:12: band.high_hz: must be above low_hz");
  EXPECT_EQ(band_error("band:\n  low_hz: -1\n"), "band.yaml:2:11: band.low_hz: must be > 0 (got -1)");
  EXPECT_EQ(band_error("band:\n  hold: -5ms\n"), "band.yaml:2:9: band.hold: must be >= 0s (got -5ms)");
  // A key below the struct (window.retries); a key the file lacks is reported at its section.
  EXPECT_EQ(band_error("band:\n  window:\n    retries: 12\n"), "band.yaml:3:14: band.window.retries: must be below 10");
  EXPECT_EQ(band_error("band:\n  low_hz: 20\n"), "band.yaml:2:3: band.high_hz: must be above low_hz");
  EXPECT_EQ(band_error("band:\n  low_hz: 2\n"), "no error");
}

TEST(ConfigCheck, ALoadedFileNamesItsResolvedPath) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("cooptraj_config_check_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "band.yaml";
  std::ofstream(file) << "band:\n  low_hz: 0\n";
  try {
    (void)config::load_file<BandFile>(file);
    ADD_FAILURE() << "no error";
  } catch (const cooptraj::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), file.string() + ":2:11: band.low_hz: must be > 0 (got 0)");
  }
  std::filesystem::remove_all(dir);
}

TEST(ConfigCheck, CodeGetsTheSameProblemsWithTheStructName) {
  BandConfig c;
  c.high_hz = 0.5;
  try {
    config::throw_if_problems("band", problems(c));
    ADD_FAILURE() << "no error";
  } catch (const cooptraj::ConfigError& e) {
    EXPECT_STREQ(e.what(), "band: high_hz: must be above low_hz");
  }
  c = BandConfig{};
  c.window.retries = 11;
  ASSERT_EQ(problems(c).size(), 1U);
  EXPECT_EQ(problems(c)[0].key, "window.retries");
  EXPECT_NO_THROW(config::throw_if_problems("band", problems(BandConfig{})));
}

TEST(ConfigCheck, RangeRequirementsReadAsInequalities) {
  config::Problems out;
  config::require_in(out, "a", 2.0, config::Range{0.0, 1.0, false, true});
  config::require_in(out, "b", 0, config::at_least(1));
  config::require_in(out, "c", std::numeric_limits<double>::quiet_NaN(), config::at_least(0.0));
  config::require_in(out, "d", 7U, config::at_most(5U));
  config::require_duration_in(out, "e", 0, config::greater_than<cooptraj::DurationNs>(0));
  ASSERT_EQ(out.size(), 5U);
  EXPECT_EQ(out[0].message, "must be in [0, 1) (got 2)");
  EXPECT_EQ(out[1].message, "must be >= 1 (got 0)");
  EXPECT_EQ(out[2].message, "must be >= 0 (got nan)");
  EXPECT_EQ(out[3].message, "must be <= 5 (got 7)");
  EXPECT_EQ(out[4].message, "must be > 0s (got 0s)");
}

// ------------------------------------------------------- enum names tables --

enum class Input : std::uint8_t { kPcap, kUdp, kRosbag2 };
constexpr std::array<config::EnumName<Input>, 3> kInputNames{{
    {"pcap", Input::kPcap},
    {"udp", Input::kUdp},
    {"rosbag2", Input::kRosbag2},
}};

struct InputFile {
  Input input = Input::kPcap;
};
void bind(config::Node& n, InputFile& f) { n.optional("input", f.input, kInputNames); }

TEST(ConfigEnumNames, OneTableSpellsAndReadsTheMode) {
  EXPECT_EQ(config::enum_name(kInputNames, Input::kUdp), "udp");
  EXPECT_EQ(config::enum_value(kInputNames, "rosbag2"), Input::kRosbag2);
  EXPECT_EQ(config::enum_value(kInputNames, "usb"), std::nullopt);
  EXPECT_EQ(config::enum_spellings(kInputNames), "pcap|udp|rosbag2");
  EXPECT_EQ(config::load_string<InputFile>("input: udp\n", "in.yaml").input, Input::kUdp);
  try {
    (void)config::load_string<InputFile>("input: upd\n", "in.yaml");
    ADD_FAILURE() << "no error";
  } catch (const cooptraj::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "in.yaml:1:8: input: 'upd' is not one of: pcap, udp, rosbag2 (did you mean 'udp'?)");
  }
}

}  // namespace
