// `fusion_server map build`: one agent's recorded drive -> point-cloud map (see cmd_map_build.hpp).

#include "cmd_map_build.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <deque>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "atomic_file.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/common/csv.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/edge/pose_buffer.hpp"
#include "cooptraj/hdmap/map_builder.hpp"
#include "cooptraj/hdmap/pcd.hpp"
#include "cooptraj/lidar/deskew.hpp"
#include "edge_agent_app.hpp"
#include "agent_sources.hpp"
#include "sensor_agent.hpp"

namespace cooptraj::fusion {

namespace {

namespace fs = std::filesystem;
namespace hd = cooptraj::hdmap;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
/// The deskew motion spans this much GNSS time after the stamp (as the edge agent's deskew).
constexpr DurationNs kDeskewSpanNs = 50 * kNsPerMs;
/// The bird's-eye image's pixel [m].
constexpr double kBevPixelM = 0.2;

struct BuildOptions {
  std::string agent_config;
  std::vector<std::string> overrides;
  std::string map_config;
  std::vector<std::string> map_overrides;
  std::string out_dir;
};

hd::MapBuildConfig load_map_build_config(const BuildOptions& o) {
  if (!o.map_config.empty()) return config::load_file<hd::MapBuildConfig>(o.map_config, "map_build", o.map_overrides);
  if (o.map_overrides.empty()) return {};
  return config::load_string<hd::MapBuildConfig>("map_build: {}", "--map-set", "map_build", o.map_overrides);
}

/// The files of a build that grow as the drive goes: trajectory.csv, keyframes.csv, the tiles and the
/// bird's-eye raster of every tile written (the tiles' memory is freed, the raster's is small).
class MapWriter {
 public:
  MapWriter(const fs::path& dir, const hd::TileMapConfig& tiles)
      : dir_(dir), tiles_dir_(dir / "pointcloud_map"), tile_config_(tiles) {
    std::error_code ec;
    fs::create_directories(tiles_dir_, ec);
    if (ec) throw IoError("cannot create '" + fs::absolute(tiles_dir_).string() + "': " + ec.message());
    for (const auto& e : fs::directory_iterator(tiles_dir_)) {  // a former build's tiles would join the metadata
      if (e.path().extension() == ".pcd") fs::remove(e.path());
    }
    trajectory_ = open(dir / "trajectory.csv");
    trajectory_ << hd::trajectory_csv_header() << '\n';
    keyframes_ = open(dir / "keyframes.csv");
    keyframes_ << "index,time,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg,points\n";
  }

  void trajectory(const hd::TrajectoryRow& row) {
    trajectory_ << hd::trajectory_csv_row(row) << '\n';
    rows_.push_back(row);
    ++source_counts_[row.source];
    if (!row.gnss) {
      if (!outage_start_ns_) outage_start_ns_ = row.time_ns;
      outage_end_ns_ = row.time_ns;
    } else if (outage_start_ns_) {
      outages_.emplace_back(*outage_start_ns_, outage_end_ns_);
      outage_start_ns_.reset();
    }
  }

  void keyframe(const hd::TrajectoryRow& row, std::uint64_t points) {
    const Pose3D& p = row.fused;
    keyframes_ << fmt::format("{},{},{:.4f},{:.4f},{:.4f},{:.5f},{:.5f},{:.5f},{}\n", keyframe_count_++,
                              csv_time(row.time_ns), p.x, p.y, p.z, p.roll * kDegPerRad, p.pitch * kDegPerRad,
                              p.yaw * kDegPerRad, points);
  }

  void tiles(const std::vector<hd::Tile>& tiles) {
    for (const hd::Tile& t : tiles) {
      if (t.points.empty()) continue;
      const std::string name = hd::tile_file_name(t);
      write_file_atomically(tiles_dir_ / name, [&](std::ostream& out) {
        if (const Status s = hd::write_pcd(out, t.points); !s) throw IoError(name + ": " + s.to_string());
      });
      files_.push_back({name, t.x_min_m, t.y_min_m});
      map_points_ += t.points.size();
      raster(t);
    }
  }

