#include "cooptraj/edge/scripted_drive.hpp"

#include <charconv>
#include <cmath>
#include <optional>
#include <string>

#include "cooptraj/common/csv.hpp"
#include "cooptraj/common/text.hpp"

namespace cooptraj::edge {
namespace {

constexpr std::size_t kEgoFields = 10;
constexpr std::size_t kBoxFields = 12;
/// Drive times beyond this do not fit int64 nanoseconds once added to an epoch stamp [s].
constexpr double kMaxDriveTimeS = 1e9;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::optional<double> finite_number(std::string_view text) {
  double value = 0;
  return parse_csv_number(text, value) ? std::optional<double>(value) : std::nullopt;
}

class Parser {
 public:
  Parser(std::string_view source, ParseReport& report) : source_(source), report_(report) {}

  void line(std::string_view raw, std::size_t line_number) {
    std::string_view text = raw;
    if (const auto hash = text.find('#'); hash != std::string_view::npos) text = text.substr(0, hash);
    text = trim(text);
    if (text.empty()) return;
    ++report_.records;
    line_ = line_number;
    const std::vector<std::string> fields = split_csv(text);
    if (fields[0] == "ego") {
      ego(fields);
    } else if (fields[0] == "box") {
      box(fields);
    } else {
      skip("unknown record type '" + std::string(fields[0]) + "'");
    }
  }

  std::vector<ScriptedFrame> take() { return std::move(frames_); }

 private:
  bool numbers(const std::vector<std::string>& fields, std::size_t expected, std::size_t numeric_end,
               std::vector<double>& out) {
    if (fields.size() != expected) {
      skip(std::string(fields[0]) + " record has " + std::to_string(fields.size()) + " fields, expected " +
           std::to_string(expected));
      return false;
    }
    out.clear();
    for (std::size_t i = 1; i < numeric_end; ++i) {
      const auto v = finite_number(fields[i]);
      if (!v) {
        skip("field " + std::to_string(i + 1) + " '" + std::string(fields[i]) + "' is not a finite number");
        return false;
      }
      out.push_back(*v);
    }
    return true;
  }

  void ego(const std::vector<std::string>& fields) {
    // Any ego record closes the open frame: boxes after a bad one must not
    // join the previous frame.
    current_open_ = false;
    std::vector<double> v;
    if (!numbers(fields, kEgoFields, kEgoFields, v)) return;
    if (std::abs(v[0]) > kMaxDriveTimeS) {
      skip("time " + std::string(fields[1]) + " s is outside +-" + std::to_string(kMaxDriveTimeS) + " s");
      return;
    }
    const DurationNs t_ns = from_seconds(v[0]);
    if (!frames_.empty() && t_ns <= frames_.back().t_ns) {
      skip("time " + std::string(fields[1]) + " s does not increase");
      return;
    }
    if (std::abs(v[1]) > 90.0 || std::abs(v[2]) > 180.0) {
      skip("latitude/longitude out of range");
      return;
    }
    ScriptedFrame frame;
    frame.t_ns = t_ns;
    frame.ego = {v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8]};
    frames_.push_back(std::move(frame));
    current_open_ = true;
  }

  void box(const std::vector<std::string>& fields) {
    std::vector<double> v;
    if (!numbers(fields, kBoxFields, 10, v)) return;
    if (!current_open_ || frames_.empty() || from_seconds(v[0]) != frames_.back().t_ns) {
      skip("box at " + std::string(fields[1]) + " s has no ego record for its frame");
      return;
    }
    if (v[4] <= 0 || v[5] <= 0 || v[6] <= 0) {
      skip("box size must be positive");
      return;
    }
    if (v[8] < 0 || v[8] > 1) {
      skip("score must be in [0, 1]");
      return;
    }
    DetectedBox b;
    b.center_x = v[1];
    b.center_y = v[2];
    b.center_z = v[3];
    b.length = v[4];
    b.width = v[5];
    b.height = v[6];
    b.yaw = v[7];
    b.score = static_cast<float>(v[8]);
    if (!parse_object_class(fields[10], b.class_label)) {
      skip("unknown class '" + std::string(fields[10]) + "'");
      return;
    }
    unsigned points = 0;
    const auto* end = fields[11].data() + fields[11].size();
    if (auto [ptr, ec] = std::from_chars(fields[11].data(), end, points); ec != std::errc() || ptr != end) {
      skip("point count '" + std::string(fields[11]) + "' is not a non-negative integer");
      return;
    }
    b.point_count = points;
    frames_.back().boxes.push_back(b);
  }

  void skip(const std::string& reason) {
    ++report_.skipped;
    if (report_.problems.size() < ParseReport::kMaxProblems) {
      report_.problems.push_back(std::string(source_) + ":" + std::to_string(line_) + ": " + reason);
    }
  }

  std::string_view source_;
  ParseReport& report_;
  std::vector<ScriptedFrame> frames_;
  bool current_open_ = false;
  std::size_t line_ = 0;
};

}  // namespace

std::vector<ScriptedFrame> parse_scripted_drive(std::istream& in, std::string_view source_name,
                                                ParseReport& report) {
  Parser parser(source_name, report);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    if (number == 0) erase_utf8_bom(line);
    parser.line(line, ++number);
  }
  return parser.take();
}

}  // namespace cooptraj::edge
