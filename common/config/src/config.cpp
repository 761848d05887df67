#include "cooptraj/config/config.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>
#include <system_error>

#include <yaml-cpp/eventhandler.h>

namespace cooptraj::config {
namespace {

/// "file:line:col" (1-based) or just "file" when the node has no position
/// (an empty document, or a value set by an override).
std::string where(std::string_view source, const YAML::Mark& mark) {
  std::string out(source);
  if (!mark.is_null()) {
    out += ':' + std::to_string(mark.line + 1) + ':' + std::to_string(mark.column + 1);
  }
  return out;
}

/// True for a value a command-line override (--set) put there: it has no position in the file.
bool from_override(const YAML::Node& yaml) { return yaml.IsDefined() && !yaml.IsNull() && yaml.Mark().is_null(); }

YAML::Mark value_mark(const YAML::Node& yaml, const YAML::Mark& anchor) {
  // An override's value is not on any line of the file: no position (not the key's line it replaced).
  if (from_override(yaml)) return YAML::Mark::null_mark();
  // A missing value ("key:") is positioned at the next token; point at the key.
  if (yaml.IsNull() || yaml.Mark().is_null()) return anchor;
  return yaml.Mark();
}

/// " (--set)" after the key path of a value set on the command line.
const char* override_note(const YAML::Node& yaml) { return from_override(yaml) ? " (--set)" : ""; }

bool is_quoted(const YAML::Node& yaml) { return yaml.Tag() == "!"; }

std::string shorten(const std::string& text) {
  constexpr std::size_t kMax = 60;
  return text.size() <= kMax ? text : text.substr(0, kMax) + "...";
}

/// What a value looks like, for "expected X, got Y".
std::string describe(const YAML::Node& yaml) {
  switch (yaml.Type()) {
    case YAML::NodeType::Scalar:
      if (is_quoted(yaml)) return "the quoted string \"" + shorten(yaml.Scalar()) + "\"";
      return "'" + shorten(yaml.Scalar()) + "'";
    case YAML::NodeType::Sequence: return "a sequence";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined: break;
  }
  return "no value";
}

std::string join(const std::vector<std::string_view>& names) {
  std::string out;
  for (const auto name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + cost});
      diagonal = above;
    }
  }
  return row[b.size()];
}

/// " (did you mean 'vendor'?)" for a near miss, else "".
std::string suggestion(std::string_view wrong, const std::vector<std::string_view>& names) {
  std::string_view best;
  std::size_t best_distance = 3;  // suggest only close misses
  for (const auto name : names) {
    const std::size_t d = edit_distance(wrong, name);
    if (d < best_distance && d < name.size()) {
      best = name;
      best_distance = d;
    }
  }
  return best.empty() ? std::string() : " (did you mean '" + std::string(best) + "'?)";
}

/// Rebuilds `yaml` without source positions: an override's value came from
/// the command line, not from a line of the file.
YAML::Node without_marks(const YAML::Node& yaml) {
  switch (yaml.Type()) {
    case YAML::NodeType::Scalar: {
      YAML::Node out(yaml.Scalar());
      out.SetTag(yaml.Tag());
      return out;
    }
    case YAML::NodeType::Sequence: {
      YAML::Node out(YAML::NodeType::Sequence);
      for (const auto& item : yaml) out.push_back(without_marks(item));
      return out;
    }
    case YAML::NodeType::Map: {
      YAML::Node out(YAML::NodeType::Map);
      for (const auto& item : yaml) out[item.first.Scalar()] = without_marks(item.second);
      return out;
    }
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined: break;
  }
  return YAML::Node(YAML::NodeType::Null);
}

/// One step of an override path: a mapping key, or an index into a sequence.
struct PathStep {
  std::string key;
  std::optional<std::size_t> index;
};

bool is_key_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-'; }

/// "lidars[1].extrinsics.x" -> {lidars}{[1]}{extrinsics}{x}; nullopt on bad syntax.
std::optional<std::vector<PathStep>> parse_path(std::string_view path) {
  std::vector<PathStep> steps;
  std::size_t i = 0;
  while (true) {
    const std::size_t start = i;
    while (i < path.size() && is_key_char(path[i])) ++i;
    if (i == start) return std::nullopt;
    steps.push_back({std::string(path.substr(start, i - start)), std::nullopt});
    while (i < path.size() && path[i] == '[') {
      const std::size_t digits = ++i;
      while (i < path.size() && std::isdigit(static_cast<unsigned char>(path[i])) != 0) ++i;
      if (i == digits || i >= path.size() || path[i] != ']') return std::nullopt;
      std::size_t index = 0;
      const auto [ptr, ec] = std::from_chars(path.data() + digits, path.data() + i, index);
      if (ec != std::errc()) return std::nullopt;
      steps.push_back({std::string(), index});
      ++i;
    }
    if (i == path.size()) return steps;
    if (path[i] != '.') return std::nullopt;
    ++i;
  }
}

