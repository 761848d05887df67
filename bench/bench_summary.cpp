// cooptraj_bench_summary: Google Benchmark JSON output -> one summary file
// of speed records, each case next to its baseline from the same run.
//
//   cooptraj_bench_summary [--out SUMMARY.json] [--extra RECORDS.json]... BENCH.json...
//
// Every BENCH.json is a file written with --benchmark_format=json or
// --benchmark_out=. A case `X` that is not itself a baseline becomes the record
//   {"name": X, "value": real time per op, "unit": "<time unit>/op",
//    "baseline": "<name>" | null, "baseline_value": ..., "ratio": ...}
// where the baseline is the case `X__baseline_<name>` (for a case with
// arguments, `F__baseline_<name>/args` is the baseline of `F/args`), its value
// is in the unit of X, and ratio = baseline_value / value: the speed-up, > 1
// when ours is faster. One op is one item when the case calls
// SetItemsProcessed, one iteration otherwise. With repetitions, the median
// over the repetitions is used.
//
// Each --extra file is a JSON list of records in the same schema (written by
// other tools, e.g. a throughput run); they are appended after the benchmark
// records. The summary is also printed as a table on stdout.
//
// Exit codes: 0 ok; 1 a benchmark reported an error (the summary is still
// written, with value null) or the output could not be written; 2 a bad
// command line or a missing or malformed input file (one line naming it).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "cooptraj/common/error.hpp"

namespace {

using nlohmann::json;

constexpr std::string_view kProgram = "cooptraj_bench_summary";
constexpr std::string_view kBaselineTag = "__baseline_";

/// One line of the summary (the schema of summary.json).
struct Record {
  std::string name;
  std::optional<double> value;  ///< in `unit`; null when the case failed
  std::string unit;             ///< e.g. "ns/op"
  std::optional<std::string> baseline;
  std::optional<double> baseline_value;  ///< in `unit`
  std::optional<double> ratio;           ///< baseline_value / value
};

/// One benchmark case after its repetitions are reduced to one number.
struct Measurement {
  std::string name;                      ///< run name, e.g. "iou_bev_rotated"
  std::string source;                    ///< the file it came from
  std::optional<double> seconds_per_op;  ///< null when the case reported an error
  std::string time_unit;                 ///< the unit Google Benchmark reported in
  std::string error;                     ///< the benchmark's own error message
};

struct Options {
  std::string out_path;  ///< empty: print only
  std::vector<std::string> inputs;
  std::vector<std::string> extras;
};

/// A bad command line: reported with the usage text.
class UsageError : public cooptraj::ConfigError {
 public:
  explicit UsageError(const std::string& what) : cooptraj::ConfigError(what) {}
};

const char* const kUsage =
    "usage: cooptraj_bench_summary [--out SUMMARY.json] [--extra RECORDS.json]... BENCH.json...\n";

Options parse_command_line(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const auto value_of = [&](std::string_view flag) -> std::string {
      if (i + 1 >= argc) throw UsageError(std::string(flag) + " needs a file name");
      return argv[++i];
    };
    if (arg == "-h" || arg == "--help") {
      std::cout << kUsage;
      std::exit(cooptraj::exit_code::kOk);
    } else if (arg == "--out") {
      options.out_path = value_of(arg);
    } else if (arg == "--extra") {
      options.extras.push_back(value_of(arg));
    } else if (arg.starts_with("-")) {
      throw UsageError("unknown option '" + std::string(arg) + "'");
    } else {
      options.inputs.emplace_back(arg);
    }
  }
  if (options.inputs.empty() && options.extras.empty()) {
    throw UsageError("no benchmark output given");
  }
  return options;
}

json read_json_file(const std::string& path, std::string_view what) {
  std::ifstream in(path);
  if (!in) throw cooptraj::ConfigError("cannot open " + std::string(what) + " '" + path + "'");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw cooptraj::ConfigError(std::string(what) + " '" + path + "' is not valid JSON: " + e.what());
  }
}

/// Seconds per unit of Google Benchmark's "time_unit".
double seconds_per(const std::string& time_unit, const std::string& where) {
  if (time_unit == "ns") return 1e-9;
  if (time_unit == "us") return 1e-6;
  if (time_unit == "ms") return 1e-3;
  if (time_unit == "s") return 1.0;
  throw cooptraj::ConfigError(where + ": unknown time_unit '" + time_unit + "'");
}

