// cooptraj-soak: the fusion server under a fleet of scripted agents over real
// DDS on loopback, for minutes, measuring what an operator asks of it: tick
// duration (p99 from the server's own histogram), frames lost anywhere between
// the agents' writers and the engine, and whether resident memory stays flat.
//
//   cooptraj-soak --agents 100 --per-process 10 --boxes 50 --rate 10 --duration 600 --out DIR [--json F]
//
// The parent writes a server config into DIR, starts `fusion_server run` and
// agents/per-process copies of itself (`--child`), each publishing its agents'
// DetectionArrays (and an AgentStatus per second) from one participant. Agents
// come in groups of ten that see the same `--boxes` vehicles from different
// positions (late fusion merges them), groups 200 m apart. Exit 0 when every
// limit holds (tick p99, no lost frame, memory growth), 1 when one does not,
// 2 on a usage or start-up error.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/dds/dds.hpp"

extern char** environ;

namespace cooptraj::soak {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::system_clock;

struct Options {
  int agents = 100;
  int per_process = 10;
  int boxes = 50;
  double rate_hz = 10;
  double duration_s = 600;
  double warmup_s = 60;
  int domain = 0;
  int metrics_port = 18090;
  std::string out;
  std::string json;
  std::string server;          // fusion_server program
  std::string fastdds_profiles;
  double max_tick_p99_ms = 100;
  double max_memory_growth_mib = 20;
  // child
  bool child = false;
  int first = 0;
  int count = 0;
  std::int64_t start_ns = 0;
};

TimestampNs now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}
void sleep_until_ns(TimestampNs t) { std::this_thread::sleep_until(Clock::time_point(std::chrono::nanoseconds(t))); }

std::string agent_id(int i) { return "soak" + std::to_string(i); }

// ---- the agents (child process) ---------------------------------------------

/// Where agent `i`'s sensor is and what it sees at time `t_s` since the start:
/// its group's vehicles drive east at 20 m/s in five lanes; the agents of a
/// group sit 15 m apart along the same road, driving with them.
DetectionArray agent_frame(const Options& o, int i, double t_s, TimestampNs stamp_ns, std::uint32_t seq) {
  const int group = i / 10;
  const double road_y = 200.0 * group;
  const double sensor_x = 20.0 * t_s + 15.0 * (i % 10);
  const double sensor_y = road_y - 6.0;
  DetectionArray f;
  f.header.agent_id = agent_id(i);
  f.header.frame_id = "lidar";
  f.header.sensor_stamp_ns = stamp_ns;
  f.header.receive_stamp_ns = stamp_ns + 20'000'000;
  f.header.sequence_number = seq;
  f.sensor_pose = {sensor_x, sensor_y, 1.8, 0, 0, 0};
  for (int v = 0; v < o.boxes; ++v) {
    const double x = 20.0 * t_s + 12.0 * (v / 5);
    const double y = road_y + 3.7 * (v % 5);
    // A few centimetres of per-agent, per-vehicle measurement error.
    const double e = 0.05 * std::sin(1.7 * i + 2.3 * v + 0.9 * seq);
    DetectedBox b;
    b.center_x = x - sensor_x + e;
    b.center_y = y - sensor_y - e;
    b.center_z = -1.0;
    b.length = 4.5;
    b.width = 1.8;
    b.height = 1.5;
    b.score = 0.9F;
    b.class_label = ObjectClass::kCar;
    b.point_count = 150;
    b.position_covariance = {0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.01};
    f.boxes.push_back(b);
  }
  return f;
}

