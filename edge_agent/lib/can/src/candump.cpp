#include "cooptraj/can/candump.hpp"
#include "cooptraj/common/text.hpp"

#include <cstdio>
#include <limits>
#include <string>

namespace cooptraj::can {
namespace {

/// 0..15 for a hex digit, -1 otherwise.
int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool is_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

Status invalid(std::string message) { return {StatusCode::kInvalidArgument, std::move(message)}; }
Status truncated(std::string message) { return {StatusCode::kTruncated, std::move(message)}; }

/// "(sec.frac)" -> ns. `text` starts at '('.
Status parse_stamp(std::string_view text, TimestampNs& stamp_ns) {
  if (text.size() < 2 || text.front() != '(') return invalid("expected '(' before the timestamp");
  if (text.back() != ')') return invalid("expected ')' after the timestamp");
  const std::string_view body = text.substr(1, text.size() - 2);
  const std::size_t dot = body.find('.');
  if (dot == std::string_view::npos) return invalid("timestamp has no '.'");
  const std::string_view sec = body.substr(0, dot);
  const std::string_view frac = body.substr(dot + 1);
  if (sec.empty() || sec.size() > 10) return invalid("timestamp seconds must have 1..10 digits");
  if (frac.empty() || frac.size() > 9) return invalid("timestamp fraction must have 1..9 digits");
  std::int64_t s = 0;
  for (const char c : sec) {
    if (c < '0' || c > '9') return invalid("timestamp seconds are not decimal");
    s = s * 10 + (c - '0');
  }
  // int64 ns reach 2262-04-11; later stamps cannot be represented.
  if (s >= std::numeric_limits<TimestampNs>::max() / kNsPerSecond)
    return {StatusCode::kOutOfRange, "timestamp after 2262"};
  std::int64_t f = 0;
  for (const char c : frac) {
    if (c < '0' || c > '9') return invalid("timestamp fraction is not decimal");
    f = f * 10 + (c - '0');
  }
  for (std::size_t i = frac.size(); i < 9; ++i) f *= 10;
  stamp_ns = s * kNsPerSecond + f;
  return Status::ok();
}

/// Hex byte pairs of `text` (optional '.' between bytes) into `frame.data`.
Status parse_payload(std::string_view text, std::size_t max_len, CanFrame& frame) {
  std::size_t len = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] == '.') {
      ++i;
      continue;
    }
    if (i + 1 >= text.size()) return invalid("payload has an odd number of hex digits");
    const int hi = hex_value(text[i]);
    const int lo = hex_value(text[i + 1]);
    if (hi < 0 || lo < 0) return invalid("payload is not hex");
    if (len >= max_len) {
      return {StatusCode::kOutOfRange, "payload longer than " + std::to_string(max_len) + " bytes"};
    }
    frame.data[len++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  frame.len = static_cast<std::uint8_t>(len);
  return Status::ok();
}

Status parse_frame_text(std::string_view text, CanFrame& frame) {
  const std::size_t hash = text.find('#');
  if (hash == std::string_view::npos) return invalid("frame has no '#'");
  const std::string_view id_text = text.substr(0, hash);
  if (id_text.size() != 3 && id_text.size() != 8) {
    return invalid("CAN id must have 3 (standard) or 8 (extended) hex digits, got " + std::to_string(id_text.size()));
  }
  std::uint32_t id = 0;
  for (const char c : id_text) {
    const int v = hex_value(c);
    if (v < 0) return invalid("CAN id is not hex");
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  if (id_text.size() == 3) {
    if (id > kMaxStandardId) return invalid("standard CAN id above 0x7FF");
    frame.id = id;
  } else if (id > kMaxExtendedId) {
    constexpr std::uint32_t kErrFlag = 0x20000000U;
    if ((id & ~(kErrFlag | kMaxExtendedId)) != 0) return invalid("CAN id has bits above the error flag");
    frame.error = true;
    frame.extended = false;
    frame.id = id & kMaxExtendedId;
  } else {
    frame.extended = true;
    frame.id = id;
  }
  std::string_view rest = text.substr(hash + 1);
  if (!rest.empty() && (rest.front() == 'R' || rest.front() == 'r')) {
    if (frame.error) return invalid("error frame marked remote");
    frame.remote = true;
    rest.remove_prefix(1);
    if (rest.size() > 1) return invalid("remote frame has trailing data");
    if (rest.size() == 1) {
      if (rest[0] < '0' || rest[0] > '8') return invalid("remote frame DLC must be 0..8");
      frame.len = static_cast<std::uint8_t>(rest[0] - '0');
    }
    return Status::ok();
  }
  if (!rest.empty() && rest.front() == '#') {
    if (frame.error) return invalid("error frame marked CAN FD");
    rest.remove_prefix(1);
    if (rest.empty()) return truncated("CAN FD frame has no flags nibble");
    const int flags = hex_value(rest.front());
    if (flags < 0) return invalid("CAN FD flags nibble is not hex");
    frame.fd = true;
    frame.fd_flags = static_cast<std::uint8_t>(flags);
    rest.remove_prefix(1);
    if (Status s = parse_payload(rest, kMaxFdLen, frame); !s) return s;
    if (!is_valid_fd_len(frame.len)) {
      return invalid("CAN FD payload of " + std::to_string(frame.len) + " bytes is not a valid FD length");
    }
    return Status::ok();
  }
  // Classic: an optional "_<dlc>" suffix carries a raw DLC 9..15 of an 8-byte frame.
  if (const std::size_t underscore = rest.find('_'); underscore != std::string_view::npos) {
    const std::string_view dlc = rest.substr(underscore + 1);
    if (dlc.size() != 1 || hex_value(dlc[0]) < 9) return invalid("raw DLC suffix must be _9.._F");
    rest = rest.substr(0, underscore);
  }
  return parse_payload(rest, kMaxClassicLen, frame);
}

}  // namespace

Result<CanFrame> parse_candump_line(std::string_view line) {
  while (!line.empty() && is_space(line.back())) line.remove_suffix(1);
  while (!line.empty() && is_space(line.front())) line.remove_prefix(1);
  if (line.empty()) return truncated("empty line");
  // Three fields separated by blanks, plus an optional direction flag (R / T).
  std::string_view fields[4];
  std::size_t count = 0;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    if (i >= line.size()) break;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (count == 4) return invalid("too many fields");
    fields[count++] = line.substr(start, i - start);
  }
  if (count < 3) return truncated("expected '(stamp) interface id#data', got " + std::to_string(count) + " field(s)");
  if (count == 4 && fields[3] != "R" && fields[3] != "T") return invalid("unexpected field after the frame");
  CanFrame frame;
  if (Status s = parse_stamp(fields[0], frame.receive_stamp_ns); !s) return s;
  if (fields[1].size() > 15) return invalid("interface name longer than 15 characters");
  frame.interface = std::string(fields[1]);
  if (Status s = parse_frame_text(fields[2], frame); !s) return s;
  return frame;
}

