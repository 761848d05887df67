// `fusion_server compare A.csv B.csv [--max-distance M] [--json OUT] [--min-paired F]`:
// e.g. a live run's tracks.csv against the batch processing of its recordings.
#include "cmd_compare.hpp"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cmd_postprocess.hpp"
#include "cooptraj/app/number_check.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/metrics/table_compare.hpp"

namespace cooptraj::fusion {

app::SubcommandAction add_compare_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand("compare", "how far two output tables of one drive agree (rows paired per instant)");
  struct Options {
    std::string a, b, json;
    double max_distance_m = 1.0;
    double min_paired = 0.0;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("a", o->a, "first table (tracks.csv)")->required();
  cmd->add_option("b", o->b, "second table (tracks.csv)")->required();
  cmd->add_option("--max-distance", o->max_distance_m, "gate for pairing rows [m] (default 1.0)")
      ->check(app::finite_above(0.0, 1e6));
  cmd->add_option("--json", o->json, "write the comparison as JSON");
  cmd->add_option("--min-paired", o->min_paired,
                  "exit 1 unless at least this fraction of the rows of each table is paired (0..1)")
      ->check(app::finite_number(0.0, 1.0));
  return [o]() -> int {
    output::ReadReport report_a, report_b;
    const auto a = read_table_file(o->a, report_a);
    const auto b = read_table_file(o->b, report_b);
    metrics::TableCompareConfig config;
    config.max_distance_m = o->max_distance_m;
    const metrics::TableComparison c = metrics::compare_tables(a, b, config);
    std::printf("A %s: %llu rows, %llu tracks, %llu instants\n", o->a.c_str(), static_cast<unsigned long long>(c.rows_a),
                static_cast<unsigned long long>(c.tracks_a), static_cast<unsigned long long>(c.instants_a));
    std::printf("B %s: %llu rows, %llu tracks, %llu instants\n", o->b.c_str(), static_cast<unsigned long long>(c.rows_b),
                static_cast<unsigned long long>(c.tracks_b), static_cast<unsigned long long>(c.instants_b));
    std::printf("paired within %.2f m: %.2f %% of A, %.2f %% of B; position difference p50 %.3f m, p95 %.3f m, max "
                "%.3f m; speed p95 %.3f m/s; id pairing changes %llu\n",
                o->max_distance_m, 100.0 * c.fraction_a_paired(), 100.0 * c.fraction_b_paired(), c.position_diff_p50_m,
                c.position_diff_p95_m, c.position_diff_max_m, c.speed_diff_p95_mps,
                static_cast<unsigned long long>(c.id_changes));
    if (!o->json.empty()) {
      const nlohmann::json j = {{"a", o->a},
                                {"b", o->b},
                                {"max_distance_m", o->max_distance_m},
                                {"rows_a", c.rows_a},
                                {"rows_b", c.rows_b},
                                {"tracks_a", c.tracks_a},
                                {"tracks_b", c.tracks_b},
                                {"instants_a", c.instants_a},
                                {"instants_b", c.instants_b},
                                {"instants_common", c.instants_common},
                                {"paired", c.paired},
                                {"fraction_a_paired", c.fraction_a_paired()},
                                {"fraction_b_paired", c.fraction_b_paired()},
                                {"position_diff_p50_m", c.position_diff_p50_m},
                                {"position_diff_p95_m", c.position_diff_p95_m},
                                {"position_diff_max_m", c.position_diff_max_m},
                                {"speed_diff_p95_mps", c.speed_diff_p95_mps},
                                {"id_changes", c.id_changes}};
      std::ofstream out(o->json);
      if (!(out << j.dump(2) << '\n')) throw IoError("cannot write '" + o->json + "'");
    }
    const bool ok = c.fraction_a_paired() >= o->min_paired && c.fraction_b_paired() >= o->min_paired;
    return ok ? exit_code::kOk : 1;
  };
}

}  // namespace cooptraj::fusion
