// `fusion_server postprocess-eval`: ground truth -> corruption -> postprocess -> metrics.

#include "cmd_postprocess_eval.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "atomic_file.hpp"
#include "cmd_postprocess.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/metrics/ground_truth.hpp"
#include "cooptraj/postprocess/evaluation.hpp"

namespace cooptraj::fusion {

namespace {

void write_text(const std::filesystem::path& path, const std::string& text) {
  write_file_atomically(path, [&](std::ostream& out) { out << text << '\n'; });
}

std::string fmt(double v, const char* f = "%.3f") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

std::vector<output::OutputRow> read_truth_table(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open ground truth '" + std::filesystem::absolute(path).string() + "'");
  std::string header;
  std::getline(in, header);
  const bool simulator = header.find("x_m") != std::string::npos && header.find("pos_x_sv_m") == std::string::npos;
  if (!simulator) {
    output::ReadReport rr;
    return read_table_file(path, rr);
  }
  in.clear();
  in.seekg(0);
  metrics::GroundTruthReadReport report;
  auto truth = metrics::read_ground_truth_csv(in, path.string(), report);
  if (!truth) throw IoError(truth.status().message());
  std::vector<output::OutputRow> rows;
  for (const metrics::GroundTruthRow& g : *truth) {
    if (g.object_class == ObjectClass::kCar || g.object_class == ObjectClass::kTruck) {
      rows.push_back(metrics::as_output_row(g));
    }
  }
  std::sort(rows.begin(), rows.end(),
            [](const auto& a, const auto& b) { return a.time_ns != b.time_ns ? a.time_ns < b.time_ns : a.id < b.id; });
  return rows;
}

int run_postprocess_eval(const PostprocessEvalOptions& options) {
  if (options.out_dir.empty()) throw ConfigError("postprocess-eval: --out is required");
  const auto config = load_postprocess_config(options.config, options.overrides);
  app::make_output_folder(options.out_dir, "--out");

  std::vector<output::OutputRow> truth;
  std::optional<std::uint64_t> lead = options.lead_id, reference = options.reference_id;
  std::shared_ptr<const postprocess::ConstantCurvatureRoad> road;
  if (options.truth.empty()) {
    postprocess::GroundTruthConfig gcfg;
    gcfg.seed = options.seed;
    auto gt = postprocess::generate_ground_truth(gcfg);
    truth = std::move(gt.rows);
    lead = gt.lead_id;
    reference = gt.reference_id;
    road = gt.road;
    write_table_file(options.out_dir / "truth.csv", truth, {});
  } else {
    if (options.use_road_frame) throw ConfigError("postprocess-eval: --road-frame needs the synthetic scenario");
    truth = read_truth_table(options.truth);
  }
  postprocess::CorruptionConfig ccfg;
  ccfg.seed = options.seed + 1000;
  const auto corrupted = postprocess::corrupt(truth, ccfg, reference);
  if (options.paper_columns) {
    write_file_atomically(options.out_dir / "corrupted.csv", [&](std::ostream& out) {
      out << output::paper_csv_header() << '\n';
      for (const auto& r : corrupted.rows) out << output::paper_csv_row(r) << '\n';
    });
  } else {
    write_table_file(options.out_dir / "corrupted.csv", corrupted.rows, {});
  }

  // The same path as `fusion_server postprocess`: CSV in, CSV out.
  output::ReadReport read;
  const auto input = read_table_file(options.out_dir / "corrupted.csv", read);
  const auto result = postprocess::postprocess(input, read.extra_columns, config,
                                               options.use_road_frame ? road.get() : nullptr);
  write_table_file(options.out_dir / "refined.csv", result.rows, result.extra_columns);
  write_text(options.out_dir / "report.json", postprocess::report_to_json(result.report));
  output::ReadReport read_back;
  const auto refined = read_table_file(options.out_dir / "refined.csv", read_back);

  const auto m = postprocess::evaluate(truth, corrupted, refined, lead, reference);
  write_text(options.out_dir / "metrics.json", postprocess::metrics_to_json(m));

  struct Line {
    std::string name, before, after, goal;
    bool pass;
  };
  std::vector<Line> lines;
  lines.push_back({"position RMSE [m]", fmt(m.position_rmse_before_m), fmt(m.position_rmse_after_m),
                   ">= 50% lower (" + fmt(100 * m.position_rmse_reduction, "%.1f") + "%)",
                   m.position_rmse_reduction >= 0.5});
  lines.push_back({"speed RMSE [m/s]", fmt(m.speed_rmse_before_mps), fmt(m.speed_rmse_after_mps), "-", true});
  lines.push_back({"heading RMSE [deg]", fmt(m.heading_rmse_before_deg), fmt(m.heading_rmse_after_deg), "-", true});
  lines.push_back({"outlier recall", "-",
                   fmt(m.outlier_recall) + " (" + std::to_string(m.outliers_detected) + "/" +
                       std::to_string(m.outliers_injected) + ")",
                   ">= 0.95", m.outlier_recall >= 0.95});
  lines.push_back({"outliers within 1 m of truth", "-",
                   fmt(m.outlier_corrected_rate) + " (" + std::to_string(m.outliers_corrected) + "/" +
                       std::to_string(m.outliers_injected) + ")",
                   ">= 0.95", m.outlier_corrected_rate >= 0.95});
  lines.push_back({"false-alarm rate", "-",
                   fmt(m.false_alarm_rate, "%.4f") + " (" + std::to_string(m.false_alarms) + "/" +
                       std::to_string(m.clean_rows) + ")",
                   "<= 0.01", m.false_alarm_rate <= 0.01});
  lines.push_back({"cuts re-linked", "-",
                   fmt(m.relink_rate) + " (" + std::to_string(m.cuts_relinked) + "/" + std::to_string(m.cuts) + ")",
                   ">= 0.90", m.relink_rate >= 0.9});
  lines.push_back({"false links", "-", std::to_string(m.false_links), "0", m.false_links == 0});
  lines.push_back({"re-entries linked", "-", std::to_string(m.reentries_linked), "-", true});
  lines.push_back({"gap rows filled", std::to_string(m.gap_rows_truth), std::to_string(m.gap_rows_filled), "-", true});
  lines.push_back({"gap error RMSE / max [m]", "-", fmt(m.gap_rmse_m) + " / " + fmt(m.gap_max_error_m), "-", true});
  if (m.lead_max_distance_error_after_m) {
    lines.push_back({"lead max distance error [m]",
                     m.lead_max_distance_error_before_m ? fmt(*m.lead_max_distance_error_before_m) : "-",
                     fmt(*m.lead_max_distance_error_after_m),
                     "< 1 (mean gap " + fmt(m.lead_mean_distance_m.value_or(0), "%.1f") + " m)",
                     *m.lead_max_distance_error_after_m < 1.0});
  }
  bool all = true;
  std::printf("%-30s %14s %22s %-28s %s\n", "metric", "before", "after", "goal", "");
  for (const auto& l : lines) {
    all = all && l.pass;
    std::printf("%-30s %14s %22s %-28s %s\n", l.name.c_str(), l.before.c_str(), l.after.c_str(), l.goal.c_str(),
                l.goal == "-" ? "" : (l.pass ? "ok" : "MISSED"));
  }
  std::printf("files in %s: %scorrupted.csv refined.csv report.json metrics.json\n", options.out_dir.string().c_str(),
              options.truth.empty() ? "truth.csv " : "");
  return all ? exit_code::kOk : exit_code::kFailure;
}

app::SubcommandAction add_postprocess_eval_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand("postprocess-eval",
                                        "measure postprocess against ground truth after tracker-like corruption");
  auto options = std::make_shared<PostprocessEvalOptions>();
  cmd->add_option("--out", options->out_dir, "output directory")->required();
  cmd->add_option("--seed", options->seed, "scenario seed (corruption uses seed + 1000)");
  cmd->add_option("--truth", options->truth,
                  "ground truth: a table in the paper's columns, or cooptraj-sim's truth_vehicles.csv (its cars and "
                  "trucks); default: the synthetic scenario");
  cmd->add_option("--lead-id", options->lead_id, "with --truth: id of the followed vehicle (CAV1)");
  cmd->add_option("--reference-id", options->reference_id,
                  "with --truth: id of the following vehicle (CAV2, kept exact, left out of the input)");
  cmd->add_flag("--road-frame", options->use_road_frame,
                "synthetic only: use the scenario's analytic road as the map (as postprocess --map would)");
  cmd->add_flag("--paper-columns", options->paper_columns,
                "post-process the corrupted table in the paper's 18 columns only (CoopTraj's extras dropped)");
  cmd->add_option("-c,--config", options->config, "YAML file with a 'postprocess' section");
  cmd->add_option("-s,--set", options->overrides, "override a config key (repeatable)");
  return [options]() -> int { return run_postprocess_eval(*options); };
}

}  // namespace cooptraj::fusion
