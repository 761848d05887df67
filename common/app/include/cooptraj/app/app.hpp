#pragma once
/// @file app.hpp
/// What every CoopTraj program shares in its app layer: the stop signal, the
/// configuration sections common to all programs (DDS, map frame, logging)
/// and the one place exceptions are caught.

#include <array>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "cooptraj/config/config.hpp"
#include "cooptraj/dds/dds.hpp"
#include "cooptraj/geodesy/geodesy.hpp"
#include "cooptraj/log/logging.hpp"

namespace cooptraj::log {
/// The `log` section (level, console, file, flush_level); found by ADL.
void bind(config::Node& node, LogConfig& section);
}  // namespace cooptraj::log

namespace cooptraj::geodesy {
/// A geographic point in YAML: latitude_deg, longitude_deg, altitude_m; found by ADL.
void bind(config::Node& node, GeoPoint& point);
}  // namespace cooptraj::geodesy

namespace cooptraj::dds {
/// The `dds.security` section (enabled and the six files, each resolved against
/// the config file's folder); found by ADL. With `enabled: true` every file must
/// be set and exist: the error names the key and the resolved path.
void bind(config::Node& node, SecurityConfig& section);
}  // namespace cooptraj::dds

namespace cooptraj::app {

/// SIGINT / SIGTERM handling: the handler only sets a flag; loops poll it.
class StopSignal {
 public:
  /// Installs the handlers (idempotent).
  static void install();
  /// True once SIGINT or SIGTERM arrived, or `request()` was called.
  [[nodiscard]] static bool requested() noexcept;
  /// Asks every loop to stop (e.g. when the input is exhausted).
  static void request() noexcept;
  /// Sleeps up to `duration`, waking early when a stop is requested; true if requested.
  static bool sleep_for(std::chrono::nanoseconds duration);
};

/// One component's stop request (an agent, say): raised by its owner, and
/// raised too when the process's stop signal arrives (SIGINT / SIGTERM or
/// StopSignal::request). A component stops itself through its own token, so
/// several in one process stop separately. Thread-safe.
class StopToken {
 public:
  /// Asks this component to stop (the process signal is left alone).
  void request() noexcept { own_.store(true); }
  /// True once this token or the process's stop signal was raised.
  [[nodiscard]] bool requested() const noexcept { return own_.load() || StopSignal::requested(); }
  /// Sleeps up to `duration`, waking early (within 50 ms) when a stop is requested; true if requested.
  bool sleep_for(std::chrono::nanoseconds duration) const;

 private:
  std::atomic<bool> own_{false};
};

/// The `dds` section of every program's configuration.
struct DdsSection {
  std::string vendor = "fastdds";  ///< fastdds | cyclonedds
  int domain_id = 0;               ///< 0..232
  /// Fast DDS XML profiles or Cyclone DDS XML (the loader resolves it against the config file). Empty = vendor defaults.
  std::filesystem::path config_file;
  std::string fastdds_participant_profile = "cooptraj_participant";
  bool ros2_naming = false;        ///< ROS 2 topic and type names on the wire (dds::ParticipantConfig::ros2_naming)
  dds::SecurityConfig security;    ///< DDS Security (dds::SecurityConfig); off by default
};
void bind(config::Node& node, DdsSection& section);

/// The participant a DdsSection describes.
dds::ParticipantConfig participant_config(const DdsSection& section, const std::string& participant_name);

/// The `metrics` section of the daemons: GET /healthz and /metrics (Prometheus text)
/// over HTTP (service::HttpEndpoint).
struct MetricsSection {
  int port = 0;                       ///< TCP port; 0 = no endpoint
  std::string address = "127.0.0.1";  ///< interface to listen on ("0.0.0.0" = every one)
};
void bind(config::Node& node, MetricsSection& section);

/// The `map_frame` section: which map frame and where its origin is.
struct MapFrameSection {
  geodesy::MapFrameConfig::Kind kind = geodesy::MapFrameConfig::Kind::kUtm;  ///< utm | local_enu (kMapFrameKindNames)
  geodesy::GeoPoint origin{34.0689, -118.4452, 0.0};  ///< [deg, deg, m]
  int utm_zone = 0;                ///< 0 = the origin's standard zone
};
void bind(config::Node& node, MapFrameSection& section);

/// The spellings of `map_frame.kind` and of the offline tools' --frame.
inline constexpr std::array<config::EnumName<geodesy::MapFrameConfig::Kind>, 2> kMapFrameKindNames{{
    {"utm", geodesy::MapFrameConfig::Kind::kUtm},
    {"local_enu", geodesy::MapFrameConfig::Kind::kLocalEnu},
}};
geodesy::MapFrameConfig map_frame_config(const MapFrameSection& section);



/// Creates the output folder `dir` (and its parents) unless it exists. Throws
/// cooptraj::IoError with one line naming `what` (the option or key, e.g.
/// "--out") and the absolute path: a file where the folder (or one of its
/// parents) should be, a folder that cannot be created or written to.
void make_output_folder(const std::filesystem::path& dir, std::string_view what);

/// Runs `body`, catching exceptions once: ConfigError -> exit 2, any other
/// error -> exit 1, each with one line on stderr naming `program`.
int run_main(const char* program, const std::function<int()>& body);

}  // namespace cooptraj::app