  /// The end of the drive: pointcloud_map.pcd (the tiles joined), the metadata and the bird's-eye image.
  void finish(const geodesy::MapFrameConfig& frame) {
    if (outage_start_ns_) outages_.emplace_back(*outage_start_ns_, outage_end_ns_);
    trajectory_.flush();
    keyframes_.flush();
    if (!trajectory_ || !keyframes_) throw IoError("writing '" + fs::absolute(dir_).string() + "' failed");
    std::sort(files_.begin(), files_.end(), [](const hd::TileFile& a, const hd::TileFile& b) {
      return std::pair(a.x_min_m, a.y_min_m) < std::pair(b.x_min_m, b.y_min_m);
    });
    write_file_atomically(dir_ / "pointcloud_map.pcd", [&](std::ostream& out) {
      out << hd::pcd_header(map_points_);
      for (const hd::TileFile& f : files_) {  // one tile in memory at a time
        std::ifstream in(tiles_dir_ / f.file_name, std::ios::binary);
        auto points = hd::read_pcd(in);
        if (!points) throw IoError(fs::absolute(tiles_dir_ / f.file_name).string() + ": " + points.status().to_string());
        if (const Status s = hd::write_pcd_points(out, *points); !s) throw IoError("pointcloud_map.pcd: " + s.to_string());
      }
    });
    write_file_atomically(tiles_dir_ / "pointcloud_map_metadata.yaml",
                          [&](std::ostream& out) { out << hd::tile_metadata_yaml(tile_config_, files_); });
    write_file_atomically(dir_ / "map_projector_info.yaml", [&](std::ostream& out) {
      if (frame.kind == geodesy::MapFrameConfig::Kind::kLocalEnu) {
        out << hd::map_projector_info_yaml(frame.origin.latitude_deg, frame.origin.longitude_deg, frame.origin.altitude_m);
      } else {
        // Autoware's UTM with the origin subtracted; a raw UTM map has no origin of its own to name.
        out << fmt::format("projector_type: {}\nvertical_datum: WGS84\nmap_origin:\n  latitude: {:.9f}\n"
                           "  longitude: {:.9f}\n  altitude: {:.4f}\n",
                           frame.subtract_origin ? "LocalCartesianUTM" : "UTM", frame.origin.latitude_deg,
                           frame.origin.longitude_deg, frame.origin.altitude_m);
      }
    });
    write_bev();
  }

  [[nodiscard]] std::uint64_t map_points() const noexcept { return map_points_; }
  /// The rows written to trajectory.csv (for the report: ~150 bytes a rotation).
  [[nodiscard]] const std::vector<hd::TrajectoryRow>& rows() const noexcept { return rows_; }
  [[nodiscard]] std::size_t tile_count() const noexcept { return files_.size(); }
  [[nodiscard]] const std::map<hd::PoseSource, std::uint64_t>& source_counts() const noexcept { return source_counts_; }
  [[nodiscard]] const std::vector<std::pair<TimestampNs, TimestampNs>>& outages() const noexcept { return outages_; }
  /// The bird's-eye image's extent: x_min, y_max [m] of its top-left corner.
  [[nodiscard]] std::pair<double, double> bev_origin() const noexcept { return bev_origin_; }
  /// Its size in pixels (0 x 0 when none was written).
  [[nodiscard]] std::pair<int, int> bev_size() const noexcept { return bev_size_; }

 private:
  static std::ofstream open(const fs::path& path) {
    std::ofstream out(path, std::ios::trunc);
    if (!out) throw IoError("cannot write '" + fs::absolute(path).string() + "'");
    return out;
  }

  /// Rasterises a tile (the brightest point per pixel; 0 = no point).
  void raster(const hd::Tile& t) {
    const int w = static_cast<int>(std::ceil(tile_config_.tile_size_x_m / kBevPixelM));
    const int h = static_cast<int>(std::ceil(tile_config_.tile_size_y_m / kBevPixelM));
    cv::Mat& m = rasters_[t.index];
    if (m.empty()) m = cv::Mat::zeros(h, w, CV_8UC1);
    for (const hd::MapPoint& p : t.points) {
      const int c = std::clamp(static_cast<int>((p.x - t.x_min_m) / kBevPixelM), 0, w - 1);
      const int r = std::clamp(h - 1 - static_cast<int>((p.y - t.y_min_m) / kBevPixelM), 0, h - 1);
      // Intensity 1..255 (0 is "empty"); stretched when the image is written.
      const auto v = static_cast<std::uint8_t>(std::clamp(1.0 + p.intensity, 1.0, 255.0));
      m.at<std::uint8_t>(r, c) = std::max(m.at<std::uint8_t>(r, c), v);
    }
  }

