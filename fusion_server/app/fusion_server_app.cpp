#include "fusion_server_app.hpp"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cooptraj/common/clock.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/fusion/detection_table.hpp"

namespace cooptraj::fusion {

void bind(config::Node& node, OutputSection& s) { node.optional("directory", s.directory); }

void bind(config::Node& node, RunSection& s) {
  node.optional_duration("duration", s.duration_ns);
  node.optional_duration("exit_when_idle", s.exit_when_idle_ns);
  node.optional("queue_capacity", s.queue_capacity, config::Range<std::size_t>{1, 1'000'000});
}

namespace {

struct AgentsSection {
  DurationNs stale_after_ns = kNsPerSecond;
};
void bind(config::Node& node, AgentsSection& s) { node.optional_duration("stale_after", s.stale_after_ns); }

/// Appends CSV lines and flushes after each batch, so a crash leaves every
/// finished row readable.
class CsvFile {
 public:
  CsvFile(const std::filesystem::path& path, const std::string& header) : path_(path) {
    file_ = std::fopen(path.c_str(), "w");
    if (file_ == nullptr) throw IoError("cannot create '" + path.string() + "'");
    write_line(header);
    flush();
  }
  ~CsvFile() {
    if (file_ != nullptr) std::fclose(file_);
  }
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;

