#pragma once
/// @file config.hpp
/// YAML configuration into validated aggregate structs.
///
/// An app writes a struct with defaults and a small binding found by ADL:
///
///     struct DdsConfig {
///       std::string vendor = "fastdds";
///       int domain_id = 0;
///       std::string profile_file;  // empty = built-in QoS
///     };
///     void bind(config::Node& n, DdsConfig& c) {
///       n.optional("vendor", c.vendor, {"fastdds", "cyclonedds"});
///       n.optional("domain_id", c.domain_id, config::Range{0, 232});
///       n.optional("profile_file", c.profile_file);
///     }
///     auto dds = config::load_file<DdsConfig>("edge.yaml", "dds");
///
/// Every problem throws `cooptraj::ConfigError` with one line that names the
/// file, the 1-based line and column, and the full dotted key, e.g.
///     edge.yaml:4:14: dds.domain_id: expected an integer, got '3.5'
///     edge.yaml:5:3: unknown key 'dds.vendr' (did you mean 'vendor'?); valid keys here: vendor, ...
/// A key in the YAML that no binding asked for is an "unknown key" error, so a
/// typo can never silently fall back to a default.
///
/// Supported value types: bool, every integer type (range-checked against the
/// type and an optional `Range`; "3.5" or "1e3" for an int is an error), float
/// and double (finite only), std::string, std::filesystem::path, enums (with
/// `EnumNames`), std::chrono::duration and `DurationNs` (text with a unit,
/// "250ms"), std::vector<T>, std::array<T, N>, std::optional<T>,
/// std::map<std::string, T>, and any struct with a `bind(config::Node&, T&)`.
/// Constraints (`Range`, `Choices`, `EnumNames`) on a container apply to its
/// elements.
///
/// Paths. A `std::filesystem::path` written in a file is relative to that
/// file's folder: the loader resolves it once (`load_file`, or `from_yaml` /
/// `section` with a `base_dir`), so every program and every error sees the
/// resolved path. Absolute paths, values given as overrides (`--set`, relative
/// to the working directory) and defaults stay as they are. A key whose path is
/// relative to something else the program knows (e.g. `source.data_dir`) is
/// bound with `config::kAsWritten`.
///
/// Auditing a documented file. `audit_file<T>` / `audit_yaml<T>` load like
/// `load_file` / `from_yaml` and also record every key the bindings ask for:
/// whether the source sets it and whether its value there equals the default
/// (the value the field held when the binding asked). `KeyAudit::problems()`
/// lists the keys a file lacks and those it sets to something else, so a test
/// keeps a shipped "every key with its default" file in step with the code
/// (an unknown key is already a load error). Keys inside sequence elements and
/// string-map values are not recorded (their defaults are the container's).
///
/// A struct's own checks. A rule a `Range` cannot say (a < b across keys, a
/// value a library must reject when built in code too) lives in one function per
/// struct, `config::Problems problems(const X&)`, keyed by the struct's YAML keys
/// (problems.hpp). The binding ends with `n.check(problems(x))`: the first
/// problem is an error at that key's value, with the full dotted key
///     /abs/fusion_server.yaml:5:15: engine.pipeline.sync.period: must be > 0s (got 0s)
/// and the library's constructor throws the same problem with the struct's name,
/// `config::throw_if_problems("sync", problems(x))`: "sync: period: must be > 0s (got 0s)".
///
/// Modes are enums bound with a names table kept next to the enum
/// (`std::array<EnumName<E>, N>`); `enum_name` / `enum_value` read the same table
/// (log lines, command-line options: cooptraj/app/enum_option.hpp).
///
/// Quoted scalars ("3") are strings: they are rejected for bool and numbers.
/// A key with no value (`key:` or `~`) is an error for scalars; it reads as
/// empty for a struct, a sequence or a map, and as "unset" for std::optional.

#include <yaml-cpp/yaml.h>

#include <array>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <ranges>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "cooptraj/common/error.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/config/problems.hpp"