  void write_bev() {
    if (rasters_.empty()) return;
    std::int64_t ix0 = rasters_.begin()->first.ix, ix1 = ix0, iy0 = rasters_.begin()->first.iy, iy1 = iy0;
    for (const auto& [i, m] : rasters_) {
      ix0 = std::min(ix0, i.ix), ix1 = std::max(ix1, i.ix), iy0 = std::min(iy0, i.iy), iy1 = std::max(iy1, i.iy);
    }
    const int w = rasters_.begin()->second.cols, h = rasters_.begin()->second.rows;
    // A city-scale map (more than 2e8 pixels) has no one image: the tiles are the map.
    if (static_cast<double>(ix1 - ix0 + 1) * w * static_cast<double>(iy1 - iy0 + 1) * h > 2.0e8) return;
    const auto cols = static_cast<int>(ix1 - ix0 + 1), rows = static_cast<int>(iy1 - iy0 + 1);
    cv::Mat image = cv::Mat::zeros(rows * h, cols * w, CV_8UC1);
    for (const auto& [i, m] : rasters_) {
      m.copyTo(image(cv::Rect(static_cast<int>(i.ix - ix0) * w, static_cast<int>(iy1 - i.iy) * h, w, h)));
    }
    // Contrast: the 99th percentile of the occupied pixels becomes white, every occupied pixel at least dark grey;
    // a 3x3 maximum closes the gaps between the rings of a rotating LiDAR.
    std::array<std::uint64_t, 256> histogram{};
    std::uint64_t occupied = 0;
    for (int r = 0; r < image.rows; ++r) {
      for (int c = 0; c < image.cols; ++c) {
        const std::uint8_t v = image.at<std::uint8_t>(r, c);
        if (v > 0) ++histogram[v], ++occupied;
      }
    }
    int p99 = 1;
    for (std::uint64_t below = 0; p99 < 255 && below + histogram[static_cast<std::size_t>(p99)] < occupied * 99 / 100; ++p99) {
      below += histogram[static_cast<std::size_t>(p99)];
    }
    cv::Mat lut(1, 256, CV_8U);
    for (int v = 0; v < 256; ++v) lut.at<std::uint8_t>(v) = v == 0 ? 0 : static_cast<std::uint8_t>(std::min(255, 60 + 195 * v / p99));
    cv::LUT(image, lut, image);
    cv::dilate(image, image, cv::Mat::ones(3, 3, CV_8U));
    bev_size_ = {image.cols, image.rows};
    bev_origin_ = {static_cast<double>(ix0) * tile_config_.tile_size_x_m,
                   static_cast<double>(iy1 + 1) * tile_config_.tile_size_y_m};
    const fs::path path = dir_ / "map_bev.png";
    if (!cv::imwrite(path.string(), image)) throw IoError("cannot write '" + fs::absolute(path).string() + "'");
  }

  fs::path dir_, tiles_dir_;
  hd::TileMapConfig tile_config_;
  std::ofstream trajectory_, keyframes_;
  std::uint64_t keyframe_count_ = 0, map_points_ = 0;
  std::vector<hd::TrajectoryRow> rows_;
  std::vector<hd::TileFile> files_;
  std::map<hd::PoseSource, std::uint64_t> source_counts_;
  std::optional<TimestampNs> outage_start_ns_;
  TimestampNs outage_end_ns_ = 0;
  std::vector<std::pair<TimestampNs, TimestampNs>> outages_;  ///< runs of rows without a fix (agent clock)
  std::map<hd::TileIndex, cv::Mat> rasters_;
  std::pair<double, double> bev_origin_{0, 0};
  std::pair<int, int> bev_size_{0, 0};
};

/// The agent's fixes, CAN vehicle states and rotations into the builder. The agent calls fix() from its GNSS
/// thread, vehicle_state() from its CAN thread and rotation() from its detection thread; a rotation waits until
/// the fixes cover it (plus the deskew span) and CAN passed it, or those streams ended, so that the result
/// depends on the data only.
class MapBuildTap final : public edge::AgentTap {
 public:
  MapBuildTap(hd::MapBuilder& builder, MapWriter& writer, const Pose& T_base_lidar)
      : builder_(builder), writer_(writer), T_base_lidar_(T_base_lidar) {}

