#include "tick_writer.hpp"

#include "cooptraj/app/app.hpp"
#include "cooptraj/output/output_table.hpp"

namespace cooptraj::fusion {

TickWriter::TickWriter(const OutputSection& output) {
  app::make_output_folder(output.directory, "output.directory");
  const RotationConfig rotation{output.rotate_bytes, output.rotate_age_ns};
  if (output.tracks_csv) {
    tracks_csv_ = std::make_unique<RotatingFile>(output.directory / "tracks.csv", output::csv_header(), rotation);
  }
  if (output.tracks_jsonl) {
    tracks_jsonl_ = std::make_unique<RotatingFile>(output.directory / "tracks.jsonl", "", rotation);
  }
  if (output.detections_csv) {
    detections_csv_ =
        std::make_unique<RotatingFile>(output.directory / "detections.csv", detection_csv_header(), rotation);
  }
}

Status TickWriter::write(const engine::EngineTick& tick, const std::vector<MapDetection>& detections) {
  if (tracks_csv_) tracks_csv_->begin_batch(tick.fusion_ns);
  if (tracks_jsonl_) tracks_jsonl_->begin_batch(tick.fusion_ns);
  for (const auto& row : tick.rows) {
    if (tracks_csv_) tracks_csv_->write_line(output::csv_row(row));
    if (tracks_jsonl_) tracks_jsonl_->write_line(output::json_row(row));
  }
  if (detections_csv_) {
    detections_csv_->begin_batch(tick.fusion_ns);
    for (const auto& d : detections) detections_csv_->write_line(detection_csv_row(d));
  }
  rows_ += tick.rows.size();
  Status first = Status::ok();
  for (RotatingFile* f : {tracks_csv_.get(), tracks_jsonl_.get(), detections_csv_.get()}) {
    if (f == nullptr) continue;
    if (Status s = f->flush(); !s && first) first = s;
  }
  return first;
}

}  // namespace cooptraj::fusion
