// libFuzzer harness: arbitrary bytes as a YAML config through the project's
// loader (common/config: parse, `#set key=value` comment lines as overrides,
// bindings of every value kind, the key audit) into a struct using every
// binding kind, the edge daemon's `detection` section (DetectorConfig), the
// postprocess config and the common message bindings (one of them per input,
// chosen by its size). ConfigError is the
// documented answer to a bad file (anything else escaping is a bug); a
// successful load satisfies its ranges and its struct's own checks.
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/config/message_binds.hpp"
#include "cooptraj/detection/config_yaml.hpp"
#include "cooptraj/postprocess/config.hpp"

namespace {
namespace config = cooptraj::config;

void fail(const char* what) {
  std::fprintf(stderr, "fuzz_config invariant broken: %s\n", what);
  std::abort();
}

enum class Mode : std::uint8_t { kFast, kSafe };
constexpr std::array<config::EnumName<Mode>, 2> kModeNames{{{"fast", Mode::kFast}, {"safe", Mode::kSafe}}};

struct Inner {
  double gain = 0.5;                  // [1]
  std::vector<int> lanes{1, 2};
  std::optional<std::string> label;
};
void bind(config::Node& n, Inner& c) {
  n.optional("gain", c.gain, config::Range{0.0, 1.0});
  n.optional("lanes", c.lanes, config::Range{-10, 10});
  n.optional("label", c.label);
}

struct Everything {
  bool enabled = true;
  std::uint16_t port = 2368;
  std::int64_t offset_ns = 0;
  float scale = 1.0F;
  double rate_hz = 10.0;
  std::string name = "agent";
  std::string kind = "cav";
  std::filesystem::path file = "map.osm";
  Mode mode = Mode::kFast;
  std::chrono::milliseconds period{100};
  cooptraj::DurationNs timeout_ns = 0;
  std::array<double, 3> xyz{0, 0, 0};
  std::map<std::string, Inner> inners;
  std::vector<Inner> list;
  Inner inner;
  cooptraj::Pose3D mount;
  cooptraj::StampSource stamps = cooptraj::StampSource::kReceive;
};
void bind(config::Node& n, Everything& c) {
  n.optional("enabled", c.enabled);
  n.optional("port", c.port, config::Range<std::uint16_t>{1, 65535});
  n.optional("offset_ns", c.offset_ns);
  n.optional("scale", c.scale);
  n.optional("rate_hz", c.rate_hz, config::greater_than(0.0));
  n.required("name", c.name);
  n.optional("kind", c.kind, config::Choices{"cav", "rsu"});
  n.optional("file", c.file);
  n.optional("mode", c.mode, kModeNames);
  n.optional("period", c.period);
  n.optional_duration("timeout", c.timeout_ns);
  n.optional("xyz", c.xyz);
  n.optional("inners", c.inners);
  n.optional("list", c.list);
  n.optional("inner", c.inner);
  n.optional("mount", c.mount);
  n.optional("stamps", c.stamps, cooptraj::kStampSourceNames);
}

void check(const Inner& c) {
  if (!(c.gain >= 0 && c.gain <= 1)) fail("gain outside its range");
  for (int l : c.lanes) {
    if (l < -10 || l > 10) fail("lane outside its range");
  }
}

void check(const Everything& c) {
  if (c.port < 1) fail("port outside its range");
  if (!std::isfinite(c.scale) || !(c.rate_hz > 0) || !std::isfinite(c.rate_hz)) fail("number not finite or in range");
  if (c.kind != "cav" && c.kind != "rsu") fail("kind not one of its choices");
  for (double v : c.xyz) {
    if (!std::isfinite(v)) fail("xyz not finite");
  }
  check(c.inner);
  for (const auto& [key, inner] : c.inners) check(inner);
  for (const Inner& inner : c.list) check(inner);
}

/// The `#set key=value` comment lines of the input (YAML ignores them).
std::vector<std::string> overrides_of(std::string_view text) {
  std::vector<std::string> out;
  for (std::size_t at = text.find("#set "); at != std::string_view::npos; at = text.find("#set ", at + 1)) {
    const std::size_t end = text.find('\n', at);
    out.emplace_back(text.substr(at + 5, end == std::string_view::npos ? std::string_view::npos : end - at - 5));
  }
  return out;
}

template <typename T, typename F>
void load(const YAML::Node& root, std::string_view root_key, F&& checks) {
  try {
    checks(config::from_yaml<T>(root, "fuzz.yaml", root_key, "/base"));
  } catch (const cooptraj::ConfigError&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  YAML::Node root;
  try {
    root = config::parse_string(text, "fuzz.yaml");
    config::apply_overrides(root, overrides_of(text));
  } catch (const cooptraj::ConfigError&) {
    return 0;
  }
  // One target per input (by its size): every load of a mutated file throws, which is slow.
  switch (size % 5) {
    case 0: load<Everything>(root, {}, [](const Everything& c) { check(c); }); break;
    case 1: load<Everything>(root, "agent", [](const Everything& c) { check(c); }); break;
    case 2:
      load<cooptraj::detection::DetectorConfig>(root, "detection", [](const auto& c) {
        if (!cooptraj::detection::problems(c).empty()) fail("loaded DetectorConfig has problems");
      });
      break;
    case 3:
      load<cooptraj::postprocess::PostprocessConfig>(root, "postprocess", [](const auto& c) {
        if (!cooptraj::postprocess::problems(c).empty()) fail("loaded PostprocessConfig has problems");
      });
      break;
    default:
      try {
        const config::KeyAudit audit = config::audit_yaml<Everything>(root, "fuzz.yaml");
        (void)audit.problems();
      } catch (const cooptraj::ConfigError&) {
      }
  }
  return 0;
}