double number_at(const json& entry, const char* key, const std::string& where) {
  const auto it = entry.find(key);
  if (it == entry.end() || !it->is_number()) {
    throw cooptraj::ConfigError(where + ": missing or non-numeric '" + key + "'");
  }
  return it->get<double>();
}

/// Real time of one op [s] of one benchmark entry. `items_per_second` is a
/// rate over CPU time (real time for a `/real_time` case), so items per
/// iteration = items_per_second * that time per iteration.
double seconds_per_op(const json& entry, const std::string& run_name, const std::string& where) {
  const double unit_s = seconds_per(entry.value("time_unit", std::string("ns")), where);
  const double real_s = number_at(entry, "real_time", where) * unit_s;
  const auto items = entry.find("items_per_second");
  if (items == entry.end()) return real_s;
  const bool rate_over_real = run_name.ends_with("/real_time") || run_name.find("/real_time/") != std::string::npos;
  const double rate_time_s = rate_over_real ? real_s : number_at(entry, "cpu_time", where) * unit_s;
  const double items_per_iteration = items->get<double>() * rate_time_s;
  if (!(items_per_iteration > 0.0)) {
    throw cooptraj::ConfigError(where + ": items_per_second is not > 0");
  }
  return real_s / items_per_iteration;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

/// The cases of one Google Benchmark JSON file, in the order they ran.
std::vector<Measurement> read_benchmark_file(const std::string& path) {
  const json root = read_json_file(path, "benchmark output");
  const auto list = root.find("benchmarks");
  if (!root.is_object() || list == root.end() || !list->is_array()) {
    throw cooptraj::ConfigError("benchmark output '" + path +
                                "' has no \"benchmarks\" list (not --benchmark_format=json?)");
  }
  struct Runs {
    std::vector<double> iterations;             // one per repetition
    std::map<std::string, double> aggregates;   // "median", "mean", ...
    std::string time_unit = "ns";
    std::string error;
  };
  std::vector<std::string> order;
  std::map<std::string, Runs> runs;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const json& entry = (*list)[i];
    const std::string where = path + ": benchmarks[" + std::to_string(i) + "]";
    if (!entry.is_object() || !entry.contains("name") || !entry["name"].is_string()) {
      throw cooptraj::ConfigError(where + ": not an object with a \"name\"");
    }
    const std::string run_name = entry.value("run_name", entry["name"].get<std::string>());
    auto [it, inserted] = runs.try_emplace(run_name);
    if (inserted) order.push_back(run_name);
    Runs& r = it->second;
    r.time_unit = entry.value("time_unit", std::string("ns"));
    if (entry.value("error_occurred", false)) {
      r.error = entry.value("error_message", std::string("error"));
      continue;
    }
    const double s = seconds_per_op(entry, run_name, where);
    if (entry.value("run_type", std::string("iteration")) == "aggregate") {
      r.aggregates[entry.value("aggregate_name", std::string())] = s;
    } else {
      r.iterations.push_back(s);
    }
  }
  std::vector<Measurement> out;
  for (const std::string& name : order) {
    const Runs& r = runs.at(name);
    Measurement m{name, path, std::nullopt, r.time_unit, r.error};
    if (r.error.empty()) {
      if (!r.iterations.empty()) {
        m.seconds_per_op = median(r.iterations);
      } else if (r.aggregates.contains("median")) {
        m.seconds_per_op = r.aggregates.at("median");
      } else if (r.aggregates.contains("mean")) {
        m.seconds_per_op = r.aggregates.at("mean");
      } else {
        m.error = "no iteration, median or mean entry";
      }
    }
    out.push_back(std::move(m));
  }
  return out;
}

/// For `F__baseline_<tag>[/args]`: {"F[/args]", "<tag>"}; nullopt for a plain case.
std::optional<std::pair<std::string, std::string>> split_baseline(const std::string& name) {
  const std::size_t at = name.find(kBaselineTag);
  if (at == std::string::npos) return std::nullopt;
  const std::size_t tag_begin = at + kBaselineTag.size();
  const std::size_t tag_end = std::min(name.find('/', tag_begin), name.size());
  return std::pair{name.substr(0, at) + name.substr(tag_end),
                   name.substr(tag_begin, tag_end - tag_begin)};
}