  void write_line(const std::string& line) {
    std::fputs(line.c_str(), file_);
    std::fputc('\n', file_);
    ++rows_;
  }
  /// False once the OS refused a write (e.g. disk full).
  bool flush() { return std::fflush(file_) == 0 && std::ferror(file_) == 0; }
  [[nodiscard]] std::uint64_t rows() const noexcept { return rows_ - 1; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::uint64_t rows_ = 0;
};

nlohmann::json summary_json(const AgentRegistry& registry, std::uint64_t rows, std::uint64_t dropped_boxes,
                            const std::vector<dds::ReaderStats>& reader_stats) {
  nlohmann::json agents = nlohmann::json::object();
  for (const auto& [id, a] : registry.agents()) {
    nlohmann::json streams = nlohmann::json::object();
    for (std::size_t s = 0; s < kStreamCount; ++s) {
      streams[to_string(static_cast<Stream>(s))] = {{"accepted", a.streams[s].accepted},
                                                    {"out_of_order", a.streams[s].out_of_order},
                                                    {"duplicates", a.streams[s].duplicates}};
    }
    agents[id] = {{"writers", a.writer_ids.size()},
                  {"stale", a.stale},
                  {"stale_transitions", a.stale_transitions},
                  {"returns", a.returns},
                  {"last_transport_delay_ms", static_cast<double>(a.last_transport_delay_ns) * 1e-6},
                  {"streams", streams}};
  }
  std::uint64_t queue_drops = 0;
  std::uint64_t conversion_errors = 0;
  for (const auto& s : reader_stats) {
    queue_drops += s.dropped_queue_full;
    conversion_errors += s.conversion_errors;
  }
  return {{"agents", agents},
          {"detection_rows", rows},
          {"dropped_boxes", dropped_boxes},
          {"queue_drops", queue_drops},
          {"conversion_errors", conversion_errors}};
}

}  // namespace

void bind(config::Node& node, FusionServerConfig& c) {
  node.optional("id", c.id);
  node.required("dds", c.dds);
  node.optional("map_frame", c.map_frame);
  AgentsSection agents{c.stale_after_ns};
  node.optional("agents", agents);
  c.stale_after_ns = agents.stale_after_ns;
  node.optional("output", c.output);
  node.optional("run", c.run);
  node.optional("log", c.log);
}

int run_fusion_server(const FusionServerConfig& config, const std::filesystem::path& config_dir) {
  auto logger = log::get("fusion_server");
  std::filesystem::create_directories(config.output.directory);
  CsvFile csv(config.output.directory / "detections.csv", detection_csv_header());

  auto participant =
      dds::Participant::create(app::participant_config(config.dds, config_dir, "fusion_server/" + config.id));
  const dds::SubscriberOptions options{config.run.queue_capacity};
  dds::Subscriber<DetectionArray> detections(*participant, topics::kDetections, dds::QosProfile::kReliable, options);
  dds::Subscriber<EgoState> ego(*participant, topics::kEgoState, dds::QosProfile::kReliable, options);
  dds::Subscriber<AgentStatus> status(*participant, topics::kAgentStatus, dds::QosProfile::kReliable, options);
  logger->info("listening on {} domain {}, writing {}", dds::to_string(participant->vendor()),
               participant->domain_id(), csv.path().string());

  AgentRegistry registry({config.stale_after_ns});
  SystemClock clock;
  log::RateLimitedLogger limited(logger);
  std::uint64_t dropped_boxes = 0;
  const TimestampNs start_ns = clock.now_ns();
  TimestampNs last_data_ns = start_ns;

  auto handle_liveliness = [&](auto& subscriber) {
    for (const auto& e : subscriber.take_liveliness_events()) {
      registry.writer_liveliness(e.writer_id, e.alive, e.stamp_ns);
      if (!e.alive) logger->info("writer {} lost liveliness", e.writer_id);
    }
  };

  while (!app::StopSignal::requested()) {
    detections.wait(std::chrono::milliseconds(100));
    const TimestampNs now_ns = clock.now_ns();
    bool got_data = false;

    for (auto& s : ego.take_all()) {
      got_data = true;
      if (Status st = registry.observe(Stream::kEgoState, s.message.header, s.info.writer_id, now_ns); !st) {
        limited.warn("ego state dropped: {}", st.to_string());
      }
    }
    for (auto& s : status.take_all()) {
      got_data = true;
      if (Status st = registry.observe(Stream::kStatus, s.message.header, s.info.writer_id, now_ns); !st) {
        limited.warn("status dropped: {}", st.to_string());
      }
    }
    bool wrote = false;
    for (auto& s : detections.take_all()) {
      got_data = true;
      if (Status st = registry.observe(Stream::kDetections, s.message.header, s.info.writer_id, now_ns); !st) {
        limited.warn("detections dropped: {}", st.to_string());
        continue;
      }
      for (const MapDetection& d : project_to_map(s.message, dropped_boxes)) csv.write_line(detection_csv_row(d));
      wrote = true;
    }
    if (wrote && !csv.flush()) throw IoError("writing '" + csv.path().string() + "' failed (disk full?)");

    handle_liveliness(detections);
    handle_liveliness(ego);
    handle_liveliness(status);
    for (const auto& id : registry.update(now_ns)) logger->info("agent {} is stale", id);

    if (got_data) last_data_ns = now_ns;
    if (config.run.duration_ns > 0 && now_ns - start_ns >= config.run.duration_ns) break;
    if (config.run.exit_when_idle_ns > 0 && !registry.agents().empty() && registry.live_count() == 0 &&
        now_ns - last_data_ns >= config.run.exit_when_idle_ns) {
      logger->info("every agent went away; stopping");
      break;
    }
  }

  const auto summary = summary_json(registry, csv.rows(), dropped_boxes,
                                    {detections.stats(), ego.stats(), status.stats()});
  std::ofstream(config.output.directory / "summary.json") << summary.dump(2) << '\n';
  logger->info("wrote {} detection rows from {} agents", csv.rows(), registry.agents().size());
  for (const auto& [id, a] : registry.agents()) {
    logger->info("  {}: {} detection frames, {} ego states, {} status, {} out of order, {} duplicates", id,
                 a.streams[0].accepted, a.streams[1].accepted, a.streams[3].accepted,
                 a.streams[0].out_of_order + a.streams[1].out_of_order, a.streams[0].duplicates + a.streams[1].duplicates);
  }
  return exit_code::kOk;
}

}  // namespace cooptraj::fusion
