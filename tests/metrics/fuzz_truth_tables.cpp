// libFuzzer harness: arbitrary bytes through every truth-table reader of the
// evaluations (ground truth, truth vehicles / agents, clutter, detections;
// lenient and strict). A status or a skipped row is the documented answer to
// bad input; every accepted row has finite numbers (and non-negative box
// sizes where the reader promises it), and ground truth written again reads
// back as the same rows.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "cooptraj/metrics/detection_eval.hpp"
#include "cooptraj/metrics/ground_truth.hpp"

namespace {
void fail(const char* what) {
  std::fprintf(stderr, "fuzz_truth_tables invariant broken: %s\n", what);
  std::abort();
}

void finite(std::initializer_list<double> values, const char* table) {
  for (double v : values) {
    if (!std::isfinite(v)) fail(table);
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cooptraj::metrics;
  const std::string text(reinterpret_cast<const char*>(data), size);
  {
    std::istringstream in(text);
    GroundTruthReadReport report;
    const auto rows = read_ground_truth_csv(in, "gt.csv", report);
    if (rows) {
      if (report.rows != rows.value().size()) fail("ground truth report.rows is not the rows returned");
      std::string csv = ground_truth_csv_header() + "\n";
      for (const GroundTruthRow& r : rows.value()) {
        finite({r.x_m, r.y_m, r.z_m, r.length_m, r.width_m, r.height_m, r.heading_deg, r.speed_mps}, "ground truth");
        if (r.length_m < 0 || r.width_m < 0 || r.height_m < 0) fail("ground truth row with a negative size");
        csv += ground_truth_csv_row(r) + "\n";
      }
      if (rows.value().size() <= 50) {
        std::istringstream back_in(csv);
        GroundTruthReadReport back_report;
        const auto back = read_ground_truth_csv(back_in, "back.csv", back_report);
        if (!back || back_report.skipped != 0 || back.value().size() != rows.value().size()) {
          fail("ground truth written again does not read back");
        }
        for (std::size_t i = 0; i < rows.value().size(); ++i) {
          if (back.value()[i].id != rows.value()[i].id || back.value()[i].time_ns != rows.value()[i].time_ns) {
            fail("ground truth round trip changed a row");
          }
        }
      }
    }
  }
  std::size_t skipped = 0;
  {
    std::istringstream in(text);
    if (const auto rows = read_truth_vehicles(in, "truth_vehicles.csv", skipped)) {
      for (const auto& v : rows.value()) finite({v.x_m, v.y_m, v.z_m, v.heading_deg, v.length_m, v.width_m, v.height_m}, "truth vehicles");
    }
  }
  for (int strict = 0; strict < 2; ++strict) {
    std::istringstream agents_in(text);
    const auto agents = strict ? read_truth_agents_strict(agents_in, "truth_agents.csv")
                               : read_truth_agents(agents_in, "truth_agents.csv", skipped);
    if (agents) {
      for (const auto& a : agents.value()) {
        finite({a.x_m, a.y_m, a.z_m, a.roll_deg, a.pitch_deg, a.heading_deg, a.clock_offset_s}, "truth agents");
        if (a.agent.empty()) fail("truth agent without a name");
      }
    }
    std::istringstream clutter_in(text);
    const auto clutter = strict ? read_clutter_strict(clutter_in, "clutter.csv") : read_clutter(clutter_in, "clutter.csv", skipped);
    if (clutter) {
      for (const auto& c : clutter.value()) {
        finite({c.x_m, c.y_m, c.z_m, c.heading_deg, c.length_m, c.width_m, c.height_m}, "clutter");
        if (c.length_m < 0 || c.width_m < 0 || c.height_m < 0) fail("clutter with a negative size");
      }
    }
  }
  {
    std::istringstream in(text);
    if (const auto rows = read_detections(in, "detections.csv", skipped)) {
      for (const auto& d : rows.value()) {
        finite({d.x_m, d.y_m, d.z_m, d.length_m, d.width_m, d.height_m, d.yaw_rad, d.score}, "detections");
      }
    }
  }
  return 0;
}