namespace cooptraj::config {

/// Allowed values of a number: [min, max] inclusive unless a bound is marked
/// exclusive. `Range{0, 232}` deduces `Range<int>`; use `Range{0.0, 1.0}` for
/// doubles. An integer field needs an integer range.
template <typename T>
struct Range {
  T min;
  T max;
  bool min_exclusive = false;  ///< true: (min, ...
  bool max_exclusive = false;  ///< true: ..., max)
};
// Explicit guides: clang before 17 has no aggregate deduction.
template <typename T>
Range(T, T) -> Range<T>;
template <typename T>
Range(T, T, bool) -> Range<T>;
template <typename T>
Range(T, T, bool, bool) -> Range<T>;

/// [min, +inf] (the type's maximum for integers).
template <typename T>
constexpr Range<T> at_least(T min) {
  if constexpr (std::numeric_limits<T>::has_infinity) {
    return {min, std::numeric_limits<T>::infinity()};
  } else {
    return {min, std::numeric_limits<T>::max()};
  }
}
/// [-inf, max] (the type's minimum for integers).
template <typename T>
constexpr Range<T> at_most(T max) {
  if constexpr (std::numeric_limits<T>::has_infinity) {
    return {-std::numeric_limits<T>::infinity(), max};
  } else {
    return {std::numeric_limits<T>::lowest(), max};
  }
}
/// (min, +inf): e.g. `greater_than(0.0)` for a strictly positive size (for
/// integers, e.g. a duration [ns], up to the type's maximum).
template <typename T>
constexpr Range<T> greater_than(T min) {
  if constexpr (std::numeric_limits<T>::has_infinity) {
    return {min, std::numeric_limits<T>::infinity(), true, false};
  } else {
    return {min, std::numeric_limits<T>::max(), true, false};
  }
}

/// One spelling of an enum value in YAML.
template <typename E>
struct EnumName {
  std::string_view name;
  E value;
};

namespace detail {
template <typename R>
concept StringViewRange =
    std::ranges::input_range<R> && std::convertible_to<std::ranges::range_reference_t<const R&>, std::string_view>;
template <typename R, typename E>
concept EnumNameRange =
    std::ranges::input_range<R> && std::convertible_to<std::ranges::range_reference_t<const R&>, EnumName<E>>;
}  // namespace detail

/// The allowed spellings of a string value, e.g. `{"fastdds", "cyclonedds"}`
/// or any range of string-like values. A parameter type: it views the names,
/// which must outlive the call.
class Choices {
 public:
  Choices(std::initializer_list<std::string_view> names) : names_(names) {}  // NOLINT(google-explicit-constructor)
  template <detail::StringViewRange R>
  Choices(const R& names)  // NOLINT(google-explicit-constructor)
      : names_(std::ranges::begin(names), std::ranges::end(names)) {}

  [[nodiscard]] const std::vector<std::string_view>& names() const noexcept { return names_; }

 private:
  std::vector<std::string_view> names_;
};

/// The spellings of an enum, e.g. `{{"car", ObjectClass::kCar}, {"truck", ObjectClass::kTruck}}`,
/// or a `std::array<EnumName<E>, N>` kept next to the enum. A parameter type: it
/// views the names, which must outlive the call.
template <typename E>
class EnumNames {
 public:
  EnumNames(std::initializer_list<EnumName<E>> names) : names_(names) {}  // NOLINT(google-explicit-constructor)
  template <detail::EnumNameRange<E> R>
  EnumNames(const R& names)  // NOLINT(google-explicit-constructor)
      : names_(std::ranges::begin(names), std::ranges::end(names)) {}

  [[nodiscard]] const std::vector<EnumName<E>>& names() const noexcept { return names_; }

 private:
  std::vector<EnumName<E>> names_;
};

/// The spelling of `value` in `names` (a range of `EnumName<E>`, e.g. a names
/// table kept next to the enum); empty when `names` has none for it.
template <typename R, typename E>
  requires detail::EnumNameRange<R, E>
[[nodiscard]] std::string_view enum_name(const R& names, E value) {
  for (const EnumName<E>& entry : names) {
    if (entry.value == value) return entry.name;
  }
  return {};
}

/// The value spelled `name` in `names`, or nullopt when no entry is spelled so.
template <typename R, typename E = std::remove_cvref_t<decltype(std::ranges::begin(std::declval<const R&>())->value)>>
  requires detail::EnumNameRange<R, E>
[[nodiscard]] std::optional<E> enum_value(const R& names, std::string_view name) {
  for (const EnumName<E>& entry : names) {
    if (entry.name == name) return entry.value;
  }
  return std::nullopt;
}

/// The spellings of `names` joined by `separator` ("pcap|udp|rosbag2").
template <typename R>
[[nodiscard]] std::string enum_spellings(const R& names, std::string_view separator = "|") {
  std::string out;
  for (const auto& entry : names) {
    if (!out.empty()) out += separator;
    out += entry.name;
  }
  return out;
}

// ------------------------------------------------------ a struct's checks --

// Problem, Problems, throw_if_problems, add_problems, require: problems.hpp.

namespace detail {
/// "> 0", ">= 0", "<= 5", "in [0, 1)": what `range` asks of a value.
template <typename R>
std::string range_requirement(const Range<R>& r);
}  // namespace detail

/// Adds "must be > 0 (got -1)" (or >=, <=, "in [a, b)") at `key` unless `value`
/// lies in `range`; NaN lies in no range. `range` is the one the binding uses.
template <typename T, typename R>
void require_in(Problems& out, std::string_view key, T value, const Range<R>& range);
/// As `require_in` for a duration [ns], with durations in the message ("must be > 0s (got -5ms)").
void require_duration_in(Problems& out, std::string_view key, DurationNs value_ns, const Range<DurationNs>& range);

/// One key a binding asked for while a source was audited (see `audit_yaml`).
struct KeyUse {
  std::string key;           ///< full dotted key, e.g. "engine.pipeline.sync.period"
  std::string where;         ///< "file:line:col" of the key, or of the nearest enclosing section the source has
  bool required = false;     ///< asked with `required`: it has no default, it only has to be present
  bool present = false;      ///< the source sets it
  bool is_default = true;    ///< present: the value read equals the default (a path also counts when written so)
  std::string default_text;  ///< the default as YAML text ("100ms", "[0, 1]", "utm")
  std::string value_text;    ///< present: the source's value as YAML text
};

/// Every key the bindings asked for while one source was loaded, in call
/// order, each once (the first time it was asked).
class KeyAudit {
 public:
  /// `source` names the audited file in messages that have no key position.
  explicit KeyAudit(std::string source = {}) : source_(std::move(source)) {}
  void record(KeyUse use);
  [[nodiscard]] const std::vector<KeyUse>& keys() const noexcept { return keys_; }
  /// One line per optional key the source lacks ("<where>: missing key 'k' (default: D)")
  /// or sets to something else than its default ("<where>: k: V is not the default D");
  /// a required key the source lacks is a load error. Empty: the source lists every key at its default.
  [[nodiscard]] std::vector<std::string> problems() const { return problems({}); }
  /// As above, except for the keys of `chosen` (key -> value as written), which the source sets on
  /// purpose to something else than the default: each must be asked for, present, written as its
  /// value in `chosen` and not at its default, else that is a problem too.
  [[nodiscard]] std::vector<std::string> problems(const std::map<std::string, std::string>& chosen) const;

