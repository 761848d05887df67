// cooptraj_bench_record: sustained DDS recording through the real recorder.
//
//   cooptraj_bench_record --bag-bin BIN/cooptraj-bag --out RECORDS.json
//                         [--domain N] [--small N] [--large N] [--large-bytes B]
//
// For each case (writer vendor -> recorder vendor x sample size: Fast DDS,
// Cyclone DDS, and Fast DDS writers recorded by a Cyclone recorder), a writer
// in this process bursts
// TrackArray samples as fast as write() returns to a `cooptraj-bag record`
// process on loopback (deploy/dds profiles), once with the "reliable"
// profile (keep last 100: the baseline) and once with "reliable_keep_all".
// The bag is then read back: every sample carries its index in
// header.sequence_number, so what is missing is counted exactly. Rates are
// recorded samples (bytes) over the span of their receive stamps in the bag.
// Writes one JSON list of summary records (bench_summary.cpp's schema):
//   dds_record_<case>_{samples_per_s,mb_per_s,recorded_fraction}
// with value = keep-all, baseline = keep-last in the same run, ratio =
// value / baseline. Exit 1 when a case could not run (recorder failed).

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "cooptraj/bag/storage.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/dds/dds.hpp"
#include "dds_test_support.hpp"
#include "process.hpp"

