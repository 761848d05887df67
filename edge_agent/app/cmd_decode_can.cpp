// `edge_agent decode-can --input LOG --dbc FILE.dbc --out FILE.csv`: offline
// CAN decoding. One CSV row per decoded signal:
//   time,interface,can_id,message,signal,value,unit
// time = the selected stamp [ns since the Unix epoch]; can_id in hex.

#include "cmd_decode_can.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cooptraj/app/enum_option.hpp"
#include "cooptraj/can/candump.hpp"
#include "cooptraj/can/dbc.hpp"
#include "cooptraj/can/decoder.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/config/message_binds.hpp"
#include "cooptraj/log/logging.hpp"

namespace cooptraj::edge {
namespace {

struct DecodeCanOptions {
  std::string input;
  std::string dbc;
  std::string out;
  StampSource stamp = StampSource::kSensorElseReceive;
  std::vector<std::string> interfaces;
};

/// A CSV field, quoted when it holds a comma, quote or line break.
std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::ifstream open_input(const std::filesystem::path& path, const char* what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(path.string() + ": is a directory, not a " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string() + ": cannot open " + what);
  return in;
}

int run_decode_can(const DecodeCanOptions& o) {
  const can::StampSource stamp_source = o.stamp;
  std::ifstream dbc_file = open_input(o.dbc, "DBC file");
  const can::DbcDatabase db = can::parse_dbc(dbc_file, o.dbc);
  if (db.messages.empty()) throw IoError(o.dbc + ": the DBC defines no messages (BO_)");
  std::ifstream log_file = open_input(o.input, "CAN log");
  std::ofstream out(o.out, std::ios::trunc);
  if (!out) throw IoError(o.out + ": cannot write CSV");

  const can::DbcDecoder decoder(db);
  can::CandumpReader reader(log_file);
  // Bad lines are reported once at the end (the first kShownRejections of
  // them), so a file that is no log at all fails with one line.
  constexpr std::size_t kShownRejections = 5;
  std::vector<std::string> rejections;
  out << "time,interface,can_id,message,signal,value,unit\n";

  std::uint64_t decoded_frames = 0;
  std::uint64_t signals_written = 0;
  std::uint64_t filtered = 0;
  std::uint64_t no_stamp = 0;
  std::uint64_t signals_outside_payload = 0;
  std::uint64_t signals_not_finite = 0;
  std::uint64_t out_of_range = 0;
  std::map<std::string, std::uint64_t> not_decoded;  // reason -> frames
  std::map<std::string, std::uint64_t> unknown_ids;  // id -> frames
  std::string first_rejection;
  char id_text[16];
  char value_text[40];
  for (auto item = reader.next(); item.kind != can::CandumpReader::Item::Kind::kEnd; item = reader.next()) {
    if (item.kind == can::CandumpReader::Item::Kind::kRejected) {
      const std::string where = o.input + ":" + std::to_string(item.rejection.line_number);
      if (first_rejection.empty()) first_rejection = where + ": " + item.rejection.status.message();
      if (rejections.size() < kShownRejections) rejections.push_back(where + ": " + item.rejection.status.to_string());
      continue;
    }
    const can::CanFrame& frame = item.frame;
    if (!o.interfaces.empty() &&
        std::find(o.interfaces.begin(), o.interfaces.end(), frame.interface) == o.interfaces.end()) {
      ++filtered;
      continue;
    }
    const std::optional<TimestampNs> stamp =
        can::select_stamp(stamp_source, frame.sensor_stamp_ns, frame.receive_stamp_ns);
    if (!stamp) {
      ++no_stamp;
      continue;
    }
    std::snprintf(id_text, sizeof id_text, frame.extended ? "0x%08" PRIX32 : "0x%03" PRIX32, frame.id);
    const auto decoded = decoder.decode(frame);
    if (!decoded) {
      ++not_decoded[to_string(decoded.status().code())];
      if (decoded.status().code() == StatusCode::kNotFound) ++unknown_ids[id_text];
      continue;
    }
    ++decoded_frames;
    signals_outside_payload += decoded->signals_outside_payload;
    signals_not_finite += decoded->signals_not_finite;
    const std::string prefix = std::to_string(*stamp) + "," + csv_field(frame.interface) + "," + id_text + "," +
                               csv_field(decoded->message->name) + ",";
    for (const can::DecodedSignal& s : decoded->signals) {
      std::snprintf(value_text, sizeof value_text, "%.12g", s.value);
      out << prefix << csv_field(s.signal->name) << ',' << value_text << ',' << csv_field(s.signal->unit) << '\n';
      ++signals_written;
      out_of_range += s.out_of_range ? 1 : 0;
    }
  }
  if (log_file.bad()) throw IoError(o.input + ": read error");
  out.flush();
  if (!out) throw IoError(o.out + ": write failed");

  const can::CandumpCounters& c = reader.counters();
  if (c.frames == 0 && c.rejected > 0) {
    throw IoError(o.input + ": not a candump -l log (" + std::to_string(c.rejected) +
                  " lines, none a frame; first: " + first_rejection + ")");
  }
  const auto logger = log::get("decode-can");
  for (const std::string& r : rejections) logger->warn("skipped line {}", r);
  if (c.rejected > rejections.size()) logger->warn("... and {} more skipped lines", c.rejected - rejections.size());
  std::cout << "read " << c.lines << " lines from " << o.input << ": " << c.frames << " frames, " << c.rejected
            << " rejected lines";
  for (const auto& [code, n] : c.by_reason) std::cout << " (" << to_string(code) << ": " << n << ")";
  std::cout << ", " << c.blank_lines << " blank\n";
  std::cout << "dbc " << o.dbc << ": " << db.messages.size() << " messages, " << db.signal_count() << " signals\n";
  std::cout << "decoded " << decoded_frames << " frames into " << signals_written << " signal rows -> " << o.out
            << "\n";
  std::uint64_t not_decoded_total = 0;
  for (const auto& [reason, n] : not_decoded) not_decoded_total += n;
  std::cout << "not decoded: " << not_decoded_total << " frames";
  for (const auto& [reason, n] : not_decoded) std::cout << " (" << reason << ": " << n << ")";
  std::cout << "; " << unknown_ids.size() << " ids not in the DBC";
  if (!unknown_ids.empty()) {
    std::cout << " [";
    std::size_t shown = 0;
    for (const auto& [id, n] : unknown_ids) {
      if (shown++ == 10) {
        std::cout << " ...";
        break;
      }
      std::cout << (shown > 1 ? ", " : "") << id << " (" << n << ")";
    }
    std::cout << "]";
  }
  std::cout << "\n";
  if (signals_not_finite > 0) {
    logger->warn("{}: {} signal values not finite (scale / offset overflow, or a NaN float) dropped", o.dbc,
                 signals_not_finite);
  }
  std::cout << "signals outside the frame payload: " << signals_outside_payload
            << ", values not finite (dropped): " << signals_not_finite << ", values outside the DBC range: " << out_of_range << ", clock jumps: " << c.clock_jumps_forward
            << " forward / " << c.clock_jumps_backward << " back";
  if (filtered > 0) std::cout << ", other interfaces: " << filtered;
  if (no_stamp > 0) std::cout << ", without the requested stamp: " << no_stamp;
  std::cout << "\n";
  return exit_code::kOk;
}

}  // namespace

app::SubcommandAction add_decode_can_command(CLI::App& parent) {
  CLI::App* cmd =
      parent.add_subcommand("decode-can", "decode a candump -l log with a DBC into CSV (one row per signal)");
  auto o = std::make_shared<DecodeCanOptions>();
  cmd->add_option("--input", o->input, "candump -l log")->required();
  cmd->add_option("--dbc", o->dbc, "DBC database")->required();
  cmd->add_option("--out", o->out, "CSV to write: time,interface,can_id,message,signal,value,unit")->required();
  // The spellings of the agent config's can.stamp.
  app::add_enum_option(*cmd, "--stamp", o->stamp, kStampSourceNames,
                       "time column: receive | sensor | sensor_else_receive (default)");
  cmd->add_option("--interface", o->interfaces, "decode only this interface (repeatable); default all");
  return [o]() -> int { return run_decode_can(*o); };
}

}  // namespace cooptraj::edge
