#pragma once
/// @file tick_writer.hpp
/// Writes the fusion server's tables, one tick at a time: tracks.csv (the
/// paper's output table), tracks.jsonl (the same rows as JSON lines) and
/// detections.csv (every received box in the map frame), each rotated by size
/// or data age and flushed after every tick, so a crash leaves every finished
/// tick readable. Shared by the daemon's output thread and the batch mode.

#include <memory>
#include <vector>

#include "cooptraj/engine/fusion_engine.hpp"
#include "cooptraj/fusion/detection_table.hpp"
#include "fusion_server_app.hpp"
#include "rotating_file.hpp"

namespace cooptraj::fusion {

class TickWriter {
 public:
  /// Creates output.directory and the enabled files; throws cooptraj::IoError naming a file it cannot create.
  explicit TickWriter(const OutputSection& output);

  /// Appends the rows of `tick` and the boxes received since the previous one;
  /// kIoError (e.g. disk full) naming the file when a write failed.
  Status write(const engine::EngineTick& tick, const std::vector<MapDetection>& detections);

  /// Rows written so far.
  [[nodiscard]] std::uint64_t rows() const noexcept { return rows_; }

 private:
  std::unique_ptr<RotatingFile> tracks_csv_;
  std::unique_ptr<RotatingFile> tracks_jsonl_;
  std::unique_ptr<RotatingFile> detections_csv_;
  std::uint64_t rows_ = 0;
};

}  // namespace cooptraj::fusion