namespace cooptraj {
namespace {

namespace fs = std::filesystem;

struct Options {
  std::string bag_bin;
  std::string out;
  int domain = 211;
  int small_count = 100000;
  int large_count = 10000;
  std::size_t large_bytes = 16 * 1024;
};

struct Case {
  dds::Vendor writer;
  dds::Vendor recorder;
  std::string size_name;  ///< "small" / "large"
  int count;
  std::size_t tracks;     ///< tracks per sample: sets the sample size
};

struct Measurement {
  int sent = 0;
  int write_failures = 0;
  std::uint64_t recorded = 0;       ///< distinct indices in the bag
  std::uint64_t bytes = 0;          ///< CDR bytes recorded
  double span_s = 0.0;              ///< first..last receive stamp in the bag
  double write_s = 0.0;             ///< the burst, writer side
  [[nodiscard]] double samples_per_s() const { return span_s > 0 ? recorded / span_s : 0.0; }
  [[nodiscard]] double mb_per_s() const { return span_s > 0 ? bytes / span_s / 1e6 : 0.0; }
  [[nodiscard]] double recorded_fraction() const { return sent > 0 ? static_cast<double>(recorded) / sent : 0.0; }
};

const std::string kSource = COOPTRAJ_SOURCE_DIR;

dds::ParticipantConfig participant_config(dds::Vendor vendor, int domain) {
  dds::ParticipantConfig c;
  c.vendor = vendor;
  c.domain_id = domain;
  if (vendor == dds::Vendor::kFastDds) {
    c.config_file = kSource + "/deploy/dds/fastdds_profiles.xml";
    c.fastdds_participant_profile = "cooptraj_participant_loopback";
  } else {
    c.config_file = kSource + "/deploy/dds/cyclonedds_loopback.xml";
  }
  c.participant_name = "bench_record_writer";
  return c;
}

std::vector<std::string> recorder_args(dds::Vendor vendor, int domain, dds::QosProfile qos, const fs::path& bag) {
  std::vector<std::string> args{"record", "-o", bag.string(), "--topics", topics::kTracks, "--qos",
                                dds::to_string(qos), "--vendor", dds::to_string(vendor), "--domain",
                                std::to_string(domain)};
  const dds::ParticipantConfig c = participant_config(vendor, domain);
  args.insert(args.end(), {"--profile-file", c.config_file});
  if (vendor == dds::Vendor::kFastDds) args.insert(args.end(), {"--fastdds-profile", c.fastdds_participant_profile});
  return args;
}

TrackArray make_sample(std::size_t tracks) {
  TrackArray m;
  m.header.agent_id = "bench";
  m.header.frame_id = "map";
  for (std::size_t i = 0; i < tracks; ++i) {
    TrackedObject t;
    t.track_id = i;
    t.x = 100.0 + static_cast<double>(i);
    t.length = 4.5;
    t.width = 1.8;
    m.tracks.push_back(t);
  }
  return m;
}

/// Number of tracks that makes a TrackArray sample about `bytes` long.
std::size_t tracks_for(std::size_t bytes) {
  const std::size_t empty = dds::encode_cdr(make_sample(0)).value().size();
  const std::size_t one = dds::encode_cdr(make_sample(1)).value().size() - empty;
  return bytes > empty ? (bytes - empty) / one : 0;
}

std::uint64_t bag_count(const fs::path& bag) {
  try {
    const bag::BagReader reader(bag);
    std::uint64_t n = 0;
    for (const bag::TopicStats& s : reader.topic_stats()) n += s.message_count;
    return n;
  } catch (const Error&) {
    return 0;  // no file yet
  }
}

/// e.g. "fastdds_small", or "fastdds_to_cyclonedds_small" across vendors.
std::string case_name(const Case& c) {
  std::string name = dds::to_string(c.writer);
  if (c.recorder != c.writer) name += std::string("_to_") + dds::to_string(c.recorder);
  return name + "_" + c.size_name;
}

Measurement run_case(const Options& o, const Case& c, dds::QosProfile qos, const fs::path& dir) {
  const fs::path bag = dir / (case_name(c) + "_" + dds::to_string(qos));
  const fs::path log = bag.string() + ".log";
  testing::Process recorder(o.bag_bin, recorder_args(c.recorder, o.domain, qos, bag), log.string());
  auto participant = dds::Participant::create(participant_config(c.writer, o.domain));
  dds::Publisher<TrackArray> writer(*participant, topics::kTracks, qos);
  if (!testing::wait_until([&] { return writer.matched_readers() >= 1; }, std::chrono::seconds(20))) {
    throw Error("the recorder did not match within 20 s; its log: " + log.string());
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // both sides of the match settle

  Measurement m;
  TrackArray sample = make_sample(c.tracks);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < c.count; ++i) {
    sample.header.sequence_number = static_cast<std::uint32_t>(i);
    if (!writer.publish(sample)) ++m.write_failures;
    ++m.sent;
  }
  m.write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // Wait until the bag stops growing (commits every 200 ms).
  std::uint64_t last = 0;
  int still = 0;
  while (still < 4) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    const std::uint64_t now = bag_count(bag);
    if (now >= static_cast<std::uint64_t>(c.count)) break;
    still = now == last ? still + 1 : 0;
    last = now;
  }
  recorder.signal(SIGINT);
  if (recorder.wait(std::chrono::seconds(30)) != 0) {
    throw Error("the recorder failed; its log: " + log.string() + "\n" + recorder.output());
  }

  const bag::BagReader reader(bag);
  std::vector<bool> seen(static_cast<std::size_t>(c.count), false);
  TimestampNs first = 0;
  TimestampNs last_stamp = 0;
  auto cursor = reader.messages();
  bag::StoredMessage stored;
  for (;;) {
    Result<bool> got = cursor.next(stored);
    if (!got) throw Error("reading " + bag.string() + ": " + got.status().message());
    if (!got.value()) break;
    Result<TrackArray> decoded = dds::decode_cdr<TrackArray>(stored.cdr);
    if (!decoded) continue;
    const std::uint32_t index = decoded.value().header.sequence_number;
    if (index >= seen.size() || seen[index]) continue;
    seen[index] = true;
    ++m.recorded;
    m.bytes += stored.cdr.size();
    if (first == 0) first = stored.receive_stamp_ns;
    last_stamp = stored.receive_stamp_ns;
  }
  m.span_s = to_seconds(last_stamp - first);
  return m;
}

struct Record {
  std::string name;
  std::string unit;
  double value;
  double baseline_value;
};

void write_records(const std::string& path, const std::vector<Record>& records) {
  std::ofstream out(path);
  out << "[";
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& r = records[i];
    // No ratio against a baseline that recorded nothing.
    char ratio[32] = "null";
    if (r.baseline_value > 0) std::snprintf(ratio, sizeof ratio, "%.4f", r.value / r.baseline_value);
    char line[512];
    std::snprintf(line, sizeof line,
                  "%s\n {\"name\": \"%s\", \"value\": %.6g, \"unit\": \"%s\", \"baseline\": "
                  "\"reliable_keep_last_100\", \"baseline_value\": %.6g, \"ratio\": %s}",
                  i == 0 ? "" : ",", r.name.c_str(), r.value, r.unit.c_str(), r.baseline_value, ratio);
    out << line;
  }
  out << "\n]\n";
  if (!out) throw IoError("cannot write " + path);
}

