#include "fusion_server_app.hpp"

#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <unordered_map>
#include <variant>

#include "cooptraj/app/parallel.hpp"
#include "cooptraj/common/clock.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/config/message_binds.hpp"
#include "cooptraj/engine/tick_schedule.hpp"
#include "cooptraj/engine/world_model_road.hpp"
#include "cooptraj/fusion/detection_table.hpp"
#include "cooptraj/service/http_endpoint.hpp"
#include "cooptraj/service/metrics_text.hpp"
#include "cooptraj/service/service_notify.hpp"
#include "cooptraj/worldmodel/map_file.hpp"
#include "server_metrics.hpp"
#include "tick_writer.hpp"
#include "viz_scene.hpp"
#include "viz_server.hpp"

namespace cooptraj::fusion {

void bind(config::Node& node, OutputSection& s) {
  node.optional("directory", s.directory);
  node.optional("tracks_csv", s.tracks_csv);
  node.optional("tracks_jsonl", s.tracks_jsonl);
  node.optional("detections_csv", s.detections_csv);
  node.optional("publish_tracks", s.publish_tracks);
  node.optional("rotate_bytes", s.rotate_bytes);
  node.optional_duration("rotate_age", s.rotate_age_ns);
  if (s.rotate_age_ns < 0) node.fail("rotate_age", "must not be negative (0 = never)");
}

void bind(config::Node& node, QosSection& s) {
  const config::Choices profiles(kQosProfileNames);
  node.optional("detections", s.detections, profiles);
  node.optional("ego_state", s.ego_state, profiles);
  node.optional("agent_status", s.agent_status, profiles);
  node.optional("tracks", s.tracks, profiles);
}

void bind(config::Node& node, RunSection& s) {
  node.optional_duration("duration", s.duration_ns);
  node.optional_duration("exit_when_idle", s.exit_when_idle_ns);
  node.optional("queue_capacity", s.queue_capacity, config::Range<std::size_t>{1, 1'000'000});
  node.optional("clock", s.clock, kRunClockNames);
  node.optional_duration("status_period", s.status_period_ns);
  node.optional("conversion_threads", s.conversion_threads, config::Range<std::size_t>{1, 64});
  if (s.duration_ns < 0) node.fail("duration", "must not be negative (0 = until SIGINT/SIGTERM)");
  if (s.exit_when_idle_ns < 0) node.fail("exit_when_idle", "must not be negative (0 = never)");
  if (s.status_period_ns <= 0) node.fail("status_period", "must be positive");
}

void bind(config::Node& node, VizSection& s) {
  node.optional("port", s.port, config::Range<int>{0, 65535});
  node.optional("address", s.address);
}

void bind(config::Node& node, WorldSection& s) {
  using worldmodel::opendrive::Placement;
  node.optional("map", s.map);
  node.optional("lenient", s.lenient);
  node.optional("map_placement", s.placement,
                config::EnumNames<Placement>{{"auto", Placement::kAuto},
                                             {"georeference", Placement::kGeoReference},
                                             {"origin", Placement::kOrigin}});
  node.optional("chord_tolerance", s.chord_tolerance_m, config::Range<double>{0.001, 1.0});
}

namespace {

struct AgentsSection {
  DurationNs stale_after_ns = kNsPerSecond;
};
void bind(config::Node& node, AgentsSection& s) {
  node.optional_duration("stale_after", s.stale_after_ns);
  if (s.stale_after_ns <= 0) node.fail("stale_after", "must be positive");
}

/// A sample handed from the ingest thread to the engine thread.
using EngineInput = std::variant<DetectionArray, EgoState>;
struct EngineItem {
  EngineInput sample;
  TimestampNs receive_ns = 0;
};

/// What the engine thread hands to the output thread.
struct OutputItem {
  engine::EngineTick tick;
  std::vector<MapDetection> detections;  ///< the raw map-frame boxes that arrived since the last tick
};

}  // namespace

World load_world(const WorldSection& section, const geodesy::MapFrameConfig& frame, spdlog::logger& logger) {
  World world;
  if (section.map.empty()) return world;
  worldmodel::MapFileOptions options;
  options.lenient = section.lenient;
  options.frame = frame;
  options.placement = section.placement;
  options.lanelets.chord_tolerance_m = section.chord_tolerance_m;
  worldmodel::MapFile loaded = worldmodel::load_map_file(section.map, options);
  for (const std::string& warning : loaded.warnings) logger.warn("map: {}", warning);
  logger.info("{}", loaded.summary);
  world.model = std::make_unique<worldmodel::WorldModel>(std::move(loaded.map));
  world.road = std::make_unique<engine::WorldModelRoad>(*world.model);
  return world;
}

namespace {

TrackArray track_array(const engine::EngineTick& tick, const std::string& server_id, std::uint32_t sequence) {
  TrackArray out;
  out.header.agent_id = server_id;
  out.header.sensor_stamp_ns = tick.fusion_ns;
  out.header.receive_stamp_ns = tick.tick_ns;
  out.header.frame_id = "map";
  out.header.sequence_number = sequence;
  // One message per tick with the rows' world-model columns where known.
  std::unordered_map<std::uint64_t, const output::OutputRow*> row_of;
  for (const auto& r : tick.rows) row_of.emplace(r.id, &r);
  for (const auto& t : tick.tracks) {
    const auto it = row_of.find(t.id);
    if (it == row_of.end()) continue;  // tentative or dropped off road
    const output::OutputRow& r = *it->second;
    TrackedObject o;
    o.track_id = t.id;
    o.track_status = t.status;
    o.class_label = t.object_class;
    o.score = static_cast<float>(t.score);
    o.x = t.x;
    o.y = t.y;
    o.z = t.z;
    o.velocity_x = t.velocity_x;
    o.velocity_y = t.velocity_y;
    o.acceleration_x = t.acceleration_x;
    o.acceleration_y = t.acceleration_y;
    o.speed = t.speed;
    o.acceleration = r.acc_sv.value_or(t.acceleration);
    o.heading = t.heading;
    o.yaw_rate = t.yaw_rate;
    o.length = t.length;
    o.width = t.width;
    o.height = t.height;
    o.lanelet_id = r.lanelet_id_sv.value_or(0);
    o.lane_id = r.lane_id_sv.value_or(0);
    o.lane_count = r.total_lanes.value_or(0);
    o.frenet_s = r.pos_x_sv_f.value_or(std::nan(""));
    o.frenet_d = r.pos_y_sv_f.value_or(std::nan(""));
    o.age_frames = t.age_frames;
    o.hits = t.hits;
    out.tracks.push_back(o);
  }
  return out;
}

/// "error" for an agent whose every frame was rejected (nothing of it reaches the table), else "ok".
const char* agent_state(const pipeline::AgentReport& report) { return report.every_frame_rejected() ? "error" : "ok"; }

/// "future_stamp 1797, duplicate 3": frames rejected by reason.
std::string reasons_text(const std::map<std::string, std::uint64_t>& by_reason) {
  std::string out;
  for (const auto& [reason, n] : by_reason) out += (out.empty() ? "" : ", ") + reason + " " + std::to_string(n);
  return out;
}

}  // namespace

nlohmann::json summary_json(const AgentRegistry& registry, const ServerCounters& counters,
                            const std::vector<dds::ReaderStats>& reader_stats, const engine::FusionEngine& engine) {
  nlohmann::json agents = nlohmann::json::object();
  for (const auto& [id, a] : registry.agents()) {
    nlohmann::json streams = nlohmann::json::object();
    for (std::size_t s = 0; s < kStreamCount; ++s) {
      streams[to_string(static_cast<Stream>(s))] = {{"accepted", a.streams[s].accepted},
                                                    {"out_of_order", a.streams[s].out_of_order},
                                                    {"duplicates", a.streams[s].duplicates},
                                                    {"other_writer", a.streams[s].other_writer},
                                                    {"owner_changes", a.streams[s].owner_changes}};
    }
    agents[id] = {{"writers", a.writer_ids.size()},
                  {"stale", a.stale},
                  {"stale_transitions", a.stale_transitions},
                  {"returns", a.returns},
                  {"id_conflict_flagged", a.id_conflict},
                  {"last_transport_delay_ms", static_cast<double>(a.last_transport_delay_ns) * 1e-6},
                  {"streams", streams}};
  }
  const auto& totals = engine.pipeline().totals();
  std::map<std::string, std::uint64_t> rejected_by_reason;
  for (const auto& status : engine.pipeline().agents()) {
    if (!agents.contains(status.clock.agent_id)) continue;
    auto& a = agents[status.clock.agent_id];
    // receive - capture mixes the latency with the agent's clock offset; the agent measures its offset
    // against GNSS time (or states its configured one), which leaves the latency (this server's clock
    // taken as GNSS-synchronised).
    const auto ms = [](std::optional<DurationNs> ns) {
      return ns ? nlohmann::json(static_cast<double>(*ns) * 1e-6) : nlohmann::json(nullptr);
    };
    const auto& reported = registry.agents().at(status.clock.agent_id).last_status;
    std::optional<DurationNs> offset_ns, gnss_latency_ns, latency_ns;
    if (reported) {
      offset_ns = reported->clock_offset_ns;
      if (reported->gnss_latency_ns >= 0) gnss_latency_ns = reported->gnss_latency_ns;
      if (status.clock.receive_delay_ns) latency_ns = *status.clock.receive_delay_ns - *offset_ns;
    }
    a["receive_delay_ms"] = ms(status.clock.receive_delay_ns);
    a["clock_offset_ms"] = ms(offset_ns);
    a["clock_offset_source"] = !reported ? nlohmann::json(nullptr)
                               : reported->clock_offset_source == ClockOffsetSource::kGnss ? nlohmann::json("gnss")
                                                                                           : nlohmann::json("configured");
    a["gnss_latency_ms"] = ms(gnss_latency_ns);
    a["latency_ms"] = ms(latency_ns);
    a["clock_flagged"] = status.flagged;
    a["frame_convention_flagged"] = status.frame_convention_flagged;
    a["frames_received"] = status.clock.frames_received;
    a["frames_used"] = status.frames_used;
    a["frames_rejected"] = status.frames_rejected_by_reason();
    a["state"] = agent_state(status);
    for (const auto& [reason, n] : status.frames_rejected_by_reason()) rejected_by_reason[reason] += n;
  }
  std::uint64_t queue_drops = counters.engine_queue_drops + counters.output_queue_drops;
  std::uint64_t conversion_errors = 0, malformed = 0;
  for (const auto& s : reader_stats) {
    queue_drops += s.dropped_queue_full;
    conversion_errors += s.conversion_errors;
    malformed += s.malformed;
  }
  const auto& tracker = engine.tracker().stats();
  return {{"agents", agents},
          {"ticks", counters.ticks.load()},
          {"rows", counters.rows.load()},
          {"frames_rejected", counters.frames_rejected.load()},
          {"frames_rejected_by_reason", rejected_by_reason},
          {"ticks_skipped", counters.ticks_skipped.load()},
          {"ego_rejected", counters.ego_rejected.load()},
          {"boxes_rejected", totals.rejected.total_boxes()},
          {"frames_too_late", totals.sync.frames_too_late},
          {"frames_used_late", totals.sync.late_frames_used},
          {"frames_expired", totals.sync.frames_expired},
          {"tracker_batches_rejected", engine.tracker_rejections()},
          {"tracks_born", tracker.tracks_born},
          {"tracks_confirmed", tracker.tracks_confirmed},
          {"detections_rejected_by_tracker", tracker.invalid_detections},
          {"detection_rows_dropped", counters.boxes_dropped.load()},
          {"queue_drops", queue_drops},
          {"conversion_errors", conversion_errors},
          {"malformed_samples", malformed}};
}

void bind(config::Node& node, FusionServerConfig& c) {
  node.optional("id", c.id);
  node.required("dds", c.dds);
  node.optional("map_frame", c.map_frame);
  AgentsSection agents{c.stale_after_ns};
  node.optional("agents", agents);
  c.stale_after_ns = agents.stale_after_ns;
  node.optional("engine", c.engine);
  node.optional("world", c.world);
  node.optional("output", c.output);
  node.optional("viz", c.viz);
  node.optional("metrics", c.metrics);
  node.optional("qos", c.qos);
  node.optional("run", c.run);
  node.optional("log", c.log);
}

ServerEngine::ServerEngine(const FusionServerConfig& config, spdlog::logger& logger)
    : map_frame(app::map_frame_config(config.map_frame)),
      world(load_world(config.world, app::map_frame_config(config.map_frame), logger)),
      engine(config.engine, map_frame, world.road.get()) {
  // Per-agent conversion (projection, motion to the fusion instant) on several cores.
  if (config.run.conversion_threads > 1) engine.set_parallel_for(app::ParallelFor(config.run.conversion_threads));
}

int run_fusion_server(const FusionServerConfig& config) {
  auto logger = log::get("fusion_server");
  const bool data_clock = config.run.clock == RunSection::Clock::kData;
  ServerEngine core(config, *logger);
  engine::FusionEngine& engine = core.engine;
  const World& world = core.world;

  TickWriter writer(config.output);

  auto participant =
      dds::Participant::create(app::participant_config(config.dds, "fusion_server/" + config.id));
  const dds::SubscriberOptions options{config.run.queue_capacity};
  const auto qos = [](const std::string& profile) { return dds::parse_qos_profile(profile); };
  dds::Subscriber<DetectionArray> detections(*participant, topics::kDetections, qos(config.qos.detections), options);
  dds::Subscriber<EgoState> ego(*participant, topics::kEgoState, qos(config.qos.ego_state), options);
  dds::Subscriber<AgentStatus> status(*participant, topics::kAgentStatus, qos(config.qos.agent_status), options);
  std::unique_ptr<dds::Publisher<TrackArray>> tracks_out;
  if (config.output.publish_tracks) {
    tracks_out = std::make_unique<dds::Publisher<TrackArray>>(*participant, topics::kTracks, qos(config.qos.tracks));
  }
  dds::Publisher<AgentStatus> status_out(*participant, topics::kAgentStatus, qos(config.qos.agent_status));
  std::unique_ptr<VizServer> viz;
  if (config.viz.port != 0) {
    try {
      viz = std::make_unique<VizServer>(config.viz.address, static_cast<std::uint16_t>(config.viz.port),
                                        viz::channels(), viz::page_html());
    } catch (const std::runtime_error& e) {
      throw IoError(std::string(e.what()) + " (viz.port)");
    }
    if (world.model) {
      const TimestampNs now = SystemClock().now_ns();
      viz->publish(viz::kMapChannel, now, viz::map_scene(world.model->map(), now));
    }
    logger->info("live view on http://{}:{}/ (Foxglove: ws://{}:{})", config.viz.address, viz->port(),
                 config.viz.address, viz->port());
  }
  logger->info("listening on {} domain {} ({} clock{}), writing {}", dds::to_string(participant->vendor()),
               participant->domain_id(), config::enum_name(kRunClockNames, config.run.clock), world.model ? ", with map" : "",
               config.output.directory.string());

  AgentRegistry registry({config.stale_after_ns});
  SystemClock clock;
  ServerCounters counters;
  service::DurationHistogram tick_durations;          // engine thread -> /metrics
  std::atomic<std::uint64_t> latest_tick_rows{0};     // output thread -> /metrics
  std::atomic<TimestampNs> last_tick_wall_ns{0};      // engine thread -> /healthz
  dds::BoundedQueue<EngineItem> engine_queue(config.run.queue_capacity);
  dds::BoundedQueue<OutputItem> output_queue(config.run.queue_capacity);
  std::atomic<bool> ingest_done{false};
  std::atomic<bool> engine_done{false};
  std::atomic<TimestampNs> data_now_ns{0};  // data clock: newest agent receive stamp seen
  std::mutex detections_mutex;
  std::mutex agents_mutex;
  std::vector<pipeline::AgentReport> latest_agents;  // every agent after the newest tick written (output thread)
  std::vector<MapDetection> pending_detections;  // raw map-frame boxes since the last tick
  std::mutex poses_mutex;
  std::map<std::string, viz::AgentPose> agent_poses;  // live view: latest map pose per agent (ingest -> output)

  // ---- engine thread: the fixed-cadence fusion ----------------------------
  std::thread engine_thread([&] {
    engine::TickSchedule schedule(config.engine.pipeline.sync.period_ns, kMaxCatchUpTicks);
    log::RateLimitedLogger rejections(logger);  // this thread's own: the limiter is not shared
    auto now = [&] { return data_clock ? data_now_ns.load() : clock.now_ns(); };
    auto run_tick = [&](TimestampNs tick_ns) {
      const TimestampNs started = clock.now_ns();
      OutputItem item;
      item.tick = engine.tick(tick_ns);
      const TimestampNs finished = clock.now_ns();
      counters.last_tick_latency_ns = finished - started;
      tick_durations.observe(to_seconds(finished - started));
      last_tick_wall_ns = finished;
      ++counters.ticks;
      {
        std::lock_guard lock(detections_mutex);
        item.detections.swap(pending_detections);
      }
      if (!output_queue.push(std::move(item))) ++counters.output_queue_drops;
    };
    for (;;) {
      // The clock is read before the queue: every sample the data clock's
      // watermark covers was queued before the watermark moved, so it reaches
      // the engine before the ticks up to that watermark run (as in the batch mode).
      const TimestampNs t = now();
      // Hand every queued sample to the engine.
      for (auto& item : engine_queue.pop_all(SIZE_MAX)) {
        Status s = std::visit([&](auto& sample) { return engine.add(std::move(sample), item.receive_ns); }, item.sample);
        if (!s) {
          if (std::holds_alternative<DetectionArray>(item.sample)) {
            ++counters.frames_rejected;
            rejections.warn("frame rejected: {}", s.message());
          } else {
            ++counters.ego_rejected;
          }
        }
      }
      // A clock that jumps far ahead (data clock: an agent stamping with the wall clock, a recording
      // with a gap) is not ticked through period by period (see TickSchedule).
      const engine::DueTicks due = schedule.advance(t);
      if (due.skipped > 0) {
        counters.ticks_skipped += static_cast<std::uint64_t>(due.skipped);
        logger->warn("clock jumped ahead; {} ticks skipped", due.skipped);
      }
      for (const TimestampNs tick_ns : due.ticks_ns) run_tick(tick_ns);
      if (ingest_done.load() && engine_queue.size() == 0) break;
      engine_queue.wait(std::chrono::milliseconds(data_clock ? 20 : 10));
    }
    // Flush: run the ticks that the buffered frames still belong to.
    if (data_clock && schedule.next_ns()) {
      for (const TimestampNs t : schedule.advance(data_now_ns.load() + flush_horizon_ns(config.engine)).ticks_ns) {
        run_tick(t);
      }
    }
    engine_done = true;
  });

  // ---- output thread: files and DDS tracks ------------------------------------
  std::string output_error;  // written by the output thread only; read after it joined
  std::atomic<bool> output_failed{false};
  std::thread output_thread([&] {
    std::uint32_t sequence = 0;
    for (;;) {
      for (auto& item : output_queue.pop_all(SIZE_MAX)) {
        const engine::EngineTick& tick = item.tick;
        if (Status s = writer.write(tick, item.detections); !s && output_error.empty()) {
          output_error = s.message();
          output_failed = true;
          logger->error("{}; stopping", output_error);
          app::StopSignal::request();
        }
        counters.rows += tick.rows.size();
        latest_tick_rows = tick.rows.size();
        {
          std::lock_guard lock(agents_mutex);
          latest_agents = tick.pipeline.agents;
        }
        if (tracks_out) (void)tracks_out->publish(track_array(tick, config.id, sequence++), tick.fusion_ns);
        if (viz && viz->subscribed(viz::kTracksChannel)) {
          viz->publish(viz::kTracksChannel, tick.fusion_ns, viz::tracks_scene(tick.rows, tick.fusion_ns));
        }
        if (viz && viz->subscribed(viz::kDetectionsChannel)) {
          viz->publish(viz::kDetectionsChannel, tick.fusion_ns, viz::detections_scene(item.detections, tick.fusion_ns));
        }
        if (viz && viz->subscribed(viz::kAgentsChannel)) {
          std::map<std::string, viz::AgentPose> poses;
          {
            std::lock_guard lock(poses_mutex);
            poses = agent_poses;
          }
          viz->publish(viz::kAgentsChannel, tick.fusion_ns, viz::agents_scene(poses, tick.fusion_ns));
        }
      }
      if (engine_done.load() && output_queue.size() == 0) break;
      output_queue.wait(std::chrono::milliseconds(20));
    }
  });

  // ---- ingest (this thread) ------------------------------------------------------
  log::RateLimitedLogger limited(logger);
  const TimestampNs start_ns = clock.now_ns();
  TimestampNs last_data_ns = start_ns;
  TimestampNs next_status_ns = start_ns;
  AgentStatus server_status;
  server_status.header.agent_id = config.id;
  server_status.header.frame_id = "status";
  server_status.agent_kind = AgentKind::kServer;
  std::uint64_t ticks_at_last_status = 0;
  std::uint64_t malformed_at_last_status = 0;
  std::map<std::string, pipeline::AgentReport> agents_at_last_status;
  // Frames rejected per agent over the status period just ended: logged (rate-limited, with the reasons) and
  // reported in the server's AgentStatus; an agent whose every frame was rejected is in error.
  auto agent_health = [&](double period_s) {
    std::vector<pipeline::AgentReport> agents;
    {
      std::lock_guard lock(agents_mutex);
      agents = latest_agents;
    }
    std::string text;
    bool any_error = false;
    for (const pipeline::AgentReport& now : agents) {
      pipeline::AgentReport& before = agents_at_last_status[now.clock.agent_id];
      const pipeline::AgentReport period = pipeline::frames_since(now, before);
      before = now;
      const std::uint64_t rejected = period.frames_rejected_total();
      if (rejected == 0) continue;
      const std::string reasons = reasons_text(period.frames_rejected_by_reason());
      const std::string& id = now.clock.agent_id;
      if (period.every_frame_rejected()) {
        any_error = true;
        limited.error("agent {}: error: every one of its {} frames in the last {:.1f} s was rejected ({})", id,
                      period.clock.frames_received, period_s, reasons);
        text += " " + id + "=error(" + reasons + ")";
      } else {
        limited.warn("agent {}: {} of {} frames in the last {:.1f} s rejected ({})", id, rejected,
                     period.clock.frames_received, period_s, reasons);
        text += " " + id + "=rejected(" + reasons + ")";
      }
    }
    return std::make_pair(any_error, text);
  };

  // Data clock: the watermark is the slowest live agent's newest receive
  // stamp, so a replay runs as fast as its slowest agent and no frame of a
  // live agent is late; agents silent for stale_after (wall time) stop holding it back.
  struct AgentClock {
    TimestampNs newest_receive_ns = 0;
    TimestampNs last_arrival_ns = 0;
  };
  std::map<std::string, AgentClock> agent_clocks;
  auto receive_time = [&](const MessageHeader& h, TimestampNs local_ns) {
    if (!data_clock) return local_ns;
    AgentClock& c = agent_clocks[h.agent_id];
    c.newest_receive_ns = std::max(c.newest_receive_ns, h.receive_stamp_ns);
    c.last_arrival_ns = local_ns;
    return h.receive_stamp_ns;
  };
  auto update_watermark = [&](TimestampNs local_ns) {
    if (!data_clock || agent_clocks.empty()) return;
    TimestampNs slowest = std::numeric_limits<TimestampNs>::max();
    TimestampNs fastest = 0;
    for (const auto& [id, c] : agent_clocks) {
      fastest = std::max(fastest, c.newest_receive_ns);
      if (local_ns - c.last_arrival_ns <= config.stale_after_ns) slowest = std::min(slowest, c.newest_receive_ns);
    }
    const TimestampNs mark = slowest == std::numeric_limits<TimestampNs>::max() ? fastest : slowest;
    if (mark > data_now_ns.load()) data_now_ns.store(mark);
  };
  auto handle_liveliness = [&](auto& subscriber) {
    for (const auto& e : subscriber.take_liveliness_events()) {
      registry.writer_liveliness(e.writer_id, e.alive, e.stamp_ns);
      if (!e.alive) logger->info("writer {} lost", e.writer_id);
    }
  };
  auto to_engine = [&](EngineInput sample, TimestampNs receive_ns) {
    if (!engine_queue.push(EngineItem{std::move(sample), receive_ns})) ++counters.engine_queue_drops;
  };

  // /healthz and /metrics: this thread renders a snapshot about once a second; the endpoint's thread serves it.
  service::StatusBoard status_board;
  const std::unique_ptr<service::HttpEndpoint> metrics_endpoint =
      service::serve_status(config.metrics.address, config.metrics.port, status_board);
  if (metrics_endpoint) {
    logger->info("health and metrics on {}/healthz, {}/metrics", metrics_endpoint->url(), metrics_endpoint->url());
  }
  TimestampNs next_metrics_ns = start_ns;
  auto update_metrics = [&](TimestampNs now_ns) {
    ServerSnapshot snap;
    snap.agents = registry.agents();
    {
      std::lock_guard lock(agents_mutex);
      snap.pipeline_agents = latest_agents;
    }
    snap.ticks = counters.ticks;
    snap.ticks_skipped = counters.ticks_skipped;
    snap.rows = counters.rows;
    snap.tracks = latest_tick_rows;
    snap.engine_queue_depth = engine_queue.size();
    snap.output_queue_depth = output_queue.size();
    snap.engine_queue_drops = counters.engine_queue_drops;
    snap.output_queue_drops = counters.output_queue_drops;
    snap.tick_durations = tick_durations.snapshot();
    snap.output_failed = output_failed;
    const TimestampNs last_tick = last_tick_wall_ns.load();
    snap.seconds_since_tick = to_seconds(clock.now_ns() - (last_tick > 0 ? last_tick : start_ns));
    status_board.set(server_health(snap), server_metrics_text(snap));
    next_metrics_ns = now_ns + kNsPerSecond;
  };
  service::ServiceNotifier notifier;  // systemd Type=notify: up once the DDS readers exist
  notifier.ready("listening on DDS domain " + std::to_string(participant->domain_id()));
  while (!app::StopSignal::requested()) {
    notifier.alive();
    detections.wait(std::chrono::milliseconds(50));
    const TimestampNs now_ns = clock.now_ns();
    bool got_data = false;

    for (auto& s : ego.take_all()) {
      got_data = true;
      if (Status st = registry.observe(Stream::kEgoState, s.message.header, s.info.writer_id, now_ns); !st) {
        limited.warn("ego state dropped: {}", st.to_string());
        continue;
      }
      if (viz) {
        const geodesy::GeoPoint geo{s.message.latitude_deg, s.message.longitude_deg, s.message.altitude_m};
        const Result<Eigen::Vector3d> p = core.map_frame.try_to_map(geo);
        const double yaw = core.map_frame.map_yaw_from_enu_yaw(s.message.yaw, geo);
        if (p && std::isfinite(yaw)) {
          std::lock_guard lock(poses_mutex);
          agent_poses[s.message.header.agent_id] = {p->x(), p->y(), p->z(), yaw};
        }
      }
      const TimestampNs receive_ns = receive_time(s.message.header, now_ns);
      to_engine(std::move(s.message), receive_ns);
    }
    for (auto& s : status.take_all()) {
      if (s.message.header.agent_id == config.id) continue;  // our own heartbeat
      got_data = true;
      (void)registry.observe_status(s.message, s.info.writer_id, now_ns);
    }
    for (auto& s : detections.take_all()) {
      got_data = true;
      if (Status st = registry.observe(Stream::kDetections, s.message.header, s.info.writer_id, now_ns); !st) {
        limited.warn("detections dropped: {}", st.to_string());
        continue;
      }
      if (config.output.detections_csv) {
        std::size_t dropped = 0;
        auto projected = project_to_map(s.message, dropped);
        counters.boxes_dropped += dropped;
        std::lock_guard lock(detections_mutex);
        for (auto& d : projected) pending_detections.push_back(std::move(d));
      }
      const TimestampNs receive_ns = receive_time(s.message.header, now_ns);
      to_engine(std::move(s.message), receive_ns);
    }

    update_watermark(now_ns);
    handle_liveliness(detections);
    handle_liveliness(ego);
    handle_liveliness(status);
    for (const auto& id : registry.update(now_ns)) logger->info("agent {} is stale", id);

    if (now_ns >= next_status_ns) {
      const std::uint64_t ticks = counters.ticks.load();
      const double period_s = to_seconds(config.run.status_period_ns);
      server_status.header.sensor_stamp_ns = now_ns;
      server_status.header.receive_stamp_ns = now_ns;
      ++server_status.header.sequence_number;
      server_status.detection_rate_hz = static_cast<float>(static_cast<double>(ticks - ticks_at_last_status) / period_s);
      server_status.frames_dropped = counters.frames_rejected.load();
      server_status.packets_dropped = counters.engine_queue_drops.load() + counters.output_queue_drops.load();
      const auto [agent_in_error, agents_text] = agent_health(period_s);
      const std::uint64_t malformed =
          detections.stats().malformed + ego.stats().malformed + status.stats().malformed;
      if (malformed > malformed_at_last_status) {
        limited.warn("{} malformed DDS samples (CDR that is not the topic's type) dropped in the last {:.1f} s",
                     malformed - malformed_at_last_status, period_s);
      }
      malformed_at_last_status = malformed;
      server_status.health = output_failed.load() ? Health::kError : agent_in_error ? Health::kDegraded : Health::kOk;
      server_status.message = "live_agents=" + std::to_string(registry.live_count()) +
                              " tick_ms=" + std::to_string(static_cast<double>(counters.last_tick_latency_ns) * 1e-6) +
                              agents_text;
      (void)status_out.publish(server_status, now_ns);
      if (viz) {
        nlohmann::json agents = nlohmann::json::object();
        for (const auto& [id, a] : registry.agents()) {
          agents[id] = {{"stale", a.stale}, {"detections", a.streams[static_cast<std::size_t>(Stream::kDetections)].accepted},
                        {"ego_states", a.streams[static_cast<std::size_t>(Stream::kEgoState)].accepted}};
        }
        viz->publish(viz::kStatusChannel, now_ns,
                     nlohmann::json{{"live_agents", registry.live_count()}, {"ticks", ticks},
                                    {"rows", counters.rows.load()}, {"health", to_string(server_status.health)},
                                    {"agents", agents}}
                         .dump());
      }
      ticks_at_last_status = ticks;
      next_status_ns = now_ns + config.run.status_period_ns;
    }

    if (metrics_endpoint && now_ns >= next_metrics_ns) update_metrics(now_ns);
    if (got_data) last_data_ns = now_ns;
    if (config.run.duration_ns > 0 && now_ns - start_ns >= config.run.duration_ns) break;
    if (config.run.exit_when_idle_ns > 0 && !registry.agents().empty() && registry.live_count() == 0 &&
        now_ns - last_data_ns >= config.run.exit_when_idle_ns) {
      logger->info("every agent went away; stopping");
      break;
    }
  }

  notifier.stopping();
  if (data_clock) {  // the end of the data: let the slowest agents' last frames count
    TimestampNs fastest = 0;
    for (const auto& [id, c] : agent_clocks) fastest = std::max(fastest, c.newest_receive_ns);
    if (fastest > data_now_ns.load()) data_now_ns.store(fastest);
  }
  ingest_done = true;
  engine_thread.join();
  output_thread.join();

  const auto summary =
      summary_json(registry, counters, {detections.stats(), ego.stats(), status.stats()}, engine);
  std::ofstream(config.output.directory / "summary.json") << summary.dump(2) << '\n';
  logger->info("{} ticks, {} rows, {} agents", counters.ticks.load(), counters.rows.load(), registry.agents().size());
  for (const pipeline::AgentReport& a : engine.pipeline().agents()) {
    if (a.every_frame_rejected()) {
      logger->error("agent {}: error: every one of its {} frames was rejected ({})", a.clock.agent_id,
                    a.clock.frames_received, reasons_text(a.frames_rejected_by_reason()));
    } else if (a.frames_rejected_total() > 0) {
      logger->warn("agent {}: {} of {} frames rejected ({})", a.clock.agent_id, a.frames_rejected_total(),
                   a.clock.frames_received, reasons_text(a.frames_rejected_by_reason()));
    }
  }
  for (const auto& [id, a] : registry.agents()) {
    logger->info("  {}: {} detection frames, {} ego states, {} status, {} out of order, {} duplicates", id,
                 a.streams[0].accepted, a.streams[1].accepted, a.streams[3].accepted,
                 a.streams[0].out_of_order + a.streams[1].out_of_order,
                 a.streams[0].duplicates + a.streams[1].duplicates);
  }
  if (!output_error.empty()) throw IoError(output_error);
  return exit_code::kOk;
}

}  // namespace cooptraj::fusion