 private:
  std::string source_;
  std::vector<KeyUse> keys_;
};

class Node;

/// Binding option of a path that the loader keeps as written (relative to
/// something other than the config file): `n.optional("path", p, config::kAsWritten)`.
struct PathAsWritten {};
inline constexpr PathAsWritten kAsWritten{};

namespace detail {

struct NoConstraint {};

template <typename T>
struct IsVector : std::false_type {};
template <typename T, typename A>
struct IsVector<std::vector<T, A>> : std::true_type {};
template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <typename T>
struct IsArray : std::false_type {};
template <typename T, std::size_t N>
struct IsArray<std::array<T, N>> : std::true_type {};
template <typename T>
struct IsStringMap : std::false_type {};
template <typename T, typename C, typename A>
struct IsStringMap<std::map<std::string, T, C, A>> : std::true_type {};
template <typename T>
struct IsDuration : std::false_type {};
template <typename R, typename P>
struct IsDuration<std::chrono::duration<R, P>> : std::true_type {};

/// The innermost element type of (nested) vectors, arrays, optionals and string maps.
template <typename T>
struct Element {
  using type = T;
};
template <typename T>
concept Wrapper = IsVector<T>::value || IsOptional<T>::value || IsArray<T>::value;
template <Wrapper T>
struct Element<T> {
  using type = typename Element<typename T::value_type>::type;
};
template <typename T, typename C, typename A>
struct Element<std::map<std::string, T, C, A>> {
  using type = typename Element<T>::type;
};
template <typename T>
using ElementT = typename Element<T>::type;

/// Whether `a == b` compiles for T, looking into containers (whose operator== is unconstrained).
template <typename T>
constexpr bool comparable() {
  if constexpr (IsVector<T>::value || IsOptional<T>::value || IsArray<T>::value) {
    return comparable<typename T::value_type>();
  } else if constexpr (IsStringMap<T>::value) {
    return comparable<typename T::mapped_type>();
  } else {
    return std::equality_comparable<T>;
  }
}

template <typename T>
concept Number = std::is_arithmetic_v<ElementT<T>> && !std::is_same_v<ElementT<T>, bool>;
template <typename T>
concept StringLike = std::is_same_v<ElementT<T>, std::string>;
template <typename T>
concept EnumLike = std::is_enum_v<ElementT<T>>;
template <typename T>
concept PathLike = std::is_same_v<ElementT<T>, std::filesystem::path>;

/// A struct the loader can fill: `void bind(config::Node&, T&)` is found by ADL.
/// (The return type rules out std::bind, which ADL finds for std types.)
template <typename T>
concept Bindable = std::is_class_v<T> && requires(Node& n, T& v) {
  { bind(n, v) } -> std::same_as<void>;
};

template <typename T>
void call_bind(Node& n, T& v) {
  bind(n, v);
}

template <typename>
inline constexpr bool kAlwaysFalse = false;

/// An integer literal split into sign and magnitude, so that every target type
/// can be range-checked without overflow.
struct ParsedInteger {
  bool negative = false;
  std::uint64_t magnitude = 0;  ///< |value|; at most 2^63 when negative
};

/// Text of a number for messages ("232", "0.5", "inf").
std::string number_text(double value);
template <typename T>
std::string number_text(T value) {
  if constexpr (std::is_floating_point_v<T>) {
    return number_text(static_cast<double>(value));
  } else if constexpr (std::is_signed_v<T>) {
    return std::to_string(static_cast<long long>(value));
  } else {
    return std::to_string(static_cast<unsigned long long>(value));
  }
}

template <typename B>
bool less(ParsedInteger p, B bound) {
  if (!p.negative) return std::cmp_less(p.magnitude, bound);
  const std::int64_t v = p.magnitude == (std::uint64_t{1} << 63U) ? std::numeric_limits<std::int64_t>::min()
                                                                  : -static_cast<std::int64_t>(p.magnitude);
  return std::cmp_less(v, bound);
}
template <typename B>
bool greater(ParsedInteger p, B bound) {
  if (!p.negative) return std::cmp_greater(p.magnitude, bound);
  const std::int64_t v = p.magnitude == (std::uint64_t{1} << 63U) ? std::numeric_limits<std::int64_t>::min()
                                                                  : -static_cast<std::int64_t>(p.magnitude);
  return std::cmp_greater(v, bound);
}
template <typename B>
bool equal(ParsedInteger p, B bound) {
  return !less(p, bound) && !greater(p, bound);
}

template <typename R>
std::string range_text(const Range<R>& r) {
  bool open_min = r.min_exclusive;
  bool open_max = r.max_exclusive;
  if constexpr (std::numeric_limits<R>::has_infinity) {
    open_min = open_min || std::isinf(r.min);
    open_max = open_max || std::isinf(r.max);
  }
  return (open_min ? "(" : "[") + number_text(r.min) + ", " + number_text(r.max) + (open_max ? ")" : "]");
}

/// YAML text of a duration in the largest unit that divides it ("100ms", "2s", "0s").
std::string duration_text(DurationNs ns);
/// YAML text of a string: as written, or in double quotes when plain YAML would read it otherwise ("").
std::string string_text(std::string_view text);
/// Shortest text that reads back as exactly `value`.
std::string float_text(float value);

/// YAML text of a config value, for audit messages; enums are spelled by `constraint`.
template <typename T, typename C>
std::string value_text(const T& value, const C& constraint) {
  if constexpr (IsOptional<T>::value) {
    return value ? value_text(*value, constraint) : std::string("~");
  } else if constexpr (IsVector<T>::value || IsArray<T>::value) {
    std::string out = "[";
    for (const auto& item : value) out += (out.size() > 1 ? ", " : "") + value_text(item, constraint);
    return out + "]";
  } else if constexpr (IsStringMap<T>::value) {
    std::string out = "{";
    for (const auto& [key, item] : value) {
      out += (out.size() > 1 ? ", " : "") + string_text(key) + ": " + value_text(item, constraint);
    }
    return out + "}";
  } else if constexpr (std::is_same_v<T, bool>) {
    return value ? "true" : "false";
  } else if constexpr (std::is_same_v<T, float>) {
    return float_text(value);
  } else if constexpr (std::is_arithmetic_v<T>) {
    return number_text(value);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return string_text(value);
  } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
    return string_text(value.string());
  } else if constexpr (std::is_enum_v<T>) {
    if constexpr (std::is_same_v<C, EnumNames<T>>) {
      for (const auto& entry : constraint.names()) {
        if (entry.value == value) return std::string(entry.name);
      }
    }
    return "(unnamed value " + std::to_string(static_cast<long long>(value)) + ")";
  } else if constexpr (IsDuration<T>::value) {
    return duration_text(std::chrono::duration_cast<std::chrono::nanoseconds>(value).count());
  } else {
    return "{...}";  // a struct inside a container
  }
}

}  // namespace detail