[[noreturn]] void fail_override(const std::string& text, const std::string& why) {
  throw ConfigError("command-line override '" + text + "': " + why);
}

void apply_override(YAML::Node& root, const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) fail_override(text, "expected KEY=VALUE, e.g. dds.domain_id=3");
  const std::string_view key = std::string_view(text).substr(0, eq);
  const std::string value_text = text.substr(eq + 1);
  const auto steps = parse_path(key);
  if (!steps) fail_override(text, "'" + std::string(key) + "' is not a key path such as a.b or a[0].b");
  if (value_text.empty()) fail_override(text, "no value after '=' (write KEY=\"\" for an empty string)");

  YAML::Node value;
  try {
    value = without_marks(YAML::Load(value_text));
  } catch (const YAML::Exception& e) {
    fail_override(text, "value is not valid YAML: " + e.msg);
  }

  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node current = root;  // shares the tree; reset() moves along it
  std::string walked;
  for (std::size_t i = 0; i < steps->size(); ++i) {
    const PathStep& step = (*steps)[i];
    const bool last = i + 1 == steps->size();
    const std::string here = walked.empty() ? std::string("the document root") : "'" + walked + "'";
    if (step.index) {
      if (!current.IsSequence()) fail_override(text, here + " is not a sequence");
      if (*step.index >= current.size()) {
        fail_override(text, "index " + std::to_string(*step.index) + " is out of range: " + here + " has " +
                                std::to_string(current.size()) + " elements");
      }
      walked += '[' + std::to_string(*step.index) + ']';
      if (last) {
        current[*step.index] = value;
      } else {
        YAML::Node next = current[*step.index];
        current.reset(next);
      }
    } else {
      if (!current.IsMap() && !current.IsNull()) fail_override(text, here + " is not a mapping");
      walked += (walked.empty() ? "" : ".") + step.key;
      if (last) {
        current[step.key] = value;
      } else {
        YAML::Node next = current[step.key];
        if (!next.IsDefined()) next = YAML::Node(YAML::NodeType::Map);
        current.reset(next);
      }
    }
  }
}

/// Value of key `key` in mapping `map`, looked up without creating anything.
std::optional<std::pair<YAML::Node, YAML::Mark>> lookup(const YAML::Node& map, std::string_view key) {
  if (!map.IsMap()) return std::nullopt;
  for (const auto& item : map) {
    if (item.first.IsScalar() && item.first.Scalar() == key) {
      return std::make_pair(item.second, item.first.Mark());
    }
  }
  return std::nullopt;
}

}  // namespace

