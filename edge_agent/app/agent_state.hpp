#pragma once
/// @file agent_state.hpp
/// What the sensor agent's threads share: the raw sensor recording, the
/// counters the heartbeat reads, the pose buffer between the GNSS and the
/// detection thread, and the rotations on their way to detection.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>

#include "cooptraj/app/app.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/edge/pose_buffer.hpp"
#include "cooptraj/lidar/rotation_assembler.hpp"
#include "cooptraj/log/logging.hpp"
#include "cooptraj/sensor_bag/sensor_recorder.hpp"

namespace cooptraj::edge {

/// Raw sensor recording shared by the driver threads; the first error is logged once.
class Recording {
 public:
  explicit Recording(std::unique_ptr<sensor_bag::SensorRecorder> recorder) : recorder_(std::move(recorder)) {}
  /// Counts and logs (once) a failed write; packets the format cannot hold are only counted.
  void check(const Status& s) {
    if (s || s.code() == StatusCode::kInvalidArgument || s.code() == StatusCode::kOutOfRange) return;
    if (!failed_.exchange(true)) {
      log::get("edge_agent")->error("raw sensor recording stopped: {} (the bag keeps what was committed)", s.message());
    }
  }
  sensor_bag::SensorRecorder& operator*() { return *recorder_; }
  sensor_bag::SensorRecorder* operator->() { return recorder_.get(); }
  [[nodiscard]] bool failed() const { return failed_.load(); }

 private:
  std::unique_ptr<sensor_bag::SensorRecorder> recorder_;
  std::atomic<bool> failed_{false};
};

/// Counters every thread updates; read by the heartbeat.
struct AgentCounters {
  std::atomic<std::uint64_t> lidar_packets{0};
  std::atomic<std::uint64_t> lidar_bad_packets{0};
  std::atomic<std::uint64_t> lidar_kernel_drops{0};
  std::atomic<std::uint64_t> rotations{0};
  std::atomic<std::uint64_t> rotations_partial_skipped{0};
  std::atomic<std::uint64_t> rotations_dropped_queue{0};
  std::atomic<std::uint64_t> rotations_dropped_no_pose{0};
  std::atomic<std::uint64_t> detections_published{0};
  std::atomic<std::uint64_t> publish_failures{0};
  std::atomic<std::uint64_t> detect_ns_total{0};
  std::atomic<std::uint64_t> detect_ns_max{0};
  std::atomic<std::uint64_t> gnss_samples{0};
  std::atomic<std::uint64_t> gnss_bad{0};       ///< positions the ego-state builder rejected (no fix, NaN)
  std::atomic<std::uint64_t> gnss_problems{0};  ///< malformed rows, bad checksums, truncated messages
  std::atomic<std::uint64_t> ego_published{0};
  std::atomic<std::uint64_t> poses_rejected{0};
  std::atomic<std::uint64_t> pose_duplicates{0};
  std::atomic<std::uint64_t> can_frames{0};
  std::atomic<std::uint64_t> can_bad{0};
  std::atomic<std::uint64_t> can_rejected{0};         ///< bad log lines / short socket reads (the bus counts them)
  std::atomic<std::uint64_t> lidar_source_errors{0};  ///< truncated and damaged records, read errors (the source counts them)
  std::atomic<std::uint64_t> vehicle_published{0};
};

/// The pose buffer shared by the GNSS thread (writer) and the detection thread.
class SharedPoses {
 public:
  /// Waits end early when `stop` is raised.
  SharedPoses(PoseBufferConfig config, const app::StopToken& stop) : buffer_(config), stop_(stop) {}

  Status add(TimestampNs stamp_ns, const Pose3D& pose, bool lossless) {
    std::unique_lock lock(mutex_);
    // As fast as possible: wait for the detection thread to use up old poses
    // instead of evicting ones it still needs.
    while (lossless && buffer_.full() && !consumer_done_ && !stop_.requested()) {
      cv_.wait_for(lock, std::chrono::milliseconds(20));
    }
    Status s = buffer_.add(stamp_ns, pose);
    cv_.notify_all();
    return s;
  }

  /// Waits up to `timeout` until `stamp_ns` is no longer ahead of the data
  /// (or the GNSS source ended), then looks it up.
  Result<Pose3D> wait_and_lookup(TimestampNs stamp_ns, DurationNs timeout_ns) {
    std::unique_lock lock(mutex_);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout_ns);
    cv_.wait_until(lock, deadline, [&] {
      const PoseCoverage c = buffer_.coverage(stamp_ns);
      return producer_done_ || stop_.requested() || (c != PoseCoverage::kAfterNewest && c != PoseCoverage::kEmpty);
    });
    return buffer_.at(stamp_ns);
  }

  /// Looks up without waiting (deskew motion).
  Result<Pose3D> lookup(TimestampNs stamp_ns) {
    std::lock_guard lock(mutex_);
    return buffer_.at(stamp_ns);
  }

  void trim_before(TimestampNs stamp_ns) {
    std::lock_guard lock(mutex_);
    buffer_.trim_before(stamp_ns);
    cv_.notify_all();
  }
  void producer_done() {
    std::lock_guard lock(mutex_);
    producer_done_ = true;
    cv_.notify_all();
  }
  void consumer_done() {
    std::lock_guard lock(mutex_);
    consumer_done_ = true;
    cv_.notify_all();
  }
  PoseBufferStats stats() {
    std::lock_guard lock(mutex_);
    return buffer_.stats();
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  PoseBuffer buffer_;
  const app::StopToken& stop_;
  bool producer_done_ = false;
  bool consumer_done_ = false;
};

/// One rotation on its way to detection.
struct RotationJob {
  lidar::Rotation rotation;
  TimestampNs receive_ns = 0;  ///< receipt (recorded or live) of the packet that completed it
};

}  // namespace cooptraj::edge