/// A view of one YAML node at a dotted key path of a named source. Bindings
/// call `required` / `optional` on it; each call names a key of this mapping and
/// marks it as known. When the binding returns, the loader reports the first
/// key no call named as "unknown key". Not thread-safe; lives only while loading.
class Node {
 public:
  /// Wraps `yaml`, read from `source` (a file name, used in messages), sitting at
  /// dotted `path` ("" = document root). Throws ConfigError on a duplicate or
  /// non-string key in a mapping.
  Node(const YAML::Node& yaml, std::string source, std::string path = {});

  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  /// Dotted path of this node, e.g. "dds" or "lidars[1]"; "" at the root.
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  [[nodiscard]] const YAML::Node& yaml() const noexcept { return yaml_; }
  /// Folder that relative paths written in this source resolve against; empty = none (kept as written).
  [[nodiscard]] const std::filesystem::path& base_dir() const noexcept { return base_dir_; }

  /// Whether this mapping has `key`; marks `key` as known.
  [[nodiscard]] bool has(std::string_view key);

  /// Reads `key` into `value`; a missing key is an error.
  template <typename T>
  void required(std::string_view key, T& value) {
    read_member(key, true, value, detail::NoConstraint{});
  }
  /// Reads `key` into `value` if present; otherwise `value` keeps its default.
  /// (An absent struct is still bound, to an empty mapping, so its own required
  /// keys are reported.)
  template <typename T>
  void optional(std::string_view key, T& value) {
    read_member(key, false, value, detail::NoConstraint{});
  }

