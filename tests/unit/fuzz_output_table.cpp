// libFuzzer harness: arbitrary bytes as the paper's output table (CSV or JSON
// lines, as postprocess, eval and frenet read it). A status or skipped,
// reported rows are the documented answers to bad input; every accepted row
// has finite numbers, and the rows written again as CSV and as JSON lines
// read back as the same rows (count, ID and time).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/output/output_table.hpp"

namespace {
using cooptraj::output::OutputRow;

void fail(const char* what) {
  std::fprintf(stderr, "fuzz_output_table invariant broken: %s\n", what);
  std::abort();
}

bool finite(const std::optional<double>& v) { return !v || std::isfinite(*v); }

void check_rows(const std::vector<OutputRow>& rows) {
  for (const OutputRow& r : rows) {
    for (double v : {r.pos_x_sv_m, r.pos_y_sv_m, r.heading_sv_m_deg, r.dim_x_sv, r.dim_y_sv, r.dim_z_sv, r.speed_sv,
                     r.pos_z_sv_m, r.vel_x_sv_m, r.vel_y_sv_m, r.yaw_rate_sv_deg, r.score}) {
      if (!std::isfinite(v)) fail("accepted row with a non-finite number");
    }
    for (const auto& v : {r.distance_sv, r.pos_x_sv_f, r.pos_y_sv_f, r.acc_sv, r.closest_distance_longitudinal,
                          r.closest_distance_lateral}) {
      if (!finite(v)) fail("accepted row with a non-finite optional number");
    }
  }
}

void check_same(const std::vector<OutputRow>& a, const std::vector<OutputRow>& b, const char* what) {
  if (a.size() != b.size()) fail(what);
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].id != b[i].id || a[i].time_ns != b[i].time_ns) fail(what);
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cooptraj::output;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  ReadReport report;
  const auto rows = read_table(in, "fuzz.csv", report);
  if (!rows) {
    if (rows.status().message().empty()) fail("error without a message");
    return 0;
  }
  if (report.rows != rows.value().size()) fail("report.rows is not the number of rows returned");
  if (report.problems.size() > ReadReport::kMaxProblems) fail("more problems kept than kMaxProblems");
  check_rows(rows.value());
  if (rows.value().size() > 50) return 0;  // round trips only for small tables: exec/s

  std::string csv = csv_header(report.extra_columns) + "\n";
  for (const OutputRow& r : rows.value()) csv += csv_row(r, report.extra_columns) + "\n";
  std::istringstream csv_in(csv);
  ReadReport csv_report;
  const auto csv_back = read_csv(csv_in, "back.csv", csv_report);
  if (!csv_back) fail("the table written as CSV does not read back");
  if (csv_report.skipped != 0) fail("a written CSV row was skipped");
  check_same(rows.value(), csv_back.value(), "CSV round trip changed the rows");

  if (rows.value().empty()) return 0;
  std::string jsonl;
  for (const OutputRow& r : rows.value()) jsonl += json_row(r) + "\n";
  std::istringstream json_in(jsonl);
  ReadReport json_report;
  const auto json_back = read_jsonl(json_in, "back.jsonl", json_report);
  if (!json_back) fail("the table written as JSON lines does not read back");
  if (json_report.skipped != 0) fail("a written JSON line was skipped");
  check_same(rows.value(), json_back.value(), "JSON lines round trip changed the rows");
  return 0;
}