std::vector<Record> pair_with_baselines(const std::vector<Measurement>& all) {
  std::map<std::string, const Measurement*> by_name;
  for (const Measurement& m : all) {
    const auto [it, inserted] = by_name.try_emplace(m.name, &m);
    if (!inserted) {
      throw cooptraj::ConfigError("benchmark '" + m.name + "' appears in both '" +
                                  it->second->source + "' and '" + m.source + "'");
    }
  }
  // subject name -> (tag, baseline measurement), first baseline in input order.
  std::map<std::string, std::pair<std::string, const Measurement*>> baselines;
  for (const Measurement& m : all) {
    const auto split = split_baseline(m.name);
    if (!split) continue;
    const auto& [subject, tag] = *split;
    if (!by_name.contains(subject)) {
      std::cerr << kProgram << ": warning: baseline '" << m.name << "' has no case '" << subject
                << "'; ignored\n";
    } else if (!baselines.try_emplace(subject, tag, &m).second) {
      std::cerr << kProgram << ": warning: '" << subject << "' has several baselines; using '"
                << baselines.at(subject).first << "', ignoring '" << tag << "'\n";
    }
  }
  std::vector<Record> records;
  for (const Measurement& m : all) {
    if (split_baseline(m.name)) continue;
    const double unit_s = seconds_per(m.time_unit, m.source + ": " + m.name);
    Record r{m.name, std::nullopt, m.time_unit + "/op", std::nullopt, std::nullopt, std::nullopt};
    if (m.seconds_per_op) r.value = *m.seconds_per_op / unit_s;
    if (const auto b = baselines.find(m.name); b != baselines.end()) {
      const auto& [tag, base] = b->second;
      r.baseline = tag;
      if (base->seconds_per_op) r.baseline_value = *base->seconds_per_op / unit_s;
      if (r.value && r.baseline_value && *r.value > 0.0) r.ratio = *r.baseline_value / *r.value;
    }
    records.push_back(std::move(r));
  }
  return records;
}

std::optional<double> optional_number(const json& obj, const char* key, const std::string& where) {
  const auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return std::nullopt;
  if (!it->is_number()) throw cooptraj::ConfigError(where + ": '" + key + "' is not a number or null");
  return it->get<double>();
}

std::vector<Record> read_extra_records(const std::string& path) {
  const json root = read_json_file(path, "extra records");
  if (!root.is_array()) throw cooptraj::ConfigError("extra records '" + path + "' is not a JSON list");
  static const std::set<std::string> kKeys = {"name", "value", "unit", "baseline", "baseline_value", "ratio"};
  std::vector<Record> records;
  for (std::size_t i = 0; i < root.size(); ++i) {
    const json& obj = root[i];
    const std::string where = path + ": record " + std::to_string(i);
    if (!obj.is_object()) throw cooptraj::ConfigError(where + " is not an object");
    for (const auto& item : obj.items()) {
      if (!kKeys.contains(item.key())) throw cooptraj::ConfigError(where + ": unknown key '" + item.key() + "'");
    }
    if (!obj.contains("name") || !obj["name"].is_string() || !obj.contains("unit") || !obj["unit"].is_string()) {
      throw cooptraj::ConfigError(where + ": needs string 'name' and 'unit'");
    }
    Record r{obj["name"].get<std::string>(), optional_number(obj, "value", where),
             obj["unit"].get<std::string>(), std::nullopt, optional_number(obj, "baseline_value", where),
             optional_number(obj, "ratio", where)};
    if (const auto b = obj.find("baseline"); b != obj.end() && !b->is_null()) {
      if (!b->is_string()) throw cooptraj::ConfigError(where + ": 'baseline' is not a string or null");
      r.baseline = b->get<std::string>();
    }
    records.push_back(std::move(r));
  }
  return records;
}