  /// As above, and the number (or every number of a container) must lie in `range`.
  template <detail::Number T, typename R>
  void required(std::string_view key, T& value, const Range<R>& range) {
    read_member(key, true, value, range);
  }
  template <detail::Number T, typename R>
  void optional(std::string_view key, T& value, const Range<R>& range) {
    read_member(key, false, value, range);
  }

  /// As above, and the string (or every string of a container) must be one of `choices`.
  template <detail::StringLike T>
  void required(std::string_view key, T& value, const Choices& choices) {
    read_member(key, true, value, choices);
  }
  template <detail::StringLike T>
  void optional(std::string_view key, T& value, const Choices& choices) {
    read_member(key, false, value, choices);
  }

  /// Reads an enum (or a container of enums) spelled as one of `names`.
  template <detail::EnumLike T>
  void required(std::string_view key, T& value, const EnumNames<detail::ElementT<T>>& names) {
    read_member(key, true, value, names);
  }
  template <detail::EnumLike T>
  void optional(std::string_view key, T& value, const EnumNames<detail::ElementT<T>>& names) {
    read_member(key, false, value, names);
  }

  /// Reads a path (or a container of paths) kept as written: not resolved
  /// against the config file's folder (see the file comment).
  template <detail::PathLike T>
  void required(std::string_view key, T& value, PathAsWritten as_written) {
    read_member(key, true, value, as_written);
  }
  template <detail::PathLike T>
  void optional(std::string_view key, T& value, PathAsWritten as_written) {
    read_member(key, false, value, as_written);
  }

  /// Reads a duration written with a unit ("250ms", "1.5s", "100us", "20ns",
  /// "2min", "1h"; a bare "0" is allowed) into `value_ns` [ns]. Use this for
  /// `DurationNs` fields, which are plain integers to the type system.
  void required_duration(std::string_view key, DurationNs& value_ns);
  void optional_duration(std::string_view key, DurationNs& value_ns);

  /// Reads this whole node into `value` (for a struct: binds it and checks for
  /// unknown keys). The loader calls this on the root.
  template <typename T>
  void read(T& value) {
    read_value(value, detail::NoConstraint{});
  }

  /// Throws ConfigError "<file:line:col>: <path>: <message>" at this node, for
  /// checks a binding makes itself (e.g. "min must be below max").
  [[noreturn]] void fail(std::string_view message) const;
  /// Same, at member `key` of this mapping (or at the mapping when it is absent).
  [[noreturn]] void fail(std::string_view key, std::string_view message) const;
  /// Throws ConfigError "<file:line:col>: <path>.<key>: <message>" for the first of `problems`
  /// (keys relative to this mapping, see `Problem`), at the key's value when the source has it,
  /// else at the nearest enclosing mapping it has; nothing when there is none.
  void check(const Problems& problems) const;

  /// Throws ConfigError naming the first key of this mapping that no
  /// `required` / `optional` / `has` call named.
  void check_no_unknown_keys() const;

  /// Records every key the bindings ask of this node and the nodes below it
  /// into `audit` (nullptr: stop); `audit` must outlive the loading. See `audit_yaml`.
  void audit_into(KeyAudit* audit) noexcept { audit_ = audit; }

 private:
  struct Member {
    std::string key;
    YAML::Mark key_mark;
    YAML::Node value;
    bool used = false;
  };

  Node(const YAML::Node& yaml, std::string source, std::string path, YAML::Mark anchor,
       std::filesystem::path base_dir);
  friend Node section(const YAML::Node& root, std::string_view source_name, std::string_view root_key,
                      const std::filesystem::path& base_dir);

  template <typename T, typename C>
  void read_member(std::string_view key, bool required, T& value, const C& constraint);
  template <typename T, typename C>
  void read_value(T& value, const C& constraint);
  template <typename T, typename C>
  void read_integer(T& value, const C& constraint) const;
  template <typename T, typename C>
  void read_floating(T& value, const C& constraint) const;
  template <typename D>
  void read_chrono(D& value) const;

  /// Finds member `key`, marks it used and remembers `key` as known.
  Member* find(std::string_view key);
  [[nodiscard]] Node child(const Member& member) const;
  [[nodiscard]] Node absent_child(std::string_view key) const;
  [[nodiscard]] Node element(std::size_t index) const;
  [[nodiscard]] std::string key_path(std::string_view key) const;
  [[nodiscard]] std::string location(const YAML::Mark& mark) const;

  /// Audit records of member `member` (read) and of absent `key`.
  void record_present(const Member& member, bool required, bool is_default, std::string default_text,
                      std::string value_text) const;
  void record_missing(std::string_view key, std::string default_text) const;
  /// Whether a path read from this scalar counts as `default_value`: written as it, or resolving to it.
  [[nodiscard]] bool is_default_path(const std::filesystem::path& default_value,
                                     const std::filesystem::path& read) const;
  /// YAML text of this node's value as the source wrote it (a scalar), else of `value`.
  template <typename T, typename C>
  [[nodiscard]] std::string written_text(const T& value, const C& constraint) const {
    if (!yaml_.IsScalar()) return detail::value_text(value, constraint);
    return yaml_.Scalar().empty() ? std::string("\"\"") : yaml_.Scalar();
  }