  void fix(TimestampNs stamp_ns, const Pose3D& T_map_body, const EgoState& ego) override {
    std::lock_guard lock(mutex_);
    pending_.push_back({stamp_ns, T_map_body, ego.position_covariance});
    cv_.notify_all();
  }

  void gnss_done() override {
    std::lock_guard lock(mutex_);
    gnss_done_ = true;
    cv_.notify_all();
  }

  void vehicle_state(const VehicleState& state) override {
    std::lock_guard lock(mutex_);
    pending_can_.push_back({state.header.sensor_stamp_ns, state.speed_mps, state.yaw_rate});
    cv_.notify_all();
  }

  void can_done() override {
    std::lock_guard lock(mutex_);
    can_done_ = true;
    cv_.notify_all();
  }

  void lidar_stopped(const std::string& message) override {
    std::lock_guard lock(mutex_);
    lidar_stopped_ = message;
  }
  /// Why the LiDAR recording stopped early (empty: it did not). Read after the agent ran.
  [[nodiscard]] std::string lidar_stopped_message() {
    std::lock_guard lock(mutex_);
    return lidar_stopped_;
  }

  void rotation(const lidar::PointCloud& cloud, std::span<const DetectedBox> boxes, TimestampNs gnss_ns) override {
    if (error_) return;
    try {
      ++rotations_;
      take_fixes_until(gnss_ns + kDeskewSpanNs);
      std::optional<hd::GnssFix> fix;
      std::optional<lidar::EgoMotion> motion;
      if (Result<Pose3D> p = buffer_.at(gnss_ns); p) {
        fix = hd::GnssFix{*p, hd::fix_covariance(nearest_covariance(gnss_ns), builder_.config())};
        if (Result<Pose3D> later = buffer_.at(gnss_ns + kDeskewSpanNs); later) {
          const Pose T_lidar0_lidar1 = (make_pose(*p) * T_base_lidar_).inverse() * (make_pose(*later) * T_base_lidar_);
          motion = lidar::ego_motion_between(T_lidar0_lidar1, to_seconds(kDeskewSpanNs));
          ++deskewed_gnss_;
        }
      }
      if (!motion) {
        if (const auto m = builder_.last_sensor_motion(); m) {
          motion = lidar::ego_motion_between(m->first, m->second);
          ++deskewed_odometry_;
        }
      }
      hd::ScanInput scan;
      scan.wheel = wheel_odometry(cloud.stamp_ns);
      if (previous_gnss_ns_ && fix) {
        if (Result<Pose3D> before = buffer_.at(*previous_gnss_ns_); before) {
          scan.motion_hint = make_pose(*before).inverse() * make_pose(fix->T_map_body);
        }
      }
      previous_gnss_ns_ = gnss_ns;
      scan.stamp_ns = cloud.stamp_ns;
      scan.boxes = boxes;
      scan.gnss = fix;
      lidar::PointCloud moved;
      const lidar::PointCloud* points = &cloud;
      if (motion) {
        moved = cloud;
        lidar::deskew(moved, *motion, cloud.stamp_ns);
        points = &moved;
      }
      scan.points.reserve(points->points.size());
      for (const lidar::LidarPoint& q : points->points) scan.points.push_back({q.x_m, q.y_m, q.z_m, q.intensity});
      if (const std::optional<hd::ScanOutput> out = builder_.add_scan(std::move(scan)); out) {
        writer_.trajectory(out->row);
        if (out->keyframe) writer_.keyframe(out->row, out->map_points);
      }
      writer_.tiles(builder_.take_finished_tiles());
      max_voxels_ = std::max(max_voxels_, builder_.voxels());
      buffer_.trim_before(gnss_ns - 2 * kNsPerSecond);
      while (recent_.size() > 1 && recent_[1].stamp_ns < gnss_ns - 2 * kNsPerSecond) recent_.pop_front();
    } catch (...) {
      error_ = std::current_exception();  // rethrown by the command once the agent stopped
    }
  }

  void rethrow_error() const {
    if (error_) std::rethrow_exception(error_);
  }
  [[nodiscard]] std::uint64_t rotations() const noexcept { return rotations_; }
  [[nodiscard]] std::uint64_t deskewed_gnss() const noexcept { return deskewed_gnss_; }
  [[nodiscard]] std::uint64_t deskewed_odometry() const noexcept { return deskewed_odometry_; }
  [[nodiscard]] std::size_t max_voxels() const noexcept { return max_voxels_; }
  [[nodiscard]] std::uint64_t fixes() const noexcept { return fixes_; }