/// The records, keys in schema order.
nlohmann::ordered_json to_json(const std::vector<Record>& records) {
  using ordered = nlohmann::ordered_json;
  ordered out = ordered::array();
  const auto or_null = [](const auto& v) { return v ? ordered(*v) : ordered(nullptr); };
  for (const Record& r : records) {
    out.push_back({{"name", r.name},
                   {"value", or_null(r.value)},
                   {"unit", r.unit},
                   {"baseline", or_null(r.baseline)},
                   {"baseline_value", or_null(r.baseline_value)},
                   {"ratio", or_null(r.ratio)}});
  }
  return out;
}

void write_summary(const std::string& path, const nlohmann::ordered_json& summary) {
  const std::filesystem::path file(path);
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  std::ofstream out(file);
  out << summary.dump(2) << '\n';
  out.close();
  if (!out) throw cooptraj::IoError("cannot write summary '" + path + "'");
}

/// Four significant digits without exponents for the usual ranges.
std::string format_number(const std::optional<double>& v) {
  if (!v || !std::isfinite(*v)) return "-";
  char buf[64];
  const double a = std::abs(*v);
  if (a >= 1000.0 || a == 0.0) {
    std::snprintf(buf, sizeof buf, "%.0f", *v);
  } else if (a >= 0.001) {
    const int decimals = a >= 100.0 ? 1 : a >= 10.0 ? 2 : a >= 1.0 ? 3 : 4;
    std::snprintf(buf, sizeof buf, "%.*f", decimals, *v);
  } else {
    std::snprintf(buf, sizeof buf, "%.3e", *v);
  }
  return buf;
}

void print_table(const std::vector<Record>& records, std::ostream& os) {
  std::vector<std::vector<std::string>> rows = {{"name", "value", "unit", "baseline", "baseline value", "ratio"}};
  for (const Record& r : records) {
    std::string ratio = format_number(r.ratio);
    if (r.ratio) ratio += "x";
    rows.push_back({r.name, format_number(r.value), r.unit, r.baseline.value_or("-"),
                    format_number(r.baseline_value), ratio});
  }
  std::vector<std::size_t> widths(rows.front().size(), 0);
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
  }
  // Text columns left-aligned, numbers right-aligned.
  const std::vector<bool> right = {false, true, false, false, true, true};
  const auto print_row = [&](const std::vector<std::string>& row) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      const std::string pad(widths[c] - row[c].size(), ' ');
      line += (c == 0 ? "" : "  ") + (right[c] ? pad + row[c] : row[c] + pad);
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    os << line << '\n';
  };
  print_row(rows.front());
  std::string rule;
  for (std::size_t c = 0; c < widths.size(); ++c) rule += (c == 0 ? "" : "  ") + std::string(widths[c], '-');
  os << rule << '\n';
  for (std::size_t i = 1; i < rows.size(); ++i) print_row(rows[i]);
}

int run(const Options& options) {
  std::vector<Measurement> measurements;
  for (const std::string& path : options.inputs) {
    std::vector<Measurement> from_file = read_benchmark_file(path);
    measurements.insert(measurements.end(), from_file.begin(), from_file.end());
  }
  std::vector<Record> records = pair_with_baselines(measurements);
  for (const std::string& path : options.extras) {
    std::vector<Record> extra = read_extra_records(path);
    records.insert(records.end(), extra.begin(), extra.end());
  }
  std::set<std::string> names;
  for (const Record& r : records) {
    if (!names.insert(r.name).second) throw cooptraj::ConfigError("record '" + r.name + "' appears twice");
  }

  if (!options.out_path.empty()) write_summary(options.out_path, to_json(records));
  print_table(records, std::cout);

  int failed = 0;
  for (const Measurement& m : measurements) {
    if (m.error.empty()) continue;
    std::cerr << kProgram << ": benchmark '" << m.name << "' in '" << m.source << "' failed: " << m.error << '\n';
    ++failed;
  }
  return failed == 0 ? cooptraj::exit_code::kOk : cooptraj::exit_code::kFailure;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse_command_line(argc, argv));
  } catch (const UsageError& e) {
    std::cerr << kProgram << ": " << e.what() << '\n' << kUsage;
    return cooptraj::exit_code::kConfigError;
  } catch (const cooptraj::ConfigError& e) {
    std::cerr << kProgram << ": " << e.what() << '\n';
    return cooptraj::exit_code::kConfigError;
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": " << e.what() << '\n';
    return cooptraj::exit_code::kFailure;
  }
}
