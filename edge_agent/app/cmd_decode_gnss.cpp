// `edge_agent decode-gnss --input FILE [--format auto|novatel|nmea|ins-csv] --out FILE.csv`

#include "cmd_decode_gnss.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/app/enum_option.hpp"
#include "cooptraj/app/number_check.hpp"
#include "cooptraj/common/csv.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/edge/sensor_config.hpp"
#include "cooptraj/gnss/ego_state.hpp"
#include "cooptraj/gnss/ins_csv.hpp"
#include "cooptraj/gnss/stream_decoder.hpp"
#include "cooptraj/gnss_io/byte_source.hpp"
#include "cooptraj/gnss_io/pcap_source.hpp"
#include "cooptraj/gnss_io/rosbag_reader.hpp"
#include "cooptraj/log/logging.hpp"
#include "cooptraj/common/text.hpp"

namespace cooptraj::edge {
namespace {

struct Options {
  std::string input;
  GnssSection::Format format = GnssSection::Format::kAuto;  ///< auto also reads a file that looks like CSV as INS CSV
  std::string out;
  gnss::StampSource stamp = gnss::StampSource::kSensor;
  int port = 0;
  bool include_no_fix = false;
  double imu_rate_hz = 100.0;
  std::vector<std::string> ins_columns;
  std::string ins_header;  ///< the columns of INS CSV data without a header line
  gnss::InsCsvConfig ins;  ///< the conventions (--ins-*); columns come from ins_columns
};

enum class InputKind { kCapture, kRosbag, kInsCsv, kStream };

const char* name_of(InputKind k) {
  switch (k) {
    case InputKind::kCapture: return "pcap";
    case InputKind::kRosbag: return "ROS 1 bag";
    case InputKind::kInsCsv: return "INS CSV";
    case InputKind::kStream: return "byte log";
  }
  return "?";
}

std::vector<std::uint8_t> head_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open");
  std::vector<std::uint8_t> head(4096);
  in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head;
}

bool is_capture(const std::vector<std::uint8_t>& h) {
  if (h.size() < 4) return false;
  const std::uint32_t m = h[0] | (h[1] << 8) | (h[2] << 16) | (static_cast<std::uint32_t>(h[3]) << 24);
  return m == 0xa1b2c3d4U || m == 0xd4c3b2a1U || m == 0xa1b23c4dU || m == 0x4d3cb2a1U || m == 0x0a0d0d0aU;
}

// A text table whose first line is not a GNSS message: an INS CSV.
bool looks_like_csv(const std::vector<std::uint8_t>& h) {
  std::size_t i = h.size() >= kUtf8Bom.size() && std::equal(kUtf8Bom.begin(), kUtf8Bom.end(), h.begin(),
                                                             [](char a, std::uint8_t b) { return static_cast<std::uint8_t>(a) == b; })
                      ? kUtf8Bom.size()
                      : 0;
  while (i < h.size() && (h[i] == '\r' || h[i] == '\n' || h[i] == ' ')) ++i;
  if (i >= h.size() || h[i] == '$' || h[i] == '#' || h[i] == '%' || h[i] == 0xAA) return false;
  std::size_t commas = 0;
  for (; i < h.size() && h[i] != '\n'; ++i) {
    if (h[i] == ',') ++commas;
    if (h[i] < 0x09 || h[i] > 0x7e) return false;
  }
  return commas >= 3;
}

std::string fmt_fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string fmt_time(TimestampNs ns) {
  const bool neg = ns < 0;
  const std::uint64_t a = neg ? static_cast<std::uint64_t>(-(ns + 1)) + 1 : static_cast<std::uint64_t>(ns);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%s%llu.%09llu", neg ? "-" : "", static_cast<unsigned long long>(a / 1000000000ULL),
                static_cast<unsigned long long>(a % 1000000000ULL));
  return buf;
}

gnss::InsCsvConfig ins_config(const Options& o) {
  gnss::InsCsvConfig c;
  for (const std::string& kv : o.ins_columns) {
    const auto eq = kv.find('=');
    std::string* column = eq == std::string::npos ? nullptr : gnss::ins_csv_column(c, std::string_view(kv).substr(0, eq));
    if (column == nullptr) {
      throw ConfigError("--ins-column '" + kv + "': expected FIELD=HEADER with FIELD one of " +
                        std::string(gnss::ins_csv_fields()));
    }
    *column = kv.substr(eq + 1);
  }
  c.time_format = o.ins.time_format;
  c.angle_unit = o.ins.angle_unit;
  c.heading_convention = o.ins.heading_convention;
  c.pitch_convention = o.ins.pitch_convention;
  if (!o.ins_header.empty()) {
    c.header = split_csv(o.ins_header, c.delimiter);
    const Result<gnss::InsCsvColumns> columns = gnss::InsCsvColumns::find(c.header, c);
    if (!columns) throw ConfigError("--ins-header: " + columns.status().message());
  }
  return c;
}