namespace detail {

std::string number_text(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::array<char, 64> buffer{};
  const auto [ptr, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  if (ec != std::errc()) return "?";
  return std::string(buffer.data(), ptr);
}

std::string duration_text(DurationNs ns) {
  struct Unit {
    std::string_view name;
    DurationNs ns;
  };
  static constexpr std::array<Unit, 5> kUnits = {
      {{"h", 3'600'000'000'000}, {"min", 60'000'000'000}, {"s", 1'000'000'000}, {"ms", 1'000'000}, {"us", 1'000}}};
  if (ns == 0) return "0s";
  for (const Unit& unit : kUnits) {
    if (ns % unit.ns == 0) return std::to_string(ns / unit.ns) + std::string(unit.name);
  }
  return std::to_string(ns) + "ns";
}

std::string string_text(std::string_view text) {
  // Plain when YAML reads it back as the same string; else double-quoted.
  const bool plain =
      !text.empty() && std::isspace(static_cast<unsigned char>(text.front())) == 0 &&
      std::isspace(static_cast<unsigned char>(text.back())) == 0 &&
      std::string_view("-?:,[]{}#&*!|>'\"%@`~").find(text.front()) == std::string_view::npos &&
      text.find(": ") == std::string_view::npos && text.find(" #") == std::string_view::npos &&
      text != "true" && text != "false" && text != "null" &&
      std::isdigit(static_cast<unsigned char>(text.front())) == 0 && text.front() != '.';
  if (plain) return std::string(text);
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + '"';
}

std::string float_text(float value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::array<char, 64> buffer{};
  const auto [ptr, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  if (ec != std::errc()) return "?";
  return std::string(buffer.data(), ptr);
}

}  // namespace detail

// ---------------------------------------------------------------- KeyAudit --

void KeyAudit::record(KeyUse use) {
  const auto same = [&](const KeyUse& k) { return k.key == use.key; };
  if (std::none_of(keys_.begin(), keys_.end(), same)) keys_.push_back(std::move(use));
}

std::vector<std::string> KeyAudit::problems(const std::map<std::string, std::string>& chosen) const {
  std::vector<std::string> out;
  for (const KeyUse& k : keys_) {
    const auto choice = chosen.find(k.key);
    if (choice != chosen.end()) {
      if (!k.present) {
        out.push_back(k.where + ": missing key '" + k.key + "' (chosen: " + choice->second + ")");
      } else if (k.value_text != choice->second) {
        out.push_back(k.where + ": " + k.key + ": " + k.value_text + " is not the chosen " + choice->second);
      } else if (k.is_default) {
        out.push_back(k.where + ": " + k.key + ": " + k.value_text + " is the default now: no longer a choice");
      }
    } else if (!k.present && !k.required) {
      out.push_back(k.where + ": missing key '" + k.key + "' (default: " + k.default_text + ")");
    } else if (k.present && !k.required && !k.is_default) {
      out.push_back(k.where + ": " + k.key + ": " + k.value_text + " is not the default " + k.default_text);
    }
  }
  for (const auto& [key, value] : chosen) {
    // `name`, not the binding itself: clang before 16 cannot capture a structured binding (fuzz_config).
    if (std::none_of(keys_.begin(), keys_.end(), [&name = key](const KeyUse& k) { return k.key == name; })) {
      out.push_back(source_ + ": " + key + ": chosen as " + value + ", but no binding asks for it");
    }
  }
  return out;
}

// -------------------------------------------------------------------- Node --

Node::Node(const YAML::Node& yaml, std::string source, std::string path)
    : Node(yaml, std::move(source), std::move(path), YAML::Mark::null_mark(), {}) {}

Node::Node(const YAML::Node& yaml, std::string source, std::string path, YAML::Mark anchor,
           std::filesystem::path base_dir)
    : yaml_(yaml),
      source_(std::move(source)),
      path_(std::move(path)),
      mark_(value_mark(yaml_, anchor)),
      anchor_(anchor.is_null() ? mark_ : anchor),
      base_dir_(std::move(base_dir)) {
  if (!yaml_.IsMap()) return;
  for (const auto& item : yaml_) {
    const YAML::Node& key = item.first;
    if (!key.IsScalar()) {
      throw ConfigError(where(source_, key.Mark()) + ": " + (path_.empty() ? "top level" : path_) +
                        ": mapping keys must be plain strings");
    }
    const auto previous =
        std::find_if(members_.begin(), members_.end(), [&](const Member& m) { return m.key == key.Scalar(); });
    if (previous != members_.end()) {
      throw ConfigError(where(source_, key.Mark()) + ": duplicate key '" + key_path(key.Scalar()) + "'" +
                        (previous->key_mark.is_null()
                             ? std::string()
                             : " (first at line " + std::to_string(previous->key_mark.line + 1) + ")"));
    }
    members_.push_back({key.Scalar(), key.Mark(), item.second, false});
  }
}

bool Node::has(std::string_view key) { return find(key) != nullptr; }

Node::Member* Node::find(std::string_view key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.emplace_back(key);
  for (Member& member : members_) {
    if (member.key == key) {
      member.used = true;
      return &member;
    }
  }
  return nullptr;
}

Node Node::child(const Member& member) const {
  Node node(member.value, source_, key_path(member.key), member.key_mark, base_dir_);
  node.audit_ = audit_;
  return node;
}

Node Node::absent_child(std::string_view key) const {
  Node node(YAML::Node(), source_, key_path(key), anchor_, base_dir_);
  node.audit_ = audit_;
  return node;
}

void Node::record_present(const Member& member, bool required, bool is_default, std::string default_text,
                          std::string value_text) const {
  if (audit_ == nullptr) return;
  audit_->record({key_path(member.key), location(member.key_mark), required, true, is_default,
                  std::move(default_text), std::move(value_text)});
}

void Node::record_missing(std::string_view key, std::string default_text) const {
  if (audit_ == nullptr) return;
  audit_->record({key_path(key), location(anchor_), false, false, true, std::move(default_text), {}});
}

bool Node::is_default_path(const std::filesystem::path& default_value, const std::filesystem::path& read) const {
  if (read == default_value || (yaml_.IsScalar() && std::filesystem::path(yaml_.Scalar()) == default_value)) {
    return true;
  }
  // A default that is itself resolved (e.g. "the config file's folder", written ".").
  return !default_value.empty() && read.is_absolute() && read.lexically_relative(default_value) == ".";
}

Node Node::element(std::size_t index) const {
  const YAML::Node item = yaml_[index];
  // An element has no key: anchor "missing key" errors at the element itself.
  return Node(item, source_, path_ + '[' + std::to_string(index) + ']', value_mark(item, mark_), base_dir_);
}

std::string Node::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + '.' + std::string(key);
}

std::string Node::location(const YAML::Mark& mark) const { return where(source_, mark); }

void Node::fail(std::string_view message) const {
  throw ConfigError(location(mark_) + ": " + (path_.empty() ? std::string("top level") : path_) +
                    override_note(yaml_) + ": " + std::string(message));
}

void Node::fail(std::string_view key, std::string_view message) const {
  YAML::Mark mark = anchor_;
  const char* note = "";
  for (const Member& member : members_) {
    if (member.key != key) continue;
    mark = value_mark(member.value, member.key_mark);
    note = override_note(member.value);
  }
  throw ConfigError(location(mark) + ": " + key_path(key) + note + ": " + std::string(message));
}

void Node::check(const Problems& problems) const {
  if (problems.empty()) return;
  const Problem& first = problems.front();
  if (first.key.empty()) fail(first.message);
  // Walk the dotted key down the mappings the source has; report at the deepest one found.
  YAML::Mark mark = mark_;
  YAML::Node at = yaml_;
  std::string_view rest = first.key;
  while (!rest.empty()) {
    const std::size_t dot = rest.find('.');
    const std::string_view step = rest.substr(0, dot);
    const auto found = lookup(at, step);
    if (!found) break;
    at = found->first;
    mark = value_mark(at, found->second);
    rest = dot == std::string_view::npos ? std::string_view{} : rest.substr(dot + 1);
  }
  throw ConfigError(location(mark) + ": " + key_path(first.key) + ": " + first.message);
}

void throw_if_problems(std::string_view what, const Problems& problems) {
  if (problems.empty()) return;
  const Problem& first = problems.front();
  throw ConfigError(std::string(what) + ": " + (first.key.empty() ? std::string() : first.key + ": ") + first.message);
}

void require_duration_in(Problems& out, std::string_view key, DurationNs value_ns, const Range<DurationNs>& range) {
  const bool ok = (range.min_exclusive ? value_ns > range.min : value_ns >= range.min) &&
                  (range.max_exclusive ? value_ns < range.max : value_ns <= range.max);
  if (ok) return;
  const bool no_min = range.min == std::numeric_limits<DurationNs>::lowest();
  const bool no_max = range.max == std::numeric_limits<DurationNs>::max();
  const auto text = [](DurationNs ns) { return ns < 0 ? "-" + detail::duration_text(-ns) : detail::duration_text(ns); };
  std::string requirement;
  if (no_max && !no_min) {
    requirement = (range.min_exclusive ? "> " : ">= ") + text(range.min);
  } else if (no_min && !no_max) {
    requirement = (range.max_exclusive ? "< " : "<= ") + text(range.max);
  } else {
    requirement = std::string("in ") + (range.min_exclusive ? "(" : "[") + text(range.min) + ", " + text(range.max) +
                  (range.max_exclusive ? ")" : "]");
  }
  require(out, false, key, "must be " + requirement + " (got " + text(value_ns) + ")");
}

void add_problems(Problems& out, std::string_view prefix, Problems inner) {
  for (Problem& p : inner) {
    p.key = p.key.empty() ? std::string(prefix) : std::string(prefix) + '.' + p.key;
    out.push_back(std::move(p));
  }
}

void Node::fail_missing(std::string_view key) const {
  throw ConfigError(location(anchor_) + ": missing required key '" + key_path(key) + "'");
}

void Node::fail_expected(std::string_view what) const {
  fail("expected " + std::string(what) + ", got " + describe(yaml_));
}

void Node::fail_out_of_range(const std::string& range) const { fail(yaml_.Scalar() + " is out of range " + range); }

void Node::check_no_unknown_keys() const {
  const auto unknown = std::find_if(members_.begin(), members_.end(), [](const Member& m) { return !m.used; });
  if (unknown == members_.end()) return;
  const auto more = std::count_if(std::next(unknown), members_.end(), [](const Member& m) { return !m.used; });
  const std::vector<std::string_view> known(known_.begin(), known_.end());
  std::string message =
      location(unknown->key_mark) + ": unknown key '" + key_path(unknown->key) + "'" + suggestion(unknown->key, known);
  message += known.empty() ? "; this section takes no keys" : "; valid keys here: " + join(known);
  if (more > 0) message += " (and " + std::to_string(more) + " more unknown)";
  throw ConfigError(message);
}

void Node::require_mapping() const {
  if (!yaml_.IsMap() && !yaml_.IsNull()) fail_expected("a mapping");
}

std::size_t Node::sequence_size() const {
  if (yaml_.IsNull()) return 0;
  if (!yaml_.IsSequence()) fail_expected("a sequence");
  return yaml_.size();
}

bool Node::parse_bool() const {
  if (yaml_.IsScalar() && !is_quoted(yaml_)) {
    const std::string& s = yaml_.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
  }
  fail_expected("true or false");
}

detail::ParsedInteger Node::parse_integer() const {
  if (!yaml_.IsScalar() || is_quoted(yaml_)) fail_expected("an integer");
  std::string_view s = yaml_.Scalar();
  detail::ParsedInteger p;
  if (!s.empty() && (s.front() == '+' || s.front() == '-')) {
    p.negative = s.front() == '-';
    s.remove_prefix(1);
  }
  int base = 10;
  if (s.starts_with("0x") || s.starts_with("0X")) {
    base = 16;
    s.remove_prefix(2);
  } else if (s.starts_with("0o")) {
    base = 8;
    s.remove_prefix(2);
  }
  // from_chars would accept a second sign; YAML integers have digits only.
  if (s.empty() || std::isxdigit(static_cast<unsigned char>(s.front())) == 0) {
    fail_expected("an integer");
  }
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), p.magnitude, base);
  if (ec == std::errc::result_out_of_range) fail_out_of_range("of 64-bit integers");
  if (ec != std::errc() || ptr != s.data() + s.size()) fail_expected("an integer");
  if (p.negative && p.magnitude > (std::uint64_t{1} << 63U)) fail_out_of_range("of 64-bit integers");
  if (p.magnitude == 0) p.negative = false;  // "-0"
  return p;
}

double Node::parse_double() const {
  if (!yaml_.IsScalar() || is_quoted(yaml_)) fail_expected("a number");
  std::string_view s = yaml_.Scalar();
  std::string_view digits = s;
  if (digits.starts_with('+')) digits.remove_prefix(1);
  std::string_view special = digits.starts_with('-') ? digits.substr(1) : digits;
  static constexpr std::array<std::string_view, 6> kSpecial = {".inf", ".Inf", ".INF", ".nan", ".NaN", ".NAN"};
  if (std::find(kSpecial.begin(), kSpecial.end(), special) != kSpecial.end()) {
    fail_expected("a finite number");
  }
  if (digits.empty() || digits.starts_with('+')) fail_expected("a number");
  double value = 0.0;
  const auto [ptr, ec] =
      std::from_chars(digits.data(), digits.data() + digits.size(), value, std::chars_format::general);
  if (ec == std::errc::result_out_of_range) fail_out_of_range("of double");
  if (ec != std::errc() || ptr != digits.data() + digits.size()) fail_expected("a number");
  if (!std::isfinite(value)) fail_expected("a finite number");
  return value;
}

const std::string& Node::scalar_text() const {
  if (!yaml_.IsScalar()) fail_expected("a string");
  return yaml_.Scalar();
}

DurationNs Node::parse_duration_ns() const {
  constexpr std::string_view kExpected = "a duration with a unit (ns, us, ms, s, min, h), e.g. '250ms'";
  if (!yaml_.IsScalar()) fail_expected(kExpected);
  std::string_view s = yaml_.Scalar();
  bool negative = false;
  if (!s.empty() && (s.front() == '+' || s.front() == '-')) {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  const auto count_digits = [&](std::size_t from) {
    std::size_t i = from;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])) != 0) ++i;
    return i - from;
  };
  const std::size_t whole_len = count_digits(0);
  std::string_view whole = s.substr(0, whole_len);
  std::string_view fraction;
  std::size_t pos = whole_len;
  if (pos < s.size() && s[pos] == '.') {
    const std::size_t fraction_len = count_digits(pos + 1);
    fraction = s.substr(pos + 1, fraction_len);
    pos += 1 + fraction_len;
  }
  if (whole.empty() && fraction.empty()) fail_expected(kExpected);
  while (pos < s.size() && s[pos] == ' ') ++pos;
  const std::string_view unit = s.substr(pos);

  struct Unit {
    std::string_view name;
    std::uint64_t ns;
  };
  static constexpr std::array<Unit, 6> kUnits = {{{"ns", 1},
                                                  {"us", 1'000},
                                                  {"ms", 1'000'000},
                                                  {"s", 1'000'000'000},
                                                  {"min", 60'000'000'000},
                                                  {"h", 3'600'000'000'000}}};
  const auto zero = [](std::string_view digits) {
    return std::all_of(digits.begin(), digits.end(), [](char c) { return c == '0'; });
  };
  if (unit.empty()) {
    if (zero(whole) && zero(fraction)) return 0;
    fail("duration '" + yaml_.Scalar() + "' needs a unit: ns, us, ms, s, min or h");
  }
  const auto found = std::find_if(kUnits.begin(), kUnits.end(), [&](const Unit& u) { return u.name == unit; });
  if (found == kUnits.end()) fail_expected(kExpected);

  // Exact integer arithmetic: "0.1s" is exactly 100000000 ns.
  const auto out_of_range = [&] { fail("duration '" + yaml_.Scalar() + "' is out of range"); };
  std::uint64_t whole_value = 0;
  if (!whole.empty()) {
    const auto [ptr, ec] = std::from_chars(whole.data(), whole.data() + whole.size(), whole_value);
    if (ec != std::errc()) out_of_range();
  }
  std::uint64_t total = 0;
  if (__builtin_mul_overflow(whole_value, found->ns, &total)) out_of_range();
  while (!fraction.empty() && fraction.back() == '0') fraction.remove_suffix(1);
  if (!fraction.empty()) {
    if (fraction.size() > 18) fail("duration '" + yaml_.Scalar() + "' is not a whole number of ns");
    std::uint64_t fraction_value = 0;
    std::from_chars(fraction.data(), fraction.data() + fraction.size(), fraction_value);
    std::uint64_t scale = 1;
    for (std::size_t i = 0; i < fraction.size(); ++i) scale *= 10;
    const std::uint64_t g = std::gcd(found->ns, scale);
    if (fraction_value % (scale / g) != 0) {
      fail("duration '" + yaml_.Scalar() + "' is not a whole number of ns");
    }
    std::uint64_t part = 0;
    if (__builtin_mul_overflow(fraction_value / (scale / g), found->ns / g, &part) ||
        __builtin_add_overflow(total, part, &total)) {
      out_of_range();
    }
  }
  const std::uint64_t limit = negative ? (std::uint64_t{1} << 63U) : (std::uint64_t{1} << 63U) - 1;
  if (total > limit) out_of_range();
  if (!negative) return static_cast<DurationNs>(total);
  return total == 0 ? 0 : -static_cast<DurationNs>(total - 1) - 1;
}

std::size_t Node::choice_index(const std::vector<std::string_view>& names) const {
  if (!yaml_.IsScalar()) fail_expected("one of: " + join(names));
  const std::string& text = yaml_.Scalar();
  const auto it = std::find(names.begin(), names.end(), text);
  if (it == names.end()) {
    fail("'" + shorten(text) + "' is not one of: " + join(names) + suggestion(text, names));
  }
  return static_cast<std::size_t>(it - names.begin());
}

void Node::required_duration(std::string_view key, DurationNs& value_ns) {
  const Member* member = find(key);
  if (member == nullptr) fail_missing(key);
  value_ns = child(*member).parse_duration_ns();
  record_present(*member, true, true, {}, member->value.Scalar());
}

void Node::optional_duration(std::string_view key, DurationNs& value_ns) {
  const DurationNs default_ns = value_ns;
  if (const Member* member = find(key)) {
    value_ns = child(*member).parse_duration_ns();
    record_present(*member, false, value_ns == default_ns, detail::duration_text(default_ns),
                   member->value.Scalar());
  } else {
    record_missing(key, detail::duration_text(default_ns));
  }
}

std::filesystem::path Node::path_value(bool as_written) const {
  std::filesystem::path p(scalar_text());
  // An override (--set) has no mark: it is relative to the working directory, where it was typed.
  const bool from_file = !yaml_.Mark().is_null();
  return as_written || !from_file ? p : resolve_path(base_dir_, p);
}

std::filesystem::path resolve_path(const std::filesystem::path& base_dir, const std::filesystem::path& path) {
  if (path.empty() || path.is_absolute() || base_dir.empty()) return path;
  return (base_dir / path).lexically_normal();
}

// ----------------------------------------------------------------- loading --

namespace {

/// Counts the documents of a YAML text and notes one that starts where the one before did.
class DocumentCounter final : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override {
    stuck = documents > 0 && mark.pos == start.pos;
    start = mark;
    ++documents;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}

  std::size_t documents = 0;
  bool stuck = false;  ///< the last document started where the one before did
  YAML::Mark start;    ///< of the last document
};

}  // namespace

YAML::Node parse_string(std::string_view yaml, std::string_view source_name) {
  std::vector<YAML::Node> documents;
  try {
    // At a stray ',' outside a flow collection, yaml-cpp 0.7 reads an empty document at that
    // place again and again, and YAML::LoadAll collects them until memory runs out (found by
    // fuzz_config). So the documents are counted first, stopping at one that does not move on.
    std::istringstream in{std::string(yaml)};
    YAML::Parser parser(in);
    DocumentCounter counter;
    while (!counter.stuck && parser.HandleNextDocument(counter)) {
    }
    if (counter.stuck) {
      const auto at = static_cast<std::size_t>(std::max(counter.start.pos, 0));
      const std::string token = at < yaml.size() ? " at '" + std::string(1, yaml[at]) + "'" : "";
      throw ConfigError(where(source_name, counter.start) + ": YAML syntax error: the parser cannot go on" + token);
    }
    documents = YAML::LoadAll(std::string(yaml));
  } catch (const YAML::Exception& e) {
    throw ConfigError(where(source_name, e.mark) + ": YAML syntax error: " + e.msg);
  }
  if (documents.size() > 1) {
    throw ConfigError(std::string(source_name) + ": expected one YAML document, found " +
                      std::to_string(documents.size()));
  }
  return documents.empty() ? YAML::Node() : documents.front();
}

YAML::Node parse_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) {
    throw ConfigError("config file '" + name + "' does not exist");
  }
  if (std::filesystem::is_directory(status)) {
    throw ConfigError("config file '" + name + "' is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError("config file '" + name +
                      "' cannot be opened: " + std::error_code(errno, std::generic_category()).message());
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError("config file '" + name + "' cannot be read");
  return parse_string(text.str(), name);
}

