// cooptraj-bag record: raw CDR samples of chosen topics into a bag directory.

#include <csignal>
#include <algorithm>
#include <chrono>
#include <memory>

#include "bag_app.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/app/number_check.hpp"
#include "cooptraj/bag/storage.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/log/logging.hpp"

namespace cooptraj::bag_app {
namespace {

struct RecordOptions {
  std::string output;
  std::vector<std::string> topics;        ///< empty = known_topics()
  DdsOptions dds;
  double max_bag_size_mib = 0.0;          ///< [MiB] per file; 0 = no limit
  double max_bag_duration_s = 0.0;        ///< [s] per file; 0 = no limit
  double duration_s = 0.0;                ///< [s] stop after; 0 = until SIGINT
  int commit_interval_ms = 200;           ///< [ms] bounds what a crash loses
  double metadata_interval_s = 1.0;       ///< [s] metadata.yaml rewrite period
  std::size_t queue_capacity = 20000;     ///< [samples] per topic before the oldest is dropped
};

struct Channel {
  KnownTopic topic;
  std::size_t bag_index = 0;
  std::unique_ptr<dds::RawSubscriber> subscriber;
};

struct Pending {
  std::size_t bag_index;
  dds::RawSample sample;
};

TimestampNs steady_ns() { return log::steady_now_ns(); }

int run_record(const RecordOptions& o) {
  auto logger = log::get("bag");
  app::StopSignal::install();
  std::signal(SIGXFSZ, SIG_IGN);  // a file-size limit shows up as a write error, not a kill
  if (o.output.empty()) throw ConfigError("record: --output is required");
  if (o.commit_interval_ms <= 0) throw ConfigError("record: --commit-interval-ms must be > 0");
  if (o.max_bag_size_mib < 0 || o.max_bag_duration_s < 0 || o.duration_s < 0) {
    throw ConfigError("record: sizes and durations must not be negative");
  }
  const dds::QosProfile qos = dds::parse_qos_profile(o.dds.qos);
  std::vector<KnownTopic> topics;
  if (o.topics.empty()) {
    topics = known_topics();
  } else {
    for (const std::string& t : o.topics) topics.push_back(parse_topic(t));
  }

  bag::BagWriterOptions writer_options;
  writer_options.split.max_bag_size_bytes = static_cast<std::uint64_t>(o.max_bag_size_mib * 1024.0 * 1024.0);
  writer_options.split.max_bag_duration_ns = from_seconds(o.max_bag_duration_s);
  bag::BagWriter writer(o.output, writer_options);

  auto participant = dds::Participant::create(participant_config(o.dds, "cooptraj_bag_record"));
  const dds::QosSettings settings = dds::qos_settings(qos);
  bag::OfferedQos offered{settings.reliable, settings.history_depth, settings.transient_local,
                          settings.liveliness_lease_ns, settings.keep_all};
  std::vector<Channel> channels;
  for (const KnownTopic& t : topics) {
    Result<std::size_t> index =
        writer.add_topic({bag::ros_topic_name(t.name), dds::ros_type_name(t.type), bag::kSerializationFormat,
                          bag::offered_qos_profiles_yaml(offered)});
    if (!index) throw IoError(index.status().message());
    Channel c{t, index.value(), nullptr};
    // Keep-all: a full queue holds the writer back instead of dropping.
    const dds::SubscriberOptions options{o.queue_capacity,
                                         settings.keep_all ? dds::Overflow::kBlock : dds::Overflow::kDropOldest};
    c.subscriber = std::make_unique<dds::RawSubscriber>(*participant, t.type, t.name, qos, options);
    channels.push_back(std::move(c));
  }
  if (Status s = writer.write_metadata(); !s) throw IoError(s.message());
  logger->info("recording {} topic(s) on {} domain {} into {}", channels.size(), o.dds.vendor, o.dds.domain_id,
               o.output);

  const TimestampNs start = steady_ns();
  TimestampNs last_commit = start;
  TimestampNs last_metadata = start;
  const DurationNs commit_interval = o.commit_interval_ms * kNsPerMs;
  const DurationNs metadata_interval = from_seconds(o.metadata_interval_s);
  std::vector<Pending> batch;
  Status failure;
  std::uint64_t recorded = 0;
  while (!app::StopSignal::requested()) {
    batch.clear();
    for (Channel& c : channels) {
      for (dds::RawSample& s : c.subscriber->take_all()) batch.push_back({c.bag_index, std::move(s)});
    }
    // Samples of different topics are interleaved by receive time.
    std::stable_sort(batch.begin(), batch.end(), [](const Pending& a, const Pending& b) {
      return a.sample.info.reception_stamp_ns < b.sample.info.reception_stamp_ns;
    });
    for (const Pending& p : batch) {
      failure = writer.write(p.bag_index, p.sample.info.reception_stamp_ns, p.sample.info.source_stamp_ns,
                             p.sample.info.writer_id, p.sample.cdr);
      if (!failure) break;
      ++recorded;
    }
    if (!failure) break;
    const TimestampNs now = steady_ns();
    if (now - last_commit >= commit_interval) {
      failure = writer.commit();
      if (!failure) break;
      last_commit = now;
    }
    if (now - last_metadata >= metadata_interval) {
      if (Status s = writer.write_metadata(); !s) {
        failure = s;
        break;
      }
      last_metadata = now;
    }
    if (o.duration_s > 0 && now - start >= from_seconds(o.duration_s)) break;
    if (batch.empty()) {
      // Wake on the first topic's queue or after 5 ms, whichever is first.
      channels.front().subscriber->wait(std::chrono::milliseconds(5));
    }
  }
  std::uint64_t dropped = 0;
  for (const Channel& c : channels) dropped += c.subscriber->stats().dropped_queue_full;
  channels.clear();  // stop taking samples before the bag closes
  const Status closed = writer.close();
  if (!failure) {
    logger->error("recording stopped: {}", failure.message());
    log::flush_all();
    return exit_code::kFailure;
  }
  if (!closed) {
    logger->error("closing the bag failed: {}", closed.message());
    return exit_code::kFailure;
  }
  if (dropped > 0) logger->warn("{} samples dropped because the recorder fell behind", dropped);
  logger->info("recorded {} messages into {}", recorded, o.output);
  return exit_code::kOk;
}

}  // namespace

Action add_record_command(CLI::App& parent) {
  auto options = std::make_shared<RecordOptions>();
  CLI::App* cmd = parent.add_subcommand("record", "Record raw CDR samples of DDS topics into a bag directory");
  cmd->add_option("-o,--output", options->output, "Bag directory to create (must not exist or be empty)")->required();
  cmd->add_option("--topics", options->topics,
                  "Topics to record: NAME (a CoopTraj topic) or NAME=TYPE; default: every CoopTraj topic")
      ->delimiter(',');
  add_dds_options(*cmd, options->dds);
  cmd->add_option("--max-bag-size", options->max_bag_size_mib, "Start a new .db3 file after this many MiB (0 = off)")
      ->check(app::finite_number(0.0, 1e9));
  cmd->add_option("--max-bag-duration", options->max_bag_duration_s,
                  "Start a new .db3 file after this many seconds (0 = off)")
      ->check(app::finite_number(0.0, 1e9));
  cmd->add_option("--duration", options->duration_s, "Stop after this many seconds (0 = until SIGINT/SIGTERM)")
      ->check(app::finite_number(0.0, 1e9));
  cmd->add_option("--commit-interval-ms", options->commit_interval_ms,
                  "Commit period [ms]: the most a crash can lose")->capture_default_str();
  cmd->add_option("--metadata-interval", options->metadata_interval_s, "metadata.yaml rewrite period [s]")
      ->capture_default_str()
      ->check(app::finite_above(0.0, 3600.0));
  cmd->add_option("--queue", options->queue_capacity, "Per-topic queue [samples]")->capture_default_str();
  return [options] { return run_record(*options); };
}

}  // namespace cooptraj::bag_app