  [[noreturn]] void fail_missing(std::string_view key) const;
  [[noreturn]] void fail_expected(std::string_view what) const;
  [[noreturn]] void fail_out_of_range(const std::string& range) const;
  void require_mapping() const;  ///< a mapping or no value
  /// Number of elements of a sequence (0 for no value); throws for anything else.
  [[nodiscard]] std::size_t sequence_size() const;
  [[nodiscard]] bool parse_bool() const;
  [[nodiscard]] detail::ParsedInteger parse_integer() const;
  [[nodiscard]] double parse_double() const;  ///< finite only
  [[nodiscard]] const std::string& scalar_text() const;
  [[nodiscard]] DurationNs parse_duration_ns() const;
  /// This scalar as a path: resolved against base_dir_ when it is relative and
  /// was written in the file (not an override), unless `as_written`.
  [[nodiscard]] std::filesystem::path path_value(bool as_written) const;
  /// Index of this scalar's text in `names`; throws listing `names` if absent.
  [[nodiscard]] std::size_t choice_index(const std::vector<std::string_view>& names) const;

  YAML::Node yaml_;
  std::string source_;
  std::string path_;
  YAML::Mark mark_;                 ///< where this value is (for value errors)
  YAML::Mark anchor_;               ///< where its key is (for "missing key" errors)
  std::filesystem::path base_dir_;  ///< relative paths of the source resolve against it
  std::vector<Member> members_;     ///< of a mapping, in file order
  std::vector<std::string> known_;  ///< keys named by the binding, in call order
  KeyAudit* audit_ = nullptr;       ///< records the keys asked for, when auditing
};

// ---------------------------------------------------------------- loading --

/// Parses a YAML document. Throws ConfigError "<source>:<line>:<col>: YAML
/// syntax error: ..." on bad syntax and on more than one document. An empty
/// document is a null node (every key takes its default).
[[nodiscard]] YAML::Node parse_string(std::string_view yaml, std::string_view source_name);

/// Reads and parses a YAML file. Throws ConfigError naming the file when it
/// does not exist, cannot be read or does not parse.
[[nodiscard]] YAML::Node parse_file(const std::filesystem::path& path);

/// Applies command-line overrides "a.b.c=value" to `root`, in order. A key is a
/// dotted path from the document root (the same path error messages print; an
/// existing sequence element is `name[i]`); missing mappings on the way are
/// created. The value is parsed as YAML: `3`, `true`, `fast`, `"3"` (a string),
/// `[1, 2]`. Throws ConfigError on bad syntax or when the path crosses a scalar.
/// Overridden values have no line: their errors name the source and key only.
void apply_overrides(YAML::Node& root, const std::vector<std::string>& overrides);

/// The node at dotted `root_key` of `root` ("" = `root` itself), as a `Node`;
/// relative paths written in it resolve against `base_dir` (empty: kept as
/// written). Throws ConfigError when a section on the way is missing or not a mapping.
[[nodiscard]] Node section(const YAML::Node& root, std::string_view source_name, std::string_view root_key,
                           const std::filesystem::path& base_dir = {});

/// `path` if absolute or empty (or `base_dir` empty), else `base_dir / path`, normalised.
[[nodiscard]] std::filesystem::path resolve_path(const std::filesystem::path& base_dir,
                                                 const std::filesystem::path& path);

/// The folder relative paths in config file `path` resolve against: its
/// absolute parent folder.
[[nodiscard]] std::filesystem::path folder_of(const std::filesystem::path& path);

/// Builds a `T` (default-constructed, then bound) from parsed YAML. With a
/// `root_key`, only that section is read and other top-level keys are not
/// checked (several programs can share one file). Relative paths resolve
/// against `base_dir` (see the file comment).
template <typename T>
[[nodiscard]] T from_yaml(const YAML::Node& root, std::string_view source_name, std::string_view root_key = {},
                          const std::filesystem::path& base_dir = {}) {
  Node node = section(root, source_name, root_key, base_dir);
  T value{};
  node.read(value);
  return value;
}

/// Loads a `T` from YAML text; `source_name` names it in messages; relative
/// paths resolve against `base_dir` (empty: kept as written).
template <typename T>
[[nodiscard]] T load_string(std::string_view yaml, std::string_view source_name, std::string_view root_key = {},
                            const std::vector<std::string>& overrides = {}, const std::filesystem::path& base_dir = {}) {
  YAML::Node root = parse_string(yaml, source_name);
  apply_overrides(root, overrides);
  return from_yaml<T>(root, source_name, root_key, base_dir);
}