 private:
  struct CanSample {
    TimestampNs stamp_ns = 0;
    double speed_mps = 0, yaw_rate_radps = 0;
  };
  struct Fix {
    TimestampNs stamp_ns = 0;
    Pose3D T_map_body;
    Covariance3 position_covariance{};
  };

  /// The CAN speed and yaw rate between the previous rotation and `stamp_ns` (agent clock), once CAN passed it:
  /// the mean of the states in the interval times its length. None without a state in it.
  std::optional<hd::WheelOdometry> wheel_odometry(TimestampNs stamp_ns) {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return can_done_ || (!pending_can_.empty() && pending_can_.back().stamp_ns >= stamp_ns); });
    const std::optional<TimestampNs> from = previous_stamp_ns_;
    previous_stamp_ns_ = stamp_ns;
    double speed = 0, yaw_rate = 0;
    int n = 0;
    while (!pending_can_.empty() && pending_can_.front().stamp_ns <= stamp_ns) {
      const CanSample c = pending_can_.front();
      pending_can_.pop_front();
      if (from && c.stamp_ns > *from) speed += c.speed_mps, yaw_rate += c.yaw_rate_radps, ++n;
    }
    if (!from || n == 0) return std::nullopt;
    const double dt_s = to_seconds(stamp_ns - *from);
    return hd::WheelOdometry{speed / n * dt_s, yaw_rate / n * dt_s};
  }

  void take_fixes_until(TimestampNs until_ns) {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return gnss_done_ || (!pending_.empty() && pending_.back().stamp_ns >= until_ns); });
    while (!pending_.empty() && pending_.front().stamp_ns <= until_ns) {
      const Fix f = pending_.front();
      pending_.pop_front();
      if (buffer_.add(f.stamp_ns, f.T_map_body)) {
        recent_.push_back(f);
        ++fixes_;
      }
    }
  }

  [[nodiscard]] Covariance3 nearest_covariance(TimestampNs stamp_ns) const {
    Covariance3 best{};
    DurationNs best_dt = -1;
    for (const Fix& f : recent_) {
      const DurationNs dt = std::abs(f.stamp_ns - stamp_ns);
      if (best_dt < 0 || dt < best_dt) best_dt = dt, best = f.position_covariance;
    }
    return best;
  }

  hd::MapBuilder& builder_;
  MapWriter& writer_;
  Pose T_base_lidar_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Fix> pending_;  ///< from the GNSS thread, not yet taken
  bool gnss_done_ = false;
  std::deque<CanSample> pending_can_;  ///< from the CAN thread, not yet taken
  bool can_done_ = false;
  std::optional<TimestampNs> previous_stamp_ns_;  ///< the previous rotation's stamp (agent clock)
  std::string lidar_stopped_;                     ///< lidar_stopped()
  edge::PoseBuffer buffer_;  ///< the fixes taken (detection thread only from here on)
  std::deque<Fix> recent_;   ///< their covariances
  std::exception_ptr error_;
  std::optional<TimestampNs> previous_gnss_ns_;  ///< the previous rotation's stamp on the GNSS clock
  std::uint64_t rotations_ = 0, deskewed_gnss_ = 0, deskewed_odometry_ = 0, fixes_ = 0;
  std::size_t max_voxels_ = 0;
};

double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

double max_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