int run_decode_gnss(const Options& o) {
  const std::vector<std::uint8_t> head = head_of(o.input);
  InputKind kind = InputKind::kStream;
  if (is_capture(head)) {
    kind = InputKind::kCapture;
  } else if (head.size() >= 13 && std::string_view(reinterpret_cast<const char*>(head.data()), 13) == "#ROSBAG V2.0\n") {
    kind = InputKind::kRosbag;
  } else if (o.format == GnssSection::Format::kInsCsv ||
             (o.format == GnssSection::Format::kAuto && looks_like_csv(head))) {
    kind = InputKind::kInsCsv;
  }
  // An INS CSV streamed over UDP or TCP comes as a capture; in a ROS 1 bag it cannot.
  if (o.format == GnssSection::Format::kInsCsv && kind == InputKind::kRosbag) {
    throw IoError(o.input + ": --format ins-csv but the file is a " + name_of(kind));
  }

  std::ofstream out(o.out, std::ios::trunc);
  if (!out) throw IoError(o.out + ": cannot open for writing");
  out << "unix_time,lat,lon,alt,roll,pitch,yaw,vel_e,vel_n,vel_u,fix_quality,source\n";

  gnss::EgoStateConfig ego_config;
  ego_config.stamp = o.stamp;
  ego_config.include_no_fix = o.include_no_fix;
  gnss::EgoStateBuilder builder(ego_config);
  std::uint64_t rows = 0;
  std::map<std::string, std::uint64_t> rows_by_source;
  auto logger = log::get("decode-gnss");
  log::RateLimitedLogger problems_log(logger, {.max_messages = 5, .interval_ns = kNsPerSecond});

  auto emit = [&](const gnss::GnssSample& s) {
    auto r = builder.add(s);
    if (!r || !r->is_ok()) return;
    const gnss::EgoOutput& e = r->value();
    const EgoState& st = e.state;
    out << fmt_time(e.stamp_ns) << ',' << fmt_fixed(st.latitude_deg, 9) << ',' << fmt_fixed(st.longitude_deg, 9) << ','
        << fmt_fixed(st.altitude_m, 4) << ',' << (e.has_attitude ? fmt_fixed(gnss::rad_to_deg(st.roll), 6) : "") << ','
        << (e.has_attitude ? fmt_fixed(gnss::rad_to_deg(st.pitch), 6) : "") << ','
        << (e.has_heading ? fmt_fixed(gnss::rad_to_deg(st.yaw), 6) : "") << ','
        << (e.has_velocity ? fmt_fixed(st.velocity_east, 4) : "") << ','
        << (e.has_velocity ? fmt_fixed(st.velocity_north, 4) : "") << ','
        << (e.has_velocity ? fmt_fixed(st.velocity_up, 4) : "") << ',' << static_cast<int>(st.fix_quality) << ','
        << e.source_message << '\n';
    ++rows;
    ++rows_by_source[e.source_message];
  };

  std::ostringstream report;
  report << "decode-gnss: " << o.input << " (" << name_of(kind) << ")\n";
  if (kind == InputKind::kInsCsv) {
    std::ifstream in(o.input);
    gnss::InsCsvReader reader(in, ins_config(o), o.input);
    while (auto r = reader.next()) {
      if (!*r) {
        problems_log.warn("{}", r->status().message());
        continue;
      }
      emit(r->value());
    }
    const auto& st = reader.stats();
    report << "  read:     " << st.rows << " rows\n  decoded:  " << st.decoded << " rows\n  rejected: " << st.malformed
           << " malformed rows\n";
  } else if (kind == InputKind::kRosbag) {
    gnss_io::RosbagGnssReader reader(o.input);
    while (auto s = reader.next()) emit(*s);
    const auto& st = reader.stats();
    report << "  read:     " << st.navsatfix + st.imu + st.malformed << " NavSatFix/Imu messages\n"
           << "  decoded:  NavSatFix=" << st.navsatfix << " Imu=" << st.imu << "\n  rejected: " << st.malformed
           << " malformed messages\n";
  } else {
    gnss::StreamDecoderConfig dc;
    dc.format = stream_format(o.format);
    dc.novatel.imu_rate_hz = o.imu_rate_hz;
    dc.ins_csv = ins_config(o);
    std::unique_ptr<gnss_io::ByteSource> source;
    gnss_io::PcapByteSource* pcap = nullptr;
    if (kind == InputKind::kCapture) {
      auto p = std::make_unique<gnss_io::PcapByteSource>(o.input, gnss_io::PcapSourceConfig{static_cast<std::uint16_t>(o.port)});
      pcap = p.get();
      source = std::move(p);
    } else {
      source = std::make_unique<gnss_io::FileByteSource>(o.input);
    }
    std::map<std::uint32_t, gnss::StreamDecoder> decoders;
    std::vector<gnss::GnssSample> samples;
    std::vector<gnss::DecodeProblem> problems;
    gnss_io::ByteChunk chunk;
    while (!source->at_end()) {
      const Status s = source->read(chunk, 0);
      if (s.code() == StatusCode::kIoError) throw IoError(s.message());
      if (!s) continue;
      auto& decoder = decoders.try_emplace(chunk.stream_id, dc).first->second;
      samples.clear();
      problems.clear();
      decoder.push(chunk.bytes, chunk.has_receive_time, chunk.receive_stamp_ns, samples, &problems);
      for (const auto& p : problems) problems_log.warn("{}: {}", o.input, p.status.to_string());
      for (const auto& sample : samples) emit(sample);
    }
    gnss::DecodeStats total;
    for (auto& [id, d] : decoders) {
      samples.clear();
      problems.clear();
      d.finish(&samples, &problems);
      for (const auto& p : problems) problems_log.warn("{}: {}", o.input, p.status.to_string());
      for (const auto& sample : samples) emit(sample);
      total.merge(d.stats());
    }
    problems_log.report_suppressed();
    if (pcap && !pcap->capture_status().is_ok()) {
      logger->warn("{}: capture ended early: {}", o.input, pcap->capture_status().to_string());
    }
    report << "  read:     " << total.bytes << " bytes";
    if (pcap) report << " in " << pcap->packets() << " packets, " << decoders.size() << " streams";
    report << ", " << total.frames << " messages with a valid checksum\n  decoded:  " << total.decoded;
    for (const auto& [name, n] : total.by_message) report << ' ' << name << '=' << n;
    report << "\n  rejected: bad_checksum=" << total.bad_checksum << " truncated=" << total.truncated
           << " malformed=" << total.malformed << " oversize=" << total.oversize;
    if (dc.format == gnss::StreamFormat::kInsCsv) report << " before_header=" << total.before_header;
    report
           << " garbage_bytes=" << total.garbage_bytes << " clock_jumps=" << total.clock_jumps << '\n'
           << "  unsupported: " << total.unsupported;
    for (const auto& [name, n] : total.unsupported_by_message) report << ' ' << name << '=' << n;
    report << '\n';
    if (pcap) {
      const auto t = pcap->tcp_stats();
      report << "  tcp:      segments=" << t.segments << " duplicate_bytes=" << t.duplicate_bytes
             << " out_of_order=" << t.out_of_order << " gaps=" << t.gaps << '\n';
      const auto d = pcap->damage();
      report << "  capture:  damaged_records=" << d.damaged_records << " skipped_bytes=" << d.skipped_bytes << '\n';
    }
  }
  const auto& b = builder.stats();
  report << "  solutions: " << rows << " rows to " << o.out;
  for (const auto& [name, n] : rows_by_source) report << ' ' << name << '=' << n;
  report << " (skipped: no_fix=" << b.no_fix << " no_stamp=" << b.no_stamp << " bad_position=" << b.bad_position
         << ")\n";
  out.flush();
  if (!out) throw IoError(o.out + ": write failed");
  std::cout << report.str();
  return exit_code::kOk;
}

}  // namespace

