#include "cooptraj/gnss/stream_decoder.hpp"

#include <cmath>

namespace cooptraj::gnss {

std::optional<StreamFormat> parse_stream_format(std::string_view name) {
  if (name == "auto") return StreamFormat::kAuto;
  if (name == "novatel") return StreamFormat::kNovatel;
  if (name == "nmea") return StreamFormat::kNmea;
  if (name == "ins_csv") return StreamFormat::kInsCsv;
  return std::nullopt;
}
namespace {

FramerConfig framer_config(const StreamDecoderConfig& c) {
  FramerConfig f = c.framer;
  f.nmea_require_checksum = c.nmea.require_checksum;
  f.enable_novatel = c.format != StreamFormat::kNmea;
  f.enable_nmea = c.format != StreamFormat::kNovatel;
  return f;
}

}  // namespace

void DecodeStats::merge(const DecodeStats& o) {
  bytes += o.bytes;
  frames += o.frames;
  decoded += o.decoded;
  garbage_bytes += o.garbage_bytes;
  bad_checksum += o.bad_checksum;
  truncated += o.truncated;
  malformed += o.malformed;
  unsupported += o.unsupported;
  oversize += o.oversize;
  clock_jumps += o.clock_jumps;
  no_sensor_time += o.no_sensor_time;
  before_header += o.before_header;
  for (const auto& [k, v] : o.by_message) by_message[k] += v;
  for (const auto& [k, v] : o.unsupported_by_message) unsupported_by_message[k] += v;
}

bool is_clock_jump(TimestampNs previous_ns, TimestampNs stamp_ns, DurationNs max_forward_jump_ns) noexcept {
  return stamp_ns < previous_ns || stamp_ns - previous_ns > max_forward_jump_ns;
}

StreamDecoder::StreamDecoder(StreamDecoderConfig config) : config_(std::move(config)), framer_(framer_config(config_)) {
  if (config_.format == StreamFormat::kInsCsv) ins_csv_.emplace(config_.ins_csv);
}

void StreamDecoder::push(std::span<const std::uint8_t> bytes, bool has_receive_time, TimestampNs receive_stamp_ns,
                         std::vector<GnssSample>& samples, std::vector<DecodeProblem>* problems) {
  if (ins_csv_) {
    stats_.bytes += bytes.size();
    std::vector<Result<GnssSample>> rows;
    ins_csv_->push(bytes, rows);
    decode_rows(rows, samples, problems, has_receive_time, receive_stamp_ns);
    return;
  }
  framer_.push(bytes);
  Status why;
  while (auto frame = framer_.next(&why)) {
    if (!why.is_ok() && problems) problems->push_back({why, receive_stamp_ns});
    decode_frame(*frame, samples, problems, has_receive_time, receive_stamp_ns);
  }
  if (!why.is_ok() && problems) problems->push_back({why, receive_stamp_ns});
}

void StreamDecoder::finish(std::vector<GnssSample>* samples, std::vector<DecodeProblem>* problems) {
  std::vector<GnssSample> discarded;
  if (ins_csv_) {
    std::vector<Result<GnssSample>> rows;
    ins_csv_->finish(rows);
    decode_rows(rows, samples ? *samples : discarded, problems, false, 0);
    return;
  }
  framer_.finish();
  Status why;
  while (auto frame = framer_.next(&why)) {
    if (!why.is_ok() && problems) problems->push_back({why, 0});
    decode_frame(*frame, samples ? *samples : discarded, problems, false, 0);
  }
  if (!why.is_ok() && problems) problems->push_back({why, 0});
}

void StreamDecoder::count_failure(const Status& status, const std::string& name, std::vector<DecodeProblem>* problems,
                                  TimestampNs receive_stamp_ns) {
  switch (status.code()) {
    case StatusCode::kNotFound:
      ++stats_.unsupported;
      ++stats_.unsupported_by_message[name];
      return;  // not a problem: the device sends more than we decode
    case StatusCode::kTruncated: ++stats_.truncated; break;
    default: ++stats_.malformed; break;
  }
  if (problems) problems->push_back({status, receive_stamp_ns});
}

void StreamDecoder::decode_frame(const Frame& frame, std::vector<GnssSample>& samples,
                                 std::vector<DecodeProblem>* problems, bool has_receive_time,
                                 TimestampNs receive_stamp_ns) {
  Result<GnssSample> r = Status(StatusCode::kInternal, "unset");
  std::string name;
  switch (frame.kind) {
    case FrameKind::kNovatelBinary:
    case FrameKind::kNovatelBinaryShort: {
      r = parse_novatel_binary(frame.bytes, config_.novatel);
      if (!r) {
        const auto h = parse_novatel_binary_header(frame.bytes);
        name = h ? (h->is_response ? "response" : h->name) : "binary";
      }
      break;
    }
    case FrameKind::kNovatelAscii:
    case FrameKind::kNovatelAsciiShort: {
      r = parse_novatel_ascii(frame.text(), config_.novatel);
      if (!r) {
        const std::string_view t = frame.text();
        name = std::string(t.substr(1, std::min(t.find_first_of(",;"), t.size()) - 1));
      }
      break;
    }
    case FrameKind::kNmea: {
      r = parse_nmea(frame.text(), nmea_context_, config_.nmea);
      if (!r) {
        const std::string_view t = frame.text();
        const auto comma = t.find(',');
        name = std::string(t.substr(1, std::min(comma, t.size()) - 1));
      }
      break;
    }
  }
  if (!r) {
    count_failure(r.status(), name, problems, receive_stamp_ns);
    return;
  }
  accept(std::move(*r), samples, problems, has_receive_time, receive_stamp_ns);
}

void StreamDecoder::decode_rows(std::vector<Result<GnssSample>>& rows, std::vector<GnssSample>& samples,
                                std::vector<DecodeProblem>* problems, bool has_receive_time,
                                TimestampNs receive_stamp_ns) {
  for (Result<GnssSample>& r : rows) {
    if (r) {
      accept(std::move(*r), samples, problems, has_receive_time, receive_stamp_ns);
    } else if (problems) {
      problems->push_back({r.status(), receive_stamp_ns});
    }
  }
}

void StreamDecoder::accept(GnssSample s, std::vector<GnssSample>& samples, std::vector<DecodeProblem>* problems,
                           bool has_receive_time, TimestampNs receive_stamp_ns) {
  s.has_receive_time = has_receive_time;
  s.receive_stamp_ns = has_receive_time ? receive_stamp_ns : 0;
  if (s.has(content::kUtcOffset) && config_.use_receiver_utc_offset && std::isfinite(s.gps_minus_utc_s)) {
    config_.novatel.gps_minus_utc_s = static_cast<int>(s.gps_minus_utc_s);
  }
  if (s.has_sensor_time) {
    auto [it, inserted] = last_sensor_stamp_ns_.try_emplace(s.message, s.sensor_stamp_ns);
    if (!inserted) {
      if (is_clock_jump(it->second, s.sensor_stamp_ns, config_.max_forward_jump_ns)) {
        ++stats_.clock_jumps;
        if (problems) {
          problems->push_back({Status(StatusCode::kOutOfOrder, s.message + " sensor time jumped by " +
                                                                  std::to_string(to_seconds(s.sensor_stamp_ns - it->second)) +
                                                                  " s"),
                               receive_stamp_ns});
        }
      }
      it->second = s.sensor_stamp_ns;
    }
  } else {
    ++stats_.no_sensor_time;
  }
  ++stats_.decoded;
  ++stats_.by_message[s.message];
  samples.push_back(std::move(s));
}

DecodeStats StreamDecoder::stats() const {
  DecodeStats s = stats_;
  if (ins_csv_) {
    const InsCsvStreamStats& c = ins_csv_->stats();
    s.frames = c.lines - c.headers;
    s.malformed = c.malformed;
    s.before_header = c.before_header;
    s.oversize = c.oversize;
    return s;
  }
  const FramerStats& f = framer_.stats();
  s.bytes = f.bytes;
  s.frames = f.frames;
  s.garbage_bytes = f.garbage_bytes;
  s.bad_checksum = f.bad_checksum;
  s.oversize = f.oversize;
  s.truncated += f.truncated;
  return s;
}

}  // namespace cooptraj::gnss