/// report.html: the bird's-eye map scaled to the page with the trajectory over it (SVG in the image's pixels),
/// coloured by source; without an image the trajectory alone.
std::string report_html(const nlohmann::json& report, const std::vector<hd::TrajectoryRow>& rows,
                        std::pair<double, double> bev_origin, std::pair<int, int> bev_size) {
  const auto colour = [](hd::PoseSource s) {
    switch (s) {
      case hd::PoseSource::kFused: return "#43a047";
      case hd::PoseSource::kOdometryOnly: return "#ff9800";
      case hd::PoseSource::kGnssRejected: return "#e53935";
      case hd::PoseSource::kGnssOnly: return "#1e88e5";
    }
    return "#fff";
  };
  const bool has_image = bev_size.first > 0;
  double x_min = 1e300, x_max = -1e300, y_min = 1e300, y_max = -1e300;
  for (const auto& r : rows) {
    x_min = std::min(x_min, r.fused.x), x_max = std::max(x_max, r.fused.x);
    y_min = std::min(y_min, r.fused.y), y_max = std::max(y_max, r.fused.y);
  }
  const double x0 = has_image ? bev_origin.first : x_min - 20, y0 = has_image ? bev_origin.second : y_max + 20;
  const double w = has_image ? bev_size.first : (x_max - x_min + 40) / kBevPixelM;
  const double h = has_image ? bev_size.second : (y_max - y_min + 40) / kBevPixelM;
  const double stroke = std::max(w, h) / 300.0;  // a line a few pixels wide once scaled to the page
  std::string lines;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    lines += fmt::format("<line x1='{:.1f}' y1='{:.1f}' x2='{:.1f}' y2='{:.1f}' stroke='{}' stroke-width='{:.1f}'/>",
                         (rows[i - 1].fused.x - x0) / kBevPixelM, (y0 - rows[i - 1].fused.y) / kBevPixelM,
                         (rows[i].fused.x - x0) / kBevPixelM, (y0 - rows[i].fused.y) / kBevPixelM,
                         colour(rows[i].source), stroke);
  }
  std::string legend;
  for (const hd::PoseSource s : hd::kPoseSources) {
    const std::string name(hd::pose_source_name(s));
    legend += fmt::format("<span style='color:{}'>&#9632;</span> {} ({}) &nbsp; ", colour(s), name,
                          report["sources"].value(name, 0));
  }
  std::string outages;
  for (const auto& o : report["rows_without_gnss"]) {
    outages += fmt::format("<li>{:.1f} s to {:.1f} s of the drive</li>", o[0].get<double>(), o[1].get<double>());
  }
  const auto count = [&](const nlohmann::json& j) { return j.get<std::uint64_t>(); };
  return fmt::format(
      "<!doctype html><html><head><meta charset='utf-8'><title>CoopTraj map build: {agent}</title>"
      "<style>body{{font-family:sans-serif;margin:1em}} .map{{position:relative;background:#000}} "
      ".map img{{display:block;width:100%}} .map svg{{position:absolute;left:0;top:0;width:100%;height:100%}} "
      "td{{padding:0 1em}}</style></head>"
      "<body><h1>Point-cloud map of {agent}</h1>"
      "<table><tr><td>map points</td><td>{points}</td></tr><tr><td>tiles</td><td>{tiles}</td></tr>"
      "<tr><td>keyframes</td><td>{keyframes}</td></tr><tr><td>travelled</td><td>{travelled:.0f} m</td></tr>"
      "<tr><td>scans matched / failed</td><td>{matched} / {failed}</td></tr>"
      "<tr><td>GNSS fixes accepted / rejected / resets</td><td>{acc} / {rej} / {resets}</td></tr>"
      "<tr><td>build time</td><td>{wall:.1f} s for a {drive:.1f} s drive</td></tr></table>"
      "<p>Rows without a GNSS fix (bridged on odometry):</p><ul>{outages}</ul>"
      "<p>Trajectory by source: {legend}</p>"
      "<div class='map'>{img}<svg xmlns='http://www.w3.org/2000/svg' viewBox='0 0 {w:.0f} {h:.0f}' {box}>{lines}</svg>"
      "</div></body></html>",
      fmt::arg("agent", report["agent"].get<std::string>()), fmt::arg("legend", legend),
      fmt::arg("points", count(report["points"]["map"])), fmt::arg("tiles", count(report["tiles"])),
      fmt::arg("keyframes", count(report["keyframes"])), fmt::arg("travelled", report["travelled_m"].get<double>()),
      fmt::arg("matched", count(report["scan_matching"]["matched"])),
      fmt::arg("failed", count(report["scan_matching"]["failed"])), fmt::arg("acc", count(report["gnss"]["accepted"])),
      fmt::arg("rej", count(report["gnss"]["rejected"])), fmt::arg("resets", count(report["gnss"]["resets"])),
      fmt::arg("wall", report["timing"]["wall_s"].get<double>()), fmt::arg("drive", report["timing"]["drive_s"].get<double>()),
      fmt::arg("outages", outages.empty() ? "<li>none</li>" : outages),
      fmt::arg("img", has_image ? "<img src='map_bev.png' alt='bird&#39;s-eye intensity'>" : ""), fmt::arg("w", w),
      fmt::arg("h", h), fmt::arg("box", has_image ? "" : "style='position:static;height:auto'"), fmt::arg("lines", lines));
}

