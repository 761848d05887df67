#include "cooptraj/app/app.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <iostream>
#include <thread>

#include "cooptraj/common/error.hpp"

namespace cooptraj::geodesy {
void bind(config::Node& node, GeoPoint& point) {
  node.optional("latitude_deg", point.latitude_deg, config::Range{-90.0, 90.0});
  node.optional("longitude_deg", point.longitude_deg, config::Range{-180.0, 180.0});
  node.optional("altitude_m", point.altitude_m);
}
}  // namespace cooptraj::geodesy

namespace cooptraj::log {
void bind(config::Node& node, LogConfig& section) {
  node.optional("level", section.level, config::Choices(kLevelNames));
  node.optional("console", section.console);
  node.optional("file", section.file);
  node.optional("flush_level", section.flush_level, config::Choices(kLevelNames));
}
}  // namespace cooptraj::log

namespace cooptraj::dds {
void bind(config::Node& node, SecurityConfig& section) {
  node.optional("enabled", section.enabled);
  node.optional("identity_ca", section.identity_ca);
  node.optional("identity_certificate", section.identity_certificate);
  node.optional("private_key", section.private_key);
  node.optional("permissions_ca", section.permissions_ca);
  node.optional("governance", section.governance);
  node.optional("permissions", section.permissions);
  if (const auto problem = security_file_problem(section)) node.check({{problem->key, problem->message}});
}
}  // namespace cooptraj::dds

namespace cooptraj::app {
namespace {
std::atomic<bool> g_stop{false};

extern "C" void on_stop_signal(int /*signal*/) { g_stop.store(true); }
}  // namespace

void StopSignal::install() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool StopSignal::requested() noexcept { return g_stop.load(); }

void StopSignal::request() noexcept { g_stop.store(true); }

namespace {

/// Sleeps up to `duration` in slices of at most 50 ms while `requested()` is false; true if it became true.
template <typename Requested>
bool sleep_unless(std::chrono::nanoseconds duration, Requested&& requested) {
  const auto deadline = std::chrono::steady_clock::now() + duration;
  while (!requested()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    std::this_thread::sleep_for(std::min<std::chrono::nanoseconds>(deadline - now, std::chrono::milliseconds(50)));
  }
  return true;
}

}  // namespace

bool StopSignal::sleep_for(std::chrono::nanoseconds duration) {
  return sleep_unless(duration, [] { return requested(); });
}

bool StopToken::sleep_for(std::chrono::nanoseconds duration) const {
  return sleep_unless(duration, [this] { return requested(); });
}

void bind(config::Node& node, MetricsSection& section) {
  node.optional("port", section.port, config::Range{0, 65535});
  node.optional("address", section.address);
}

void bind(config::Node& node, DdsSection& section) {
  node.optional("vendor", section.vendor, {"fastdds", "cyclonedds"});
  node.optional("domain_id", section.domain_id, config::Range{0, 232});
  node.optional("config_file", section.config_file);
  node.optional("fastdds_participant_profile", section.fastdds_participant_profile);
  node.optional("ros2_naming", section.ros2_naming);
  node.optional("security", section.security);
}

dds::ParticipantConfig participant_config(const DdsSection& section, const std::string& participant_name) {
  dds::ParticipantConfig config;
  config.vendor = dds::parse_vendor(section.vendor);
  config.domain_id = section.domain_id;
  config.config_file = section.config_file.string();
  config.fastdds_participant_profile = section.fastdds_participant_profile;
  config.ros2_naming = section.ros2_naming;
  config.participant_name = participant_name;
  config.security = section.security;
  return config;
}

void bind(config::Node& node, MapFrameSection& section) {
  node.optional("kind", section.kind, kMapFrameKindNames);
  node.optional("origin", section.origin);
  node.optional("utm_zone", section.utm_zone, config::Range{0, 60});
}

geodesy::MapFrameConfig map_frame_config(const MapFrameSection& section) {
  geodesy::MapFrameConfig config;
  config.kind = section.kind;
  config.origin = section.origin;
  config.utm_zone = section.utm_zone;
  return config;
}



int run_main(const char* program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const ConfigError& e) {
    std::cerr << program << ": configuration error: " << e.what() << '\n';
    return exit_code::kConfigError;
  } catch (const Error& e) {
    std::cerr << program << ": error: " << e.what() << '\n';
    return exit_code::kFailure;
  } catch (const std::exception& e) {
    std::cerr << program << ": unexpected error: " << e.what() << '\n';
    return exit_code::kFailure;
  } catch (...) {
    std::cerr << program << ": unexpected error (not a std::exception)\n";
    return exit_code::kFailure;
  }
}

void make_output_folder(const std::filesystem::path& dir, std::string_view what) {
  namespace fs = std::filesystem;
  const fs::path absolute = fs::absolute(dir).lexically_normal();
  const auto fail = [&](const std::string& why) {
    throw IoError(std::string(what) + " '" + absolute.string() + "': " + why);
  };
  std::error_code ec;
  // The nearest part of the path that exists must be a folder.
  fs::path existing = absolute;
  while (!existing.empty() && !fs::exists(existing, ec)) {
    if (existing == existing.parent_path()) break;
    existing = existing.parent_path();
  }
  if (fs::exists(existing, ec) && !fs::is_directory(existing, ec)) {
    fail(existing == absolute ? "is a file, not a folder"
                              : "'" + existing.string() + "' is a file, so no folder can be made inside it");
  }
  fs::create_directories(absolute, ec);
  if (ec) fail("cannot create the folder: " + ec.message());
  if (::access(absolute.c_str(), W_OK | X_OK) != 0) fail("the folder is not writable: " + std::string(std::strerror(errno)));
}

}  // namespace cooptraj::app
