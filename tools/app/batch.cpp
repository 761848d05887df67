#include "batch.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <variant>

#include "cooptraj/app/parallel.hpp"
#include "cooptraj/bag/storage.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/engine/tick_schedule.hpp"
#include "cooptraj/fusion/detection_table.hpp"
#include "edge_agent_app.hpp"
#include "sensor_agent.hpp"
#include "tick_writer.hpp"

namespace cooptraj::fusion {
namespace {

namespace fs = std::filesystem;
using Steady = std::chrono::steady_clock;

double seconds_since(Steady::time_point t0) {
  return std::chrono::duration<double>(Steady::now() - t0).count();
}

/// An agent override "ID:key=value" names its agent; "key=value" applies to all.
std::optional<std::string> override_agent(const std::string& o) {
  const auto eq = o.find('=');
  const auto colon = o.find(':');
  if (colon == std::string::npos || (eq != std::string::npos && colon > eq)) return std::nullopt;
  return o.substr(0, colon);
}

std::vector<std::string> global_overrides(const std::vector<std::string>& all) {
  std::vector<std::string> out;
  for (const auto& o : all) {
    if (!override_agent(o)) out.push_back(o);
  }
  return out;
}

std::vector<std::string> agent_overrides(const std::vector<std::string>& all, const std::string& agent_id) {
  std::vector<std::string> out;
  for (const auto& o : all) {
    const auto agent = override_agent(o);
    if (!agent) out.push_back(o);
    else if (*agent == agent_id) out.push_back(o.substr(agent->size() + 1));
  }
  return out;
}

/// Runs the edge agent offline over each configuration, `threads` at a time.
std::vector<AgentMessages> process_agents(const BatchInputs& inputs, spdlog::logger& logger) {
  const std::size_t n = inputs.agent_configs.size();
  std::vector<AgentMessages> out(n);
  std::vector<std::exception_ptr> errors(n);
  std::vector<edge::EdgeAgentConfig> configs;
  configs.reserve(n);
  for (const auto& path : inputs.agent_configs) {  // every config is checked before any agent runs
    // Overrides "ID:key=value" apply to the agent with that agent.id only (its id is read first).
    auto agent = config::load_file<edge::EdgeAgentConfig>(path, {}, global_overrides(inputs.agent_overrides));
    const auto own = agent_overrides(inputs.agent_overrides, agent.agent.id);
    if (own.size() > global_overrides(inputs.agent_overrides).size()) {  // it has overrides of its own
      agent = config::load_file<edge::EdgeAgentConfig>(path, {}, own);
    }
    for (std::size_t i = 0; i < configs.size(); ++i) {  // two recordings of one agent would interleave on one id
      if (configs[i].agent.id == agent.agent.id) {
        throw ConfigError(path.string() + ": agent.id '" + agent.agent.id + "' is also the id of " +
                          inputs.agent_configs[i].string() + " (each --agent needs its own agent.id)");
      }
    }
    configs.push_back(std::move(agent));
    if (configs.back().source.kind != edge::SourceSection::Kind::kSensors) {
      throw ConfigError(path.string() + ": source.kind: batch processing needs 'sensors' (recorded sensor inputs), got '" +
                        std::string(config::enum_name(edge::kSourceKindNames, configs.back().source.kind)) + "'");
    }
  }
  for (const auto& o : inputs.agent_overrides) {  // "ID:key=value" for no agent would be silently unused
    const auto id = override_agent(o);
    if (id && std::none_of(configs.begin(), configs.end(), [&](const auto& c) { return c.agent.id == *id; })) {
      std::string ids;
      for (const auto& c : configs) ids += (ids.empty() ? "" : ", ") + c.agent.id;
      throw ConfigError("--agent-set '" + o + "': no --agent has agent.id '" + *id + "' (agents: " + ids + ")");
    }
  }
  const std::size_t threads = inputs.agent_threads == 0 ? n : std::min(n, inputs.agent_threads);
  std::mutex next_mutex;
  std::size_t next = 0;
  auto worker = [&] {
    for (;;) {
      std::size_t i = 0;
      {
        std::lock_guard lock(next_mutex);
        if (next >= n) return;
        i = next++;
      }
      try {
        const auto t0 = Steady::now();
        edge::AgentRecording r = edge::process_agent_offline(configs[i]);
        logger.info("agent {}: {} rotations -> {} detection frames, {} ego states in {:.2f} s", r.agent_id, r.rotations,
                    r.detections.size(), r.ego_states.size(), seconds_since(t0));
        out[i] = AgentMessages{r.agent_id, std::move(r.detections), std::move(r.ego_states)};
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  for (std::size_t i = 0; i < n; ++i) {
    if (!errors[i]) continue;
    try {
      std::rethrow_exception(errors[i]);
    } catch (const ConfigError& e) {
      throw ConfigError(inputs.agent_configs[i].string() + ": " + e.what());
    } catch (const Error& e) {
      throw IoError(inputs.agent_configs[i].string() + ": " + e.what());
    }
  }
  return out;
}

/// One message on the merged timeline.
struct TimedMessage {
  TimestampNs receive_ns = 0;
  std::size_t agent = 0;  ///< index into the agent clocks
  std::variant<const DetectionArray*, const EgoState*> message;
};

/// Every agent's messages on one timeline, ordered by the agents' receive
/// stamps (stable: an agent's own order is kept); `agent_count` = distinct agents.
std::vector<TimedMessage> merge_timeline(const std::vector<AgentMessages>& agents, std::size_t& agent_count) {
  std::map<std::string, std::size_t> agent_index;
  std::vector<TimedMessage> timeline;
  for (const auto& a : agents) {
    const std::size_t idx = agent_index.try_emplace(a.agent_id, agent_index.size()).first->second;
    for (const auto& d : a.detections) timeline.push_back({d.header.receive_stamp_ns, idx, &d});
    for (const auto& e : a.ego_states) timeline.push_back({e.header.receive_stamp_ns, idx, &e});
  }
  std::stable_sort(timeline.begin(), timeline.end(),
                   [](const TimedMessage& a, const TimedMessage& b) { return a.receive_ns < b.receive_ns; });
  agent_count = agent_index.size();
  return timeline;
}

}  // namespace

std::vector<AgentMessages> read_dds_recording(const fs::path& bag_path, std::uint64_t& bad_samples) {
  const bag::BagReader reader(bag_path);
  auto logger = log::get("fusion_server");
  for (const auto& p : reader.problems()) logger->warn("{}: {}", bag_path.string(), p);
  std::map<std::string, dds::MessageType> wanted;
  for (const auto& t : reader.topic_stats()) {
    const auto type = dds::message_type_from_name(t.topic.type);
    if (type == dds::MessageType::kDetectionArray || type == dds::MessageType::kEgoState) wanted[t.topic.name] = *type;
  }
  std::map<std::string, AgentMessages> by_agent;
  if (wanted.empty()) {
    logger->warn("{}: no DetectionArray or EgoState topic", bag_path.string());
    return {};
  }
  bag::ReadOptions options;
  for (const auto& [name, type] : wanted) options.topics.push_back(name);
  auto cursor = reader.messages(options);
  log::RateLimitedLogger limited(logger);
  // Decodes one sample into its agent's stream; undecodable ones are counted and skipped.
  auto keep = [&]<typename T>(const bag::StoredMessage& sample, std::vector<T> AgentMessages::*stream) {
    Result<T> decoded = dds::decode_cdr<T>(sample.cdr);
    if (!decoded) {
      ++bad_samples;
      limited.warn("{}: {} at {} ns: {}", bag_path.string(), sample.topic, sample.receive_stamp_ns,
                   decoded.status().message());
      return;
    }
    AgentMessages& a = by_agent[decoded->header.agent_id];
    a.agent_id = decoded->header.agent_id;
    (a.*stream).push_back(std::move(decoded.value()));
  };
  bag::StoredMessage m;
  for (;;) {
    Result<bool> more = cursor.next(m);
    if (!more) {
      limited.warn("{}: {}", bag_path.string(), more.status().message());
      continue;
    }
    if (!*more) break;
    if (wanted.at(m.topic) == dds::MessageType::kDetectionArray) {
      keep(m, &AgentMessages::detections);
    } else {
      keep(m, &AgentMessages::ego_states);
    }
  }
  std::vector<AgentMessages> out;
  for (auto& [id, a] : by_agent) out.push_back(std::move(a));
  return out;
}

int run_batch(const FusionServerConfig& config, const BatchInputs& inputs) {
  auto logger = log::get("fusion_server");
  if (inputs.dds_bags.empty() && inputs.agent_configs.empty()) {
    throw ConfigError("batch: nothing to process (give --bag and/or --agent)");
  }
  const auto t_start = Steady::now();
  ServerEngine core(config, *logger);
  engine::FusionEngine& engine = core.engine;
  TickWriter writer(config.output);

  // ---- inputs: recordings read, agents detected (in parallel) ----------------------
  std::uint64_t bad_samples = 0;
  std::vector<AgentMessages> agents;
  for (const auto& bag : inputs.dds_bags) {
    for (auto& a : read_dds_recording(bag, bad_samples)) agents.push_back(std::move(a));
  }
  const double read_s = seconds_since(t_start);
  const auto t_agents = Steady::now();
  for (auto& a : process_agents(inputs, *logger)) agents.push_back(std::move(a));
  const double agents_s = seconds_since(t_agents);

  std::size_t agent_count = 0;
  const std::vector<TimedMessage> timeline = merge_timeline(agents, agent_count);
  if (timeline.empty()) throw IoError("batch: the inputs hold no detection or ego-state message");
  const TimestampNs data_start_ns = timeline.front().receive_ns;
  const TimestampNs data_end_ns = timeline.back().receive_ns;

  // ---- the daemon's data clock, fed in order -------------------------------------------
  // Watermark: the slowest agent's newest receive stamp among the agents that
  // sent within stale_after (data time) of the newest; every message up to it
  // has been added before the ticks up to it run.
  AgentRegistry registry({config.stale_after_ns});
  ServerCounters counters;
  engine::TickSchedule schedule(config.engine.pipeline.sync.period_ns, kMaxCatchUpTicks);
  std::vector<TimestampNs> newest(agent_count, std::numeric_limits<TimestampNs>::min());
  std::vector<MapDetection> pending;
  const auto t_fusion = Steady::now();
  Status output_status = Status::ok();
  auto run_ticks = [&](const engine::DueTicks& due) {
    counters.ticks_skipped += static_cast<std::uint64_t>(due.skipped);
    for (const TimestampNs t : due.ticks_ns) {
      const engine::EngineTick tick = engine.tick(t);
      ++counters.ticks;
      counters.rows += tick.rows.size();
      if (Status s = writer.write(tick, pending); !s && output_status) output_status = s;
      pending.clear();
    }
  };
  log::RateLimitedLogger limited(logger);
  TimestampNs fastest_ns = std::numeric_limits<TimestampNs>::min();
  for (const TimedMessage& m : timeline) {
    if (!output_status || app::StopSignal::requested()) break;
    const auto* d = std::get_if<const DetectionArray*>(&m.message);
    const MessageHeader& header = d ? (*d)->header : std::get<const EgoState*>(m.message)->header;
    const Stream stream = d ? Stream::kDetections : Stream::kEgoState;
    if (Status st = registry.observe(stream, header, "batch", m.receive_ns); !st) {
      limited.warn("{} dropped: {}", d ? "detections" : "ego state", st.to_string());
      continue;
    }
    if (d) {
      if (config.output.detections_csv) {
        std::size_t dropped = 0;
        for (auto& box : project_to_map(**d, dropped)) pending.push_back(std::move(box));
        counters.boxes_dropped += dropped;
      }
      if (!engine.add(**d, m.receive_ns)) ++counters.frames_rejected;
    } else if (!engine.add(*std::get<const EgoState*>(m.message), m.receive_ns)) {
      ++counters.ego_rejected;
    }
    newest[m.agent] = std::max(newest[m.agent], m.receive_ns);
    fastest_ns = std::max(fastest_ns, m.receive_ns);
    TimestampNs mark = std::numeric_limits<TimestampNs>::max();
    for (const TimestampNs n : newest) {
      if (n != std::numeric_limits<TimestampNs>::min() && fastest_ns - n <= config.stale_after_ns) mark = std::min(mark, n);
    }
    run_ticks(schedule.advance(mark));
  }
  // The end of the data: the frames still buffered for the latency budget.
  if (output_status && schedule.next_ns()) run_ticks(schedule.advance(data_end_ns + flush_horizon_ns(config.engine)));
  const double fusion_s = seconds_since(t_fusion);
  const double total_s = seconds_since(t_start);

  nlohmann::json summary = summary_json(registry, counters, {}, engine);
  const double data_s = to_seconds(data_end_ns - data_start_ns);
  summary["batch"] = {{"data_seconds", data_s},
                      {"wall_seconds", total_s},
                      {"read_seconds", read_s},
                      {"agent_seconds", agents_s},
                      {"fusion_seconds", fusion_s},
                      {"realtime_factor", total_s > 0 ? data_s / total_s : 0.0},
                      {"messages", timeline.size()},
                      {"bad_samples", bad_samples}};
  summary["conversion_errors"] = bad_samples;
  std::ofstream(config.output.directory / "summary.json") << summary.dump(2) << '\n';
  logger->info("batch: {:.1f} s of data from {} agents in {:.2f} s ({:.1f}x real time: read {:.2f} s, agents {:.2f} s, "
               "fusion {:.2f} s); {} ticks, {} rows",
               data_s, agent_count, total_s, total_s > 0 ? data_s / total_s : 0.0, read_s, agents_s, fusion_s,
               counters.ticks.load(), counters.rows.load());
  if (!output_status) throw IoError(output_status.message());
  return exit_code::kOk;
}

}  // namespace cooptraj::fusion