/// Loads a `T` from a YAML file, after applying `overrides` (see
/// apply_overrides); relative paths written in the file resolve against its folder.
template <typename T>
[[nodiscard]] T load_file(const std::filesystem::path& path, std::string_view root_key = {},
                          const std::vector<std::string>& overrides = {}) {
  YAML::Node root = parse_file(path);
  apply_overrides(root, overrides);
  return from_yaml<T>(root, path.string(), root_key, folder_of(path));
}

/// Loads a `T` as `from_yaml` does and returns what its bindings asked of the
/// source (see the file comment). Throws ConfigError as loading does.
template <typename T>
[[nodiscard]] KeyAudit audit_yaml(const YAML::Node& root, std::string_view source_name, std::string_view root_key = {},
                                  const std::filesystem::path& base_dir = {}) {
  KeyAudit audit{std::string(source_name)};
  Node node = section(root, source_name, root_key, base_dir);
  node.audit_into(&audit);
  T value{};
  node.read(value);
  return audit;
}

/// `audit_yaml` of a file, its relative paths resolving against its folder.
template <typename T>
[[nodiscard]] KeyAudit audit_file(const std::filesystem::path& path, std::string_view root_key = {}) {
  return audit_yaml<T>(parse_file(path), path.string(), root_key, folder_of(path));
}

// ------------------------------------------------- template implementation --

template <typename T, typename C>
void Node::read_member(std::string_view key, bool required, T& value, const C& constraint) {
  if (const Member* member = find(key)) {
    Node node = child(*member);
    if constexpr (detail::Bindable<T>) {
      node.read_value(value, constraint);  // its own keys are audited one by one
    } else {
      if (audit_ == nullptr) {
        node.read_value(value, constraint);
        return;
      }
      const T default_value = value;
      node.read_value(value, constraint);
      bool is_default = false;
      if constexpr (std::is_same_v<T, std::filesystem::path>) {
        is_default = node.is_default_path(default_value, value);
      } else if constexpr (detail::comparable<T>()) {
        is_default = default_value == value;
      } else {
        is_default = detail::value_text(default_value, constraint) == detail::value_text(value, constraint);
      }
      record_present(*member, required, is_default, detail::value_text(default_value, constraint),
                     node.written_text(value, constraint));
    }
    return;
  }
  if (required) fail_missing(key);
  if constexpr (detail::Bindable<T>) {
    // Bind an absent section to an empty mapping so its required keys still count.
    Node node = absent_child(key);
    node.read_value(value, constraint);
  } else if (audit_ != nullptr) {
    record_missing(key, detail::value_text(value, constraint));
  }
}

template <typename T, typename C>
void Node::read_value(T& value, const C& constraint) {
  constexpr bool kUnconstrained = std::is_same_v<C, detail::NoConstraint>;
  if constexpr (detail::IsOptional<T>::value) {
    if (yaml_.IsNull()) {
      value.reset();
      return;
    }
    typename T::value_type inner{};
    read_value(inner, constraint);
    value = std::move(inner);
  } else if constexpr (detail::IsVector<T>::value) {
    const std::size_t size = sequence_size();
    T result;
    result.reserve(size);
    for (std::size_t i = 0; i < size; ++i) {
      typename T::value_type item{};
      element(i).read_value(item, constraint);
      result.push_back(std::move(item));
    }
    value = std::move(result);
  } else if constexpr (detail::IsArray<T>::value) {
    const std::size_t size = sequence_size();
    if (size != std::tuple_size_v<T>) {
      fail("expected a sequence of " + std::to_string(std::tuple_size_v<T>) + " elements, got " + std::to_string(size));
    }
    for (std::size_t i = 0; i < size; ++i) element(i).read_value(value[i], constraint);
  } else if constexpr (detail::IsStringMap<T>::value) {
    require_mapping();
    T result;
    for (Member& member : members_) {
      member.used = true;
      typename T::mapped_type item{};
      Node node = child(member);
      node.audit_ = nullptr;  // a map value's default is the map's
      node.read_value(item, constraint);
      result.emplace(member.key, std::move(item));
    }
    value = std::move(result);
  } else if constexpr (std::is_same_v<T, bool>) {
    static_assert(kUnconstrained, "a bool takes no constraint");
    value = parse_bool();
  } else if constexpr (std::is_integral_v<T>) {
    read_integer(value, constraint);
  } else if constexpr (std::is_floating_point_v<T>) {
    read_floating(value, constraint);
  } else if constexpr (std::is_same_v<T, std::string>) {
    if constexpr (std::is_same_v<C, Choices>) {
      value = std::string(constraint.names()[choice_index(constraint.names())]);
    } else {
      static_assert(kUnconstrained, "a string takes Choices only");
      value = scalar_text();
    }
  } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
    static_assert(kUnconstrained || std::is_same_v<C, PathAsWritten>, "a path takes kAsWritten only");
    value = path_value(std::is_same_v<C, PathAsWritten>);
  } else if constexpr (std::is_enum_v<T>) {
    static_assert(std::is_same_v<C, EnumNames<T>>,
                  "an enum needs its spellings: n.optional(key, value, config::EnumNames<E>{...})");
    std::vector<std::string_view> names;
    names.reserve(constraint.names().size());
    for (const auto& entry : constraint.names()) names.push_back(entry.name);
    value = constraint.names()[choice_index(names)].value;
  } else if constexpr (detail::IsDuration<T>::value) {
    static_assert(kUnconstrained, "a duration takes no constraint");
    read_chrono(value);
  } else if constexpr (detail::Bindable<T>) {
    static_assert(kUnconstrained, "a struct takes no constraint");
    require_mapping();
    detail::call_bind(*this, value);
    check_no_unknown_keys();
  } else {
    static_assert(detail::kAlwaysFalse<T>, "unsupported config type: write `void bind(config::Node&, T&)` next to T");
  }
}