int run(const Options& o) {
  const fs::path dir = fs::temp_directory_path() / ("cooptraj_bench_record_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::size_t small_tracks = 0;
  const std::size_t large_tracks = tracks_for(o.large_bytes);
  using dds::Vendor;
  std::vector<Case> cases;
  for (const auto& [writer, recorder] : {std::pair{Vendor::kFastDds, Vendor::kFastDds},
                                         std::pair{Vendor::kCycloneDds, Vendor::kCycloneDds},
                                         std::pair{Vendor::kFastDds, Vendor::kCycloneDds}}) {
    cases.push_back({writer, recorder, "small", o.small_count, small_tracks});
    cases.push_back({writer, recorder, "large", o.large_count, large_tracks});
  }
  std::vector<Record> records;
  for (const Case& c : cases) {
    const std::size_t sample_bytes = dds::encode_cdr(make_sample(c.tracks)).value().size();
    Measurement keep_last = run_case(o, c, dds::QosProfile::kReliable, dir);
    Measurement keep_all = run_case(o, c, dds::QosProfile::kReliableKeepAll, dir);
    for (const auto& [label, m] : {std::pair{"reliable", &keep_last}, std::pair{"reliable_keep_all", &keep_all}}) {
      std::fprintf(stderr,
                   "%-28s %6zu B %-17s: sent %d (write failures %d) in %.2f s, recorded %llu (%.2f %%), "
                   "%.0f samples/s, %.1f MB/s\n",
                   case_name(c).c_str(), sample_bytes, label, m->sent, m->write_failures,
                   m->write_s, static_cast<unsigned long long>(m->recorded), 100.0 * m->recorded_fraction(),
                   m->samples_per_s(), m->mb_per_s());
    }
    const std::string base = "dds_record_" + case_name(c);
    records.push_back({base + "_samples_per_s", "samples/s", keep_all.samples_per_s(), keep_last.samples_per_s()});
    records.push_back({base + "_mb_per_s", "MB/s", keep_all.mb_per_s(), keep_last.mb_per_s()});
    records.push_back({base + "_recorded_fraction", "fraction", keep_all.recorded_fraction(),
                       keep_last.recorded_fraction()});
  }
  write_records(o.out, records);
  fs::remove_all(dir);
  return 0;
}

}  // namespace
}  // namespace cooptraj

int main(int argc, char** argv) {
  cooptraj::Options o;
  CLI::App app{"Sustained DDS recording rate and loss through cooptraj-bag record"};
  app.add_option("--bag-bin", o.bag_bin, "The cooptraj-bag program")->required()->check(CLI::ExistingFile);
  app.add_option("--out", o.out, "Records JSON to write")->required();
  app.add_option("--domain", o.domain, "DDS domain id")->capture_default_str();
  app.add_option("--small", o.small_count, "Samples per small-sample case")->capture_default_str();
  app.add_option("--large", o.large_count, "Samples per large-sample case")->capture_default_str();
  app.add_option("--large-bytes", o.large_bytes, "Size of a large sample [B]")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    return cooptraj::run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cooptraj_bench_record: %s\n", e.what());
    return 1;
  }
}