app::SubcommandAction add_decode_gnss_command(CLI::App& parent) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = parent.add_subcommand(
      "decode-gnss", "decode NovAtel / NMEA logs and captures, INS CSV or ROS 1 NavSatFix bags to one CSV row per solution");
  cmd->add_option("--input", o->input, "log file, pcap/pcapng capture, INS CSV or ROS 1 bag")->required();
  // The spellings of the agent config's gnss.* keys (sensor_config.hpp), '-' or '_'.
  app::add_enum_option(*cmd, "--format", o->format, kGnssFormatNames, "auto|novatel|nmea|ins-csv (default auto)");
  cmd->add_option("--out", o->out, "CSV to write")->required();
  app::add_enum_option(*cmd, "--stamp", o->stamp, kGnssStampNames,
                       "sensor|receive: which time stamps a row (default sensor, falls back to the other)");
  cmd->add_option("--port", o->port, "pcap: only packets from/to this UDP/TCP port (default all)")->check(CLI::Range(0, 65535));
  cmd->add_flag("--include-no-fix", o->include_no_fix, "also write positions flagged as no fix (fix_quality 0)");
  cmd->add_option("--imu-rate", o->imu_rate_hz, "NovAtel CORRIMUDATA IMU rate [Hz] (default 100)")->check(app::finite_above(0.0, 10000.0));
  cmd->add_option("--ins-column", o->ins_columns, "INS CSV column map FIELD=HEADER, e.g. --ins-column latitude='Lat (deg)' (repeatable)");
  cmd->add_option("--ins-header", o->ins_header,
                  "INS CSV data without a header line: its columns, e.g. 'Time,Lat,Long,Alt' (a header line read is used instead)");
  app::add_enum_option(*cmd, "--ins-time", o->ins.time_format, kInsTimeNames,
                       "INS CSV time column: unix|unix-ns|gps|gps-week (default gps)");
  app::add_enum_option(*cmd, "--ins-angles", o->ins.angle_unit, kInsAngleNames, "INS CSV angle unit: deg|rad (default deg)");
  app::add_enum_option(*cmd, "--ins-heading", o->ins.heading_convention, kInsHeadingNames,
                       "INS CSV heading: azimuth (0 north, clockwise)|enu (0 east, CCW)");
  app::add_enum_option(*cmd, "--ins-pitch", o->ins.pitch_convention, kInsPitchNames,
                       "INS CSV pitch sign: nose-up|nose-down positive (default nose-up)");
  return [o]() -> int { return run_decode_gnss(*o); };
}

}  // namespace cooptraj::edge