int run_child(const Options& o) {
  dds::ParticipantConfig pc;
  pc.vendor = dds::Vendor::kFastDds;
  pc.domain_id = o.domain;
  pc.config_file = o.fastdds_profiles;
  pc.fastdds_participant_profile = "cooptraj_participant_loopback";
  pc.participant_name = "soak_agents_" + std::to_string(o.first);
  auto participant = dds::Participant::create(pc);
  std::vector<std::unique_ptr<dds::Publisher<DetectionArray>>> writers;
  std::vector<std::unique_ptr<dds::Publisher<AgentStatus>>> status;
  for (int k = 0; k < o.count; ++k) {
    writers.push_back(std::make_unique<dds::Publisher<DetectionArray>>(*participant, topics::kDetections,
                                                                       dds::QosProfile::kReliable));
    status.push_back(std::make_unique<dds::Publisher<AgentStatus>>(*participant, topics::kAgentStatus,
                                                                   dds::QosProfile::kReliable));
  }
  const auto period_ns = static_cast<TimestampNs>(1e9 / o.rate_hz);
  const auto frames = static_cast<std::int64_t>(o.duration_s * o.rate_hz);
  std::vector<std::uint64_t> sent(static_cast<std::size_t>(o.count), 0), failed(sent);
  for (std::int64_t n = 0; n < frames; ++n) {
    for (int k = 0; k < o.count; ++k) {
      const int i = o.first + k;
      // Each agent's LiDAR has its own phase within the period.
      const TimestampNs stamp = o.start_ns + n * period_ns + (period_ns * (i % 37)) / 37;
      sleep_until_ns(stamp);
      const DetectionArray f = agent_frame(o, i, static_cast<double>(n) / o.rate_hz, stamp, static_cast<std::uint32_t>(n));
      ++(writers[static_cast<std::size_t>(k)]->publish(f, stamp) ? sent : failed)[static_cast<std::size_t>(k)];
      if (n % static_cast<std::int64_t>(o.rate_hz) == 0) {
        AgentStatus s;
        s.header.agent_id = agent_id(i);
        s.header.frame_id = "status";
        s.header.sensor_stamp_ns = stamp;
        s.header.receive_stamp_ns = stamp;
        s.header.sequence_number = static_cast<std::uint32_t>(n);
        s.agent_kind = AgentKind::kCav;
        s.health = Health::kOk;
        (void)status[static_cast<std::size_t>(k)]->publish(s, stamp);
      }
    }
  }
  // Let the reliable writers' last samples be acknowledged before the participant goes.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  nlohmann::json out = nlohmann::json::object();
  for (int k = 0; k < o.count; ++k) {
    out[agent_id(o.first + k)] = {{"sent", sent[static_cast<std::size_t>(k)]},
                                  {"write_failed", failed[static_cast<std::size_t>(k)]}};
  }
  std::cout << out.dump() << std::endl;
  return 0;
}

// ---- the parent ---------------------------------------------------------------

pid_t spawn(const std::string& program, const std::vector<std::string>& args, const std::string& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<std::string> storage{program};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + program + ": " + std::strerror(rc));
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

double resident_mib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      double kib = 0;
      in >> kib;
      return kib / 1024.0;
    }
    in.ignore(1 << 12, '\n');
  }
  return -1;
}

/// The server's tick-duration histogram: cumulative count per upper bound [s].
using Histogram = std::map<double, double>;

std::optional<Histogram> tick_histogram(int port) {
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(1, 0);
  client.set_read_timeout(2, 0);
  const auto response = client.Get("/metrics");
  if (!response || response->status != 200) return std::nullopt;
  Histogram h;
  std::istringstream lines(response->body);
  std::string line;
  const std::string prefix = "cooptraj_server_tick_duration_seconds_bucket{le=\"";
  while (std::getline(lines, line)) {
    if (line.rfind(prefix, 0) != 0) continue;
    const std::size_t end = line.find('"', prefix.size());
    const std::string le = line.substr(prefix.size(), end - prefix.size());
    const double bound = le == "+Inf" ? INFINITY : std::stod(le);
    h[bound] = std::stod(line.substr(line.rfind(' ') + 1));
  }
  if (h.empty()) return std::nullopt;
  return h;
}

/// The upper bound of the bucket that holds quantile q of the ticks between two snapshots [s].
double quantile_bound(const Histogram& before, const Histogram& after, double q, double* ticks) {
  const double total = after.rbegin()->second - (before.empty() ? 0 : before.rbegin()->second);
  *ticks = total;
  for (const auto& [bound, cumulative] : after) {
    const auto b = before.find(bound);
    const double n = cumulative - (b == before.end() ? 0 : b->second);
    if (n >= q * total) return bound;
  }
  return INFINITY;
}

/// Least-squares slope of y over x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  if (n < 2) return 0;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double d = n * sxx - sx * sx;
  return d == 0 ? 0 : (n * sxy - sx * sy) / d;
}