void apply_overrides(YAML::Node& root, const std::vector<std::string>& overrides) {
  for (const std::string& text : overrides) apply_override(root, text);
}

std::filesystem::path folder_of(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  return (ec ? path : absolute).parent_path().lexically_normal();
}

Node section(const YAML::Node& root, std::string_view source_name, std::string_view root_key,
             const std::filesystem::path& base_dir) {
  std::string source(source_name);
  if (root_key.empty()) return Node(root, source, {}, YAML::Mark::null_mark(), base_dir);
  const auto steps = parse_path(root_key);
  if (!steps || std::any_of(steps->begin(), steps->end(), [](const PathStep& s) { return s.index.has_value(); })) {
    throw ConfigError(source + ": '" + std::string(root_key) + "' is not a section name such as a or a.b");
  }
  YAML::Node current = root;
  YAML::Mark mark = root.Mark();
  std::string walked;
  for (const PathStep& step : *steps) {
    walked += (walked.empty() ? "" : ".") + step.key;
    if (!current.IsMap() && !current.IsNull()) {
      throw ConfigError(where(source, value_mark(current, mark)) + ": expected a mapping holding section '" + walked +
                        "', got " + describe(current));
    }
    auto found = lookup(current, step.key);
    if (!found) throw ConfigError(where(source, mark) + ": missing section '" + walked + "'");
    current.reset(found->first);
    mark = found->second;
  }
  return Node(current, source, std::string(root_key), mark, base_dir);
}

}  // namespace cooptraj::config