template <typename T, typename C>
void Node::read_integer(T& value, const C& constraint) const {
  using Limits = std::numeric_limits<T>;
  const detail::ParsedInteger p = parse_integer();
  if (detail::less(p, Limits::min()) || detail::greater(p, Limits::max())) {
    fail_out_of_range(detail::range_text(Range<T>{Limits::min(), Limits::max()}));
  }
  if constexpr (!std::is_same_v<C, detail::NoConstraint>) {
    static_assert(std::is_integral_v<decltype(constraint.min)>,
                  "an integer needs an integer Range, e.g. config::Range{0, 10}");
    const bool below =
        detail::less(p, constraint.min) || (constraint.min_exclusive && detail::equal(p, constraint.min));
    const bool above =
        detail::greater(p, constraint.max) || (constraint.max_exclusive && detail::equal(p, constraint.max));
    if (below || above) fail_out_of_range(detail::range_text(constraint));
  }
  value = p.negative ? static_cast<T>(-static_cast<std::int64_t>(p.magnitude - 1) - 1) : static_cast<T>(p.magnitude);
}

template <typename T, typename C>
void Node::read_floating(T& value, const C& constraint) const {
  const double v = parse_double();
  if (std::abs(v) > static_cast<double>(std::numeric_limits<T>::max())) {
    fail_out_of_range(detail::range_text(Range<T>{std::numeric_limits<T>::lowest(), std::numeric_limits<T>::max()}));
  }
  if constexpr (!std::is_same_v<C, detail::NoConstraint>) {
    const auto lo = static_cast<double>(constraint.min);
    const auto hi = static_cast<double>(constraint.max);
    const bool below = v < lo || (constraint.min_exclusive && v == lo);
    const bool above = v > hi || (constraint.max_exclusive && v == hi);
    if (below || above) fail_out_of_range(detail::range_text(constraint));
  }
  value = static_cast<T>(v);
}

template <typename D>
void Node::read_chrono(D& value) const {
  const std::chrono::nanoseconds ns{parse_duration_ns()};
  if constexpr (std::is_floating_point_v<typename D::rep>) {
    value = std::chrono::duration_cast<D>(ns);
  } else {
    // No silent truncation: "1500us" does not fit a field in milliseconds.
    const D converted = std::chrono::duration_cast<D>(ns);
    if (std::chrono::duration_cast<std::chrono::nanoseconds>(converted) != ns) {
      fail("duration '" + scalar_text() + "' is not a whole number of " +
           detail::number_text(static_cast<double>(D::period::num) / D::period::den) + " s units");
    }
    value = converted;
  }
}

namespace detail {
template <typename R>
std::string range_requirement(const Range<R>& r) {
  bool no_min = false;
  bool no_max = false;
  if constexpr (std::numeric_limits<R>::has_infinity) {
    no_min = std::isinf(r.min) && r.min < 0;
    no_max = std::isinf(r.max) && r.max > 0;
  } else {
    no_min = r.min == std::numeric_limits<R>::lowest();
    no_max = r.max == std::numeric_limits<R>::max();
  }
  if (no_max && !no_min) return std::string(r.min_exclusive ? "> " : ">= ") + number_text(r.min);
  if (no_min && !no_max) return std::string(r.max_exclusive ? "< " : "<= ") + number_text(r.max);
  return "in " + range_text(r);
}
}  // namespace detail

template <typename T, typename R>
void require_in(Problems& out, std::string_view key, T value, const Range<R>& range) {
  bool ok = false;
  if constexpr (std::is_floating_point_v<T> || std::is_floating_point_v<R>) {
    const auto v = static_cast<double>(value);
    const auto lo = static_cast<double>(range.min);
    const auto hi = static_cast<double>(range.max);
    ok = (range.min_exclusive ? v > lo : v >= lo) && (range.max_exclusive ? v < hi : v <= hi);
  } else {
    ok = (range.min_exclusive ? std::cmp_greater(value, range.min) : std::cmp_greater_equal(value, range.min)) &&
         (range.max_exclusive ? std::cmp_less(value, range.max) : std::cmp_less_equal(value, range.max));
  }
  if (!ok) {
    require(out, false, key,
            "must be " + detail::range_requirement(range) + " (got " + detail::number_text(value) + ")");
  }
}

}  // namespace cooptraj::config