int run_parent(const Options& o, const std::string& self) {
  const fs::path dir = fs::absolute(o.out);
  fs::create_directories(dir);
  if (o.warmup_s >= o.duration_s) throw std::runtime_error("--warmup must be shorter than --duration");
  {
    std::ofstream cfg(dir / "server.yaml");
    cfg << "dds: {vendor: fastdds, domain_id: " << o.domain << ", config_file: " << o.fastdds_profiles
        << ", fastdds_participant_profile: cooptraj_participant_loopback}\n"
        << "output: {directory: " << (dir / "out").string() << ", tracks_jsonl: false, detections_csv: false}\n"
        << "agents: {stale_after: 2s}\n"
        << "metrics: {port: " << o.metrics_port << "}\n"
        << "log: {level: warn}\n";
  }
  const pid_t server = spawn(o.server, {"run", "-c", (dir / "server.yaml").string()}, (dir / "server.log").string());
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  while (!tick_histogram(o.metrics_port)) {
    int status = 0;
    if (::waitpid(server, &status, WNOHANG) == server) {
      throw std::runtime_error("the server exited at start; see " + (dir / "server.log").string());
    }
    if (Clock::now() > deadline) {
      ::kill(server, SIGKILL);
      wait_exit(server);
      throw std::runtime_error("the server did not answer /metrics on port " + std::to_string(o.metrics_port) +
                               " within 20 s; see " + (dir / "server.log").string());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  // The agents start together, a few seconds from now (discovery first).
  const TimestampNs start = now_ns() + 4'000'000'000LL;
  std::vector<pid_t> children;
  for (int first = 0; first < o.agents; first += o.per_process) {
    const int count = std::min(o.per_process, o.agents - first);
    children.push_back(spawn(self,
                             {"--child", "--first", std::to_string(first), "--count", std::to_string(count),
                              "--boxes", std::to_string(o.boxes), "--rate", std::to_string(o.rate_hz), "--duration",
                              std::to_string(o.duration_s), "--domain", std::to_string(o.domain), "--start-ns",
                              std::to_string(start), "--fastdds-profiles", o.fastdds_profiles},
                             (dir / ("agents_" + std::to_string(first) + ".log")).string()));
  }
  // Sample the server once a second.
  std::vector<double> t_s, rss;
  Histogram at_warmup, at_end;
  double rss_max = 0;
  for (int s = 0;; ++s) {
    sleep_until_ns(start + static_cast<TimestampNs>(s) * 1'000'000'000LL);
    const double t = static_cast<double>(s);
    const double r = resident_mib(server);
    if (r < 0) break;  // the server is gone
    if (t >= o.warmup_s) {
      t_s.push_back(t);
      rss.push_back(r);
      rss_max = std::max(rss_max, r);
      if (at_warmup.empty()) at_warmup = tick_histogram(o.metrics_port).value_or(Histogram{});
    }
    if (t >= o.duration_s) {
      at_end = tick_histogram(o.metrics_port).value_or(Histogram{});
      break;
    }
  }
  nlohmann::json sent = nlohmann::json::object();
  bool children_ok = true;
  for (std::size_t c = 0; c < children.size(); ++c) {
    children_ok = wait_exit(children[c]) == 0 && children_ok;
    std::ifstream log(dir / ("agents_" + std::to_string(static_cast<int>(c) * o.per_process) + ".log"));
    std::string line, last;
    while (std::getline(log, line)) {
      if (!line.empty() && line.front() == '{') last = line;
    }
    if (!last.empty()) sent.update(nlohmann::json::parse(last));
  }
  ::kill(server, SIGTERM);
  const int server_exit = wait_exit(server);
  std::ifstream summary_in(dir / "out" / "summary.json");
  if (!summary_in) throw std::runtime_error("no summary.json from the server; see " + (dir / "server.log").string());
  const nlohmann::json summary = nlohmann::json::parse(summary_in);

  std::uint64_t frames_sent = 0, frames_accepted = 0, write_failed = 0;
  for (const auto& [id, a] : sent.items()) {
    frames_sent += a["sent"].get<std::uint64_t>();
    write_failed += a["write_failed"].get<std::uint64_t>();
    if (summary["agents"].contains(id)) {
      frames_accepted += summary["agents"][id]["streams"]["detections"]["accepted"].get<std::uint64_t>();
    }
  }
  double ticks = 0, ticks_before = 0;
  const double p99_s = at_end.empty() ? INFINITY : quantile_bound(at_warmup, at_end, 0.99, &ticks);
  const double p50_s = at_end.empty() ? INFINITY : quantile_bound(at_warmup, at_end, 0.50, &ticks_before);
  const double rss_warm = rss.empty() ? 0 : rss.front();
  const double rss_end = rss.empty() ? 0 : rss.back();
  const double rss_slope_per_min = slope(t_s, rss) * 60.0;
  const std::uint64_t lost = frames_sent - std::min(frames_sent, frames_accepted);
  const std::uint64_t dropped = summary["queue_drops"].get<std::uint64_t>() +
                                summary["frames_rejected"].get<std::uint64_t>() +
                                summary["frames_too_late"].get<std::uint64_t>() +
                                summary["frames_expired"].get<std::uint64_t>();
  const double growth = rss_end - rss_warm;

  nlohmann::json result = {
      {"agents", o.agents}, {"agents_per_process", o.per_process}, {"boxes_per_frame", o.boxes},
      {"rate_hz", o.rate_hz}, {"duration_s", o.duration_s}, {"warmup_s", o.warmup_s},
      {"frames_sent", frames_sent}, {"frames_accepted", frames_accepted}, {"frames_lost", lost},
      {"write_failed", write_failed}, {"server_dropped_or_rejected", dropped},
      {"ticks_after_warmup", ticks}, {"ticks_skipped", summary["ticks_skipped"]},
      {"tick_p50_ms_at_most", p50_s * 1e3}, {"tick_p99_ms_at_most", p99_s * 1e3},
      {"rss_mib_after_warmup", rss_warm}, {"rss_mib_end", rss_end}, {"rss_mib_max", rss_max},
      {"rss_mib_per_minute", rss_slope_per_min}, {"rows", summary["rows"]}, {"server_exit", server_exit}};
  const bool ok = children_ok && server_exit == 0 && lost == 0 && write_failed == 0 && dropped == 0 &&
                  p99_s * 1e3 <= o.max_tick_p99_ms && growth < o.max_memory_growth_mib;
  result["limits_hold"] = ok;
  std::cout << result.dump(2) << "\n";
  if (!o.json.empty()) {
    std::ofstream(o.json) << result.dump(2) << "\n";
  }
  if (!ok) {
    std::cerr << "cooptraj-soak: a limit failed (tick p99 <= " << o.max_tick_p99_ms << " ms, no lost or dropped frame, "
              << "resident memory growth after warm-up < " << o.max_memory_growth_mib << " MiB); see " << dir.string()
              << "\n";
  }
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace cooptraj::soak

int main(int argc, char** argv) {
  using cooptraj::soak::Options;
  Options o;
  CLI::App app{"cooptraj-soak: the fusion server under a fleet of scripted agents over DDS on loopback"};
  app.add_option("--agents", o.agents, "agents")->check(CLI::Range(1, 4096));
  app.add_option("--per-process", o.per_process, "agents per process (one participant each)")->check(CLI::Range(1, 4096));
  app.add_option("--boxes", o.boxes, "boxes per frame")->check(CLI::Range(0, 1000));
  app.add_option("--rate", o.rate_hz, "frames per second per agent")->check(CLI::Range(0.1, 100.0));
  app.add_option("--duration", o.duration_s, "seconds of publishing")->check(CLI::Range(1.0, 86400.0));
  app.add_option("--warmup", o.warmup_s, "seconds left out of the tick and memory figures")->check(CLI::Range(0.0, 86400.0));
  app.add_option("--domain", o.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--metrics-port", o.metrics_port, "the server's /metrics port")->check(CLI::Range(1, 65535));
  app.add_option("--out", o.out, "folder for the server's config, logs and tables");
  app.add_option("--json", o.json, "write the result here as well");
  app.add_option("--server", o.server, "fusion_server program (default: beside this one)");
  app.add_option("--fastdds-profiles", o.fastdds_profiles, "Fast DDS profiles with cooptraj_participant_loopback")
      ->check(CLI::ExistingFile);
  app.add_option("--max-tick-p99-ms", o.max_tick_p99_ms, "limit on the tick duration's 99th percentile");
  app.add_option("--max-memory-growth-mib", o.max_memory_growth_mib, "limit on resident memory growth after warm-up");
  app.add_flag("--child", o.child)->group("");
  app.add_option("--first", o.first)->group("");
  app.add_option("--count", o.count)->group("");
  app.add_option("--start-ns", o.start_ns)->group("");
  CLI11_PARSE(app, argc, argv);
  // NaN passes CLI11's ranges.
  for (double v : {o.rate_hz, o.duration_s, o.warmup_s, o.max_tick_p99_ms, o.max_memory_growth_mib}) {
    if (!std::isfinite(v)) {
      std::cerr << "cooptraj-soak: numbers must be finite\n";
      return 2;
    }
  }
  try {
    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    if (o.server.empty()) o.server = (std::filesystem::path(self).parent_path() / "fusion_server").string();
    if (o.fastdds_profiles.empty()) {
      std::cerr << "cooptraj-soak: --fastdds-profiles is required (deploy/dds/fastdds_profiles.xml)\n";
      return 2;
    }
    o.fastdds_profiles = std::filesystem::absolute(o.fastdds_profiles).string();
    if (o.child) return cooptraj::soak::run_child(o);
    if (o.out.empty()) {
      std::cerr << "cooptraj-soak: --out is required\n";
      return 2;
    }
    return cooptraj::soak::run_parent(o, self);
  } catch (const std::exception& e) {
    std::cerr << "cooptraj-soak: " << e.what() << "\n";
    return 2;
  }
}