int run_build(const BuildOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = cpu_seconds();
  const hd::MapBuildConfig map_config = load_map_build_config(o);
  const edge::EdgeAgentConfig agent = config::load_file<edge::EdgeAgentConfig>(o.agent_config, {}, o.overrides);
  if (agent.source.kind != edge::SourceSection::Kind::kSensors) {
    throw ConfigError(fs::absolute(o.agent_config).string() +
                      ": source.kind: map build needs 'sensors' (a recorded LiDAR drive), got '" +
                      std::string(config::enum_name(edge::kSourceKindNames, agent.source.kind)) + "'");
  }
  const bool has_gnss = agent.sensors.gnss.input != edge::GnssSection::Input::kNone;
  const Pose T_base_lidar = make_pose(agent.agent.lidar_mount);
  const fs::path out_dir(o.out_dir);
  app::make_output_folder(out_dir, "--out");
  MapWriter writer(out_dir, map_config.tiles);
  hd::MapBuilder builder(map_config, T_base_lidar, has_gnss);
  const geodesy::MapFrame map_frame(app::map_frame_config(agent.map_frame));
  const std::optional<Pose3D> surveyed = has_gnss ? std::nullopt : edge::fixed_pose_in_map(agent.sensors.fixed_pose, map_frame);
  if (surveyed) builder.place_start(make_pose(*surveyed));
  MapBuildTap tap(builder, writer, T_base_lidar);
  edge::tap_agent_offline(agent, tap);
  tap.rethrow_error();
  writer.tiles(builder.take_all_tiles());
  writer.finish(app::map_frame_config(agent.map_frame));

  const std::vector<hd::TrajectoryRow>& rows = writer.rows();
  const hd::MapBuildCounts c = builder.counts();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double drive_s = rows.size() < 2 ? 0.0 : to_seconds(rows.back().time_ns - rows.front().time_ns);
  const TimestampNs first_ns = rows.empty() ? 0 : rows.front().time_ns;

  nlohmann::json report;
  report["agent"] = agent.agent.id;
  report["agent_config"] = fs::absolute(o.agent_config).string();
  report["rotations"] = tap.rotations();
  report["scans"] = c.scans;
  report["skipped_before_first_fix"] = c.skipped_before_first_fix;
  report["time_jumps"] = c.time_jumps;      // scans left out: stamp out of order or a jump beyond max_scan_gap_s
  report["gaps_bridged"] = c.gaps_bridged;  // real gaps in the recording the build continued across
  report["rows"] = rows.size();
  report["keyframes"] = c.keyframes;
  report["keyframe_distance_m"] = map_config.keyframe_distance_m;
  report["travelled_m"] = c.travelled_m;
  report["scan_matching"] = {{"matched", c.matched}, {"failed", c.match_failed}};
  report["wheel_odometry_scans"] = c.with_wheel_odometry;  // CAN speed and yaw rate fused into the odometry
  report["gnss"] = {{"available", has_gnss}, {"fixes", tap.fixes()}, {"accepted", c.gnss_accepted},
                    {"rejected", c.gnss_rejected}, {"resets", c.gnss_resets}, {"scans_without_fix", c.without_gnss}};
  nlohmann::json sources = nlohmann::json::object();
  for (const hd::PoseSource s : hd::kPoseSources) {
    const auto it = writer.source_counts().find(s);
    sources[std::string(hd::pose_source_name(s))] = it == writer.source_counts().end() ? 0 : it->second;
  }
  report["sources"] = sources;
  nlohmann::json without = nlohmann::json::array();
  for (const auto& [a, b] : writer.outages()) without.push_back({to_seconds(a - first_ns), to_seconds(b - first_ns)});
  report["rows_without_gnss"] = without;  // seconds from the first row
  report["deskew"] = {{"gnss", tap.deskewed_gnss()}, {"odometry", tap.deskewed_odometry()},
                      {"none", tap.rotations() - tap.deskewed_gnss() - tap.deskewed_odometry()}};
  report["points"] = {{"offered", c.points_in}, {"out_of_range", c.out_of_range},
                      {"in_detected_boxes", c.dynamic.in_detected_box}, {"kept", c.dynamic.kept},
                      {"seen_through_voxels", c.seen_through_voxels}, {"seen_through_points", c.seen_through_points},
                      {"map", writer.map_points()}};
  report["tiles"] = writer.tile_count();
  report["timing"] = {{"wall_s", wall_s}, {"cpu_s", cpu_seconds() - cpu0}, {"drive_s", drive_s},
                      {"real_time_factor", wall_s > 0 ? drive_s / wall_s : 0.0}};
  report["memory"] = {{"max_rss_mb", max_rss_mb()}, {"max_voxels", tap.max_voxels()}};
  nlohmann::json warnings = nlohmann::json::array();
  if (!has_gnss) {
    warnings.push_back(surveyed ? "no GNSS: mapped on odometry alone from the surveyed fixed_pose"
                                : "no GNSS: mapped on odometry alone; the map frame is the first scan's body frame");
  }
  if (has_gnss && c.gnss_accepted == 0) warnings.push_back("GNSS configured but no fix covered any scan");
  // Motion: how far the body got from where it started (a path length adds up the matching's jitter).
  double reach_m = 0;
  for (const hd::TrajectoryRow& r : rows) {
    reach_m = std::max(reach_m, std::hypot(r.fused.x - rows.front().fused.x, r.fused.y - rows.front().fused.y));
  }
  report["reach_m"] = reach_m;
  if (reach_m < map_config.keyframe_distance_m) {
    warnings.push_back(fmt::format("no motion: the body never got {:.1f} m from its start (at most {:.2f} m): one "
                                   "keyframe",
                                   map_config.keyframe_distance_m, reach_m));
  }
  if (const std::string stopped = tap.lidar_stopped_message(); !stopped.empty()) {
    warnings.push_back("the map covers only part of the drive: " + stopped);
  }
  if (c.time_jumps > 0) {
    warnings.push_back(fmt::format("{} scans left out for a stamp out of order or more than {:.1f} s after the last",
                                   c.time_jumps, map_config.max_scan_gap_s));
  }
  if (c.scans > 0 && c.match_failed * 10 > c.scans) {
    warnings.push_back(fmt::format("scan matching failed on {} of {} scans", c.match_failed, c.scans));
  }
  report["warnings"] = warnings;
  write_file_atomically(out_dir / "report.json", [&](std::ostream& out) { out << report.dump(2) << '\n'; });
  write_file_atomically(out_dir / "report.html", [&](std::ostream& out) {
    out << report_html(report, rows, writer.bev_origin(), writer.bev_size());
  });

  std::cerr << fmt::format(
      "map build: {} scans, {} keyframes, {:.0f} m, {} map points in {} tiles; matched {} / failed {}; GNSS {} "
      "accepted, {} rejected, {} scans without a fix; {:.1f} s ({:.1f}x real time) -> {}\n",
      c.scans, c.keyframes, c.travelled_m, writer.map_points(), writer.tile_count(), c.matched, c.match_failed,
      c.gnss_accepted, c.gnss_rejected, c.without_gnss, wall_s, wall_s > 0 ? drive_s / wall_s : 0.0,
      fs::absolute(out_dir).string());
  for (const auto& w : warnings) std::cerr << "warning: " << w.get<std::string>() << '\n';
  return exit_code::kOk;
}

}  // namespace

app::SubcommandAction add_map_build_command(CLI::App& map) {
  CLI::App* cmd = map.add_subcommand("build", "build a point-cloud map (PCD + Autoware tiles) from one agent's recorded drive");
  auto o = std::make_shared<BuildOptions>();
  cmd->add_option("-c,--config", o->agent_config, "the agent's config (edge_agent YAML, source.kind: sensors)")
      ->required();
  cmd->add_option("-s,--set", o->overrides, "override an agent key, e.g. --set lidar.path=drive.pcap (repeatable)");
  cmd->add_option("--map-config", o->map_config, "map build settings (a map_build: section, e.g. deploy/config/map_build.yaml; default built in)");
  cmd->add_option("--map-set", o->map_overrides,
                  "override a map build key, e.g. --map-set map_build.keyframe_distance_m=2 (repeatable)");
  cmd->add_option("--out", o->out_dir, "output folder (created; a former build's files are replaced)")->required();
  return [o]() { return run_build(*o); };
}

}  // namespace cooptraj::fusion