std::string format_candump_line(const CanFrame& frame) {
  const TimestampNs t = frame.receive_stamp_ns;
  TimestampNs sec = t / kNsPerSecond;
  TimestampNs ns = t % kNsPerSecond;
  if (ns < 0) {
    ns += kNsPerSecond;
    --sec;
  }
  char head[64];
  if (ns % 1000 == 0) {
    std::snprintf(head, sizeof head, "(%lld.%06lld) ", static_cast<long long>(sec), static_cast<long long>(ns / 1000));
  } else {
    std::snprintf(head, sizeof head, "(%lld.%09lld) ", static_cast<long long>(sec), static_cast<long long>(ns));
  }
  std::string out = head;
  out += frame.interface;
  out += ' ';
  char id[16];
  if (frame.error) {
    std::snprintf(id, sizeof id, "%08X", static_cast<unsigned>(0x20000000U | (frame.id & kMaxExtendedId)));
  } else if (frame.extended) {
    std::snprintf(id, sizeof id, "%08X", static_cast<unsigned>(frame.id & kMaxExtendedId));
  } else {
    std::snprintf(id, sizeof id, "%03X", static_cast<unsigned>(frame.id & kMaxStandardId));
  }
  out += id;
  out += '#';
  static constexpr char kHex[] = "0123456789ABCDEF";
  if (frame.remote) {
    out += 'R';
    if (frame.len > 0) out += static_cast<char>('0' + (frame.len > 8 ? 8 : frame.len));
    return out;
  }
  if (frame.fd) {
    out += '#';
    out += kHex[frame.fd_flags & 0x0FU];
  }
  const std::size_t len = frame.len > kMaxFdLen ? kMaxFdLen : frame.len;
  for (std::size_t k = 0; k < len; ++k) {
    out += kHex[frame.data[k] >> 4U];
    out += kHex[frame.data[k] & 0x0FU];
  }
  return out;
}

CandumpReader::CandumpReader(std::istream& input, CandumpReaderConfig config) : input_(input), config_(config) {}

CandumpReader::Item CandumpReader::next() {
  while (std::getline(input_, line_)) {
    ++counters_.lines;
    if (counters_.lines == 1) erase_utf8_bom(line_);
    bool blank = true;
    for (const char c : line_) {
      if (!is_space(c)) {
        blank = false;
        break;
      }
    }
    if (blank) {
      ++counters_.blank_lines;
      continue;
    }
    Result<CanFrame> parsed = parse_candump_line(line_);
    Item item;
    if (!parsed) {
      ++counters_.rejected;
      ++counters_.by_reason[parsed.status().code()];
      item.kind = Item::Kind::kRejected;
      item.rejection = {counters_.lines, parsed.status()};
      return item;
    }
    const TimestampNs t = parsed->receive_stamp_ns;
    if (have_last_stamp_) {
      if (t - last_stamp_ns_ > config_.max_forward_jump_ns) ++counters_.clock_jumps_forward;
      if (last_stamp_ns_ - t > config_.max_backward_step_ns) ++counters_.clock_jumps_backward;
    }
    have_last_stamp_ = true;
    last_stamp_ns_ = t;
    ++counters_.frames;
    item.kind = Item::Kind::kFrame;
    item.frame = std::move(parsed).value();
    return item;
  }
  return {};
}

}  // namespace cooptraj::can
