#include "cooptraj/metrics/kitti.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>
#include <utility>

#include "cooptraj/common/oriented_box.hpp"
#include "cooptraj/common/assignment.hpp"
#include "cooptraj/common/text.hpp"

namespace cooptraj::metrics {

namespace {

// KITTI sequences have about a thousand frames; a larger index is garbage
// (and would size the per-frame tables).
constexpr int kMaxKittiFrame = 1'000'000;

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

bool parse_double(std::string_view text, double& out) {
  // std::from_chars for double is available in GCC 12.
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && ptr == last && std::isfinite(out);
}

// KITTI writes integer fields as "0" but some tools write "0.000000": read as
// a number and require an integral value, as the devkit's int(float(x)) does.
bool parse_int(std::string_view text, int& out) {
  double d = 0;
  if (!parse_double(text, d)) return false;
  if (d < std::numeric_limits<int>::min() || d > std::numeric_limits<int>::max()) return false;
  out = static_cast<int>(d);  // truncation toward zero, like Python's int(float(x))
  return true;
}

void add_problem(KittiReadReport& report, std::string_view source, std::size_t line, const std::string& why) {
  ++report.skipped;
  if (report.problems.size() < KittiReadReport::kMaxProblems) {
    report.problems.push_back(std::string(source) + ":" + std::to_string(line) + ": " + why);
  }
}

// The classes loaded for an evaluated class: itself and its neighbour, whose
// objects are neither counted nor penalised.
struct ClassRule {
  std::string name;       // lower case
  std::string neighbour;  // lower case, empty if none
};

ClassRule class_rule(const std::string& object_class) {
  const std::string c = lower(object_class);
  if (c.find("car") != std::string::npos) return {"car", "van"};
  if (c.find("pedestrian") != std::string::npos) return {"pedestrian", "person_sitting"};
  return {c, ""};
}

bool type_has(const std::string& type_lower, const std::string& name) {
  return !name.empty() && type_lower.find(name) != std::string::npos;
}

// Devkit boxoverlap(a, b, "a"): intersection over the area of a.
double overlap_of_a(const KittiObject& a, const KittiObject& b) {
  const double w = std::min(a.x2, b.x2) - std::max(a.x1, b.x1);
  const double h = std::min(a.y2, b.y2) - std::max(a.y1, b.y1);
  if (w <= 0.0 || h <= 0.0) return 0.0;
  const double area_a = (a.x2 - a.x1) * (a.y2 - a.y1);
  return area_a > 0.0 ? (w * h) / area_a : 0.0;
}

OrientedBox3D camera_box(const KittiObject& o) {
  // BEV in the camera x-z plane: the length axis of rotation_y points along
  // (cos ry, -sin ry) in (x, z), i.e. yaw -ry in that plane. The vertical
  // extent is [y - h, y] (y down, bottom centre); only overlaps matter, so
  // the sign convention of the vertical axis is irrelevant.
  OrientedBox3D box;
  box.bev = OrientedBox2D{o.x, o.z, o.l, o.w, -o.rotation_y};
  box.cz = o.y - 0.5 * o.h;
  box.height = o.h;
  return box;
}

// A sequence prepared for evaluation: per-frame label and result lists.
struct PreparedSequence {
  int num_frames = 0;
  std::vector<std::vector<const KittiObject*>> gt;  // class + neighbour labels
  std::vector<std::vector<const KittiObject*>> dc;  // DontCare regions
  std::vector<const KittiObject*> results;          // loaded results (class + neighbour)
  std::vector<std::vector<std::size_t>> tr;         // per frame, indices into results
  std::vector<double> score;                        // per result object: its current score
  std::int64_t gt_trajectories = 0;
  std::int64_t tr_trajectories = 0;
  std::vector<char> matched_ever;  // per result object (AB3DMOT's sticky 'valid')
};

class Evaluator {
 public:
  Evaluator(std::span<const KittiSequence> sequences, const KittiEvalConfig& config)
      : config_(config), rule_(class_rule(config.object_class)) {
    for (const KittiSequence& seq : sequences) prepare(seq);
  }

  std::size_t duplicate_results() const { return duplicates_; }

  KittiClearMot pass(double score_threshold, double recall_threshold, std::vector<double>* scores);

 private:
  void prepare(const KittiSequence& seq);
  bool is_neighbour(const KittiObject& o) const { return type_has(lower(o.type), rule_.neighbour); }

  KittiEvalConfig config_;
  ClassRule rule_;
  std::vector<PreparedSequence> seqs_;
  std::size_t duplicates_ = 0;
};

void Evaluator::prepare(const KittiSequence& seq) {
  PreparedSequence p;
  int max_frame = -1;
  auto loaded = [&](const KittiObject& o) {
    const std::string t = lower(o.type);
    return type_has(t, rule_.name) || type_has(t, rule_.neighbour);
  };
  std::set<int> gt_ids;
  for (const KittiObject& o : seq.labels) {
    if (o.frame < 0) continue;
    const bool dontcare = lower(o.type) == "dontcare";
    if (!dontcare && (!loaded(o) || o.track_id == -1)) continue;
    max_frame = std::max(max_frame, o.frame);
  }
  std::set<std::pair<int, int>> seen;
  std::vector<const KittiObject*> results;
  for (const KittiObject& o : seq.results) {
    if (o.frame < 0 || o.track_id < 0 || !loaded(o)) continue;
    if (!seen.emplace(o.frame, o.track_id).second) {
      ++duplicates_;
      continue;
    }
    results.push_back(&o);
    max_frame = std::max(max_frame, o.frame);
  }
  p.num_frames = seq.num_frames > 0 ? seq.num_frames : max_frame + 1;
  const auto frames = static_cast<std::size_t>(std::max(p.num_frames, 0));
  p.gt.resize(frames);
  p.dc.resize(frames);
  p.tr.resize(frames);
  for (const KittiObject& o : seq.labels) {
    if (o.frame < 0 || static_cast<std::size_t>(o.frame) >= frames) continue;
    if (lower(o.type) == "dontcare") {
      p.dc[static_cast<std::size_t>(o.frame)].push_back(&o);
    } else if (loaded(o) && o.track_id != -1) {
      p.gt[static_cast<std::size_t>(o.frame)].push_back(&o);
      gt_ids.insert(o.track_id);
    }
  }
  std::set<int> tr_ids;
  for (const KittiObject* o : results) {
    if (static_cast<std::size_t>(o->frame) >= frames) continue;
    p.tr[static_cast<std::size_t>(o->frame)].push_back(p.results.size());
    p.results.push_back(o);
    p.score.push_back(o->score);
    tr_ids.insert(o->track_id);
  }
  p.gt_trajectories = static_cast<std::int64_t>(gt_ids.size());
  p.tr_trajectories = static_cast<std::int64_t>(tr_ids.size());
  p.matched_ever.assign(p.results.size(), 0);
  seqs_.push_back(std::move(p));
}

KittiClearMot Evaluator::pass(double score_threshold, double recall_threshold, std::vector<double>* scores) {
  KittiClearMot m;
  m.score_threshold = score_threshold;
  m.recall_threshold = recall_threshold;
  double total_cost = 0.0;
  double modp_sum = 0.0;
  std::int64_t ignored_trajectories = 0;
  for (PreparedSequence& seq : seqs_) {
    m.gt_trajectories += seq.gt_trajectories;
    m.tr_trajectories += seq.tr_trajectories;
    m.frames += seq.num_frames;
    if (!config_.ab3dmot_side_effects) {
      std::fill(seq.matched_ever.begin(), seq.matched_ever.end(), 0);
      for (std::size_t k = 0; k < seq.results.size(); ++k) seq.score[k] = seq.results[k]->score;
    }
    // Each track's score = mean of its objects' scores, summed in frame order
    // (as AB3DMOT, which also writes the mean back into every object, so a
    // later pass averages the means: reproduced bit for bit when
    // ab3dmot_side_effects is set).
    std::unordered_map<int, std::pair<double, std::int64_t>> sums;
    for (const auto& frame : seq.tr) {
      for (const std::size_t idx : frame) {
        auto& [sum, count] = sums[seq.results[idx]->track_id];
        sum += seq.score[idx];
        ++count;
      }
    }
    std::unordered_map<int, double> mean_score;
    for (const auto& [id, sc] : sums) mean_score[id] = sc.first / static_cast<double>(sc.second);
    for (std::size_t k = 0; k < seq.results.size(); ++k) seq.score[k] = mean_score.at(seq.results[k]->track_id);
    // Per label trajectory: matched result id per frame (-1 none), ignored flag.
    std::map<int, std::vector<int>> trajectories;
    std::map<int, std::vector<char>> ignored;
    for (std::size_t f = 0; f < seq.gt.size(); ++f) {
      const auto& g = seq.gt[f];
      const auto& dc = seq.dc[f];
      std::vector<std::size_t> t;
      for (const std::size_t idx : seq.tr[f]) {
        if (seq.score[idx] >= score_threshold) t.push_back(idx);
      }
      m.n_gt += static_cast<std::int64_t>(g.size());
      m.n_tr += static_cast<std::int64_t>(t.size());
      std::vector<double> cost(g.size() * t.size(), kAssignmentForbidden);
      for (std::size_t i = 0; i < g.size(); ++i) {
        for (std::size_t j = 0; j < t.size(); ++j) {
          const KittiObject& tt = *seq.results[t[j]];
          const double c = 1.0 - (config_.use_3d_iou ? kitti_iou_3d(*g[i], tt) : kitti_iou_2d(*g[i], tt));
          if (c <= 1.0 - config_.min_iou) cost[i * t.size() + j] = c;
        }
      }
      const std::vector<int> assignment = min_cost_assignment(cost, g.size(), t.size());
      std::vector<int> gt_tracker(g.size(), -1);
      std::vector<char> matched_now(t.size(), 0);
      std::vector<double> overlaps(g.size(), 0.0);
      double frame_cost = 0.0;
      std::int64_t matched = 0;
      for (std::size_t i = 0; i < g.size(); ++i) {
        trajectories[g[i]->track_id].push_back(-1);
        ignored[g[i]->track_id].push_back(0);
        const int j = assignment[i];
        if (j < 0) continue;
        const auto ju = static_cast<std::size_t>(j);
        const KittiObject& tt = *seq.results[t[ju]];
        gt_tracker[i] = tt.track_id;
        matched_now[ju] = 1;
        seq.matched_ever[t[ju]] = 1;
        const double ov = 1.0 - cost[i * t.size() + ju];
        total_cost += ov;
        frame_cost += ov;
        overlaps[i] = ov;
        trajectories[g[i]->track_id].back() = tt.track_id;
        ++matched;
        if (scores) scores->push_back(seq.score[t[ju]]);
      }
      m.tp += matched;
      // Unmatched results of the neighbour class, too small, or inside DontCare are ignored.
      std::int64_t n_ignored_tracker = 0;
      std::set<int> ignored_tracker_ids;
      for (std::size_t j = 0; j < t.size(); ++j) {
        const KittiObject& tt = *seq.results[t[j]];
        const bool valid = matched_now[j] || seq.matched_ever[t[j]];
        if (valid) continue;
        const double height = std::abs(tt.y1 - tt.y2);
        bool ignore = is_neighbour(tt) || height <= config_.min_height_px;
        for (std::size_t d = 0; !ignore && d < dc.size(); ++d) {
          ignore = overlap_of_a(tt, *dc[d]) > config_.dontcare_min_overlap;
        }
        if (ignore) {
          ++n_ignored_tracker;
          ignored_tracker_ids.insert(tt.track_id);
        }
      }
      // Labels of the neighbour class, too occluded or truncated are ignored.
      std::int64_t ignored_fn = 0, ignored_tp = 0, ignored_pairs = 0;
      for (std::size_t i = 0; i < g.size(); ++i) {
        const KittiObject& gg = *g[i];
        const bool ignore = gg.occluded > config_.max_occlusion || gg.truncated > config_.max_truncation ||
                            is_neighbour(gg);
        if (!ignore) continue;
        ignored[gg.track_id].back() = 1;
        if (gt_tracker[i] < 0) {
          ++ignored_fn;
        } else {
          ++ignored_tp;
          if (ignored_tracker_ids.count(gt_tracker[i]) != 0) ++ignored_pairs;
          frame_cost -= overlaps[i];
        }
      }
      const std::int64_t frame_tp = matched - ignored_tp;
      m.itp += ignored_tp;
      m.n_gt -= ignored_fn + ignored_tp;
      m.n_igt += ignored_fn + ignored_tp;
      m.n_itr += n_ignored_tracker;
      m.fn += static_cast<std::int64_t>(g.size()) - matched - ignored_fn;
      m.ifn += ignored_fn;
      m.fp += static_cast<std::int64_t>(t.size()) - frame_tp - n_ignored_tracker - ignored_tp + ignored_pairs;
      modp_sum += frame_tp != 0 ? frame_cost / static_cast<double>(frame_tp) : 1.0;
    }
    // ID switches, fragmentations and MT/PT/ML per label trajectory (devkit rules).
    for (const auto& [gt_id, g] : trajectories) {
      const std::vector<char>& ign = ignored.at(gt_id);
      if (std::all_of(ign.begin(), ign.end(), [](char c) { return c != 0; })) {
        ++ignored_trajectories;
        continue;
      }
      if (std::all_of(g.begin(), g.end(), [](int id) { return id == -1; })) {
        ++m.ml_count;
        continue;
      }
      int last_id = g[0];
      std::int64_t tracked = g[0] >= 0 ? 1 : 0;
      const std::size_t n = g.size();
      for (std::size_t f = 1; f < n; ++f) {
        if (ign[f]) {
          last_id = -1;
          continue;
        }
        if (last_id != g[f] && last_id != -1 && g[f] != -1 && g[f - 1] != -1) ++m.id_switches;
        if (f < n - 1 && g[f - 1] != g[f] && last_id != -1 && g[f] != -1 && g[f + 1] != -1) ++m.fragmentations;
        if (g[f] != -1) {
          ++tracked;
          last_id = g[f];
        }
      }
      if (n > 1 && g[n - 2] != g[n - 1] && last_id != -1 && g[n - 1] != -1 && !ign[n - 1]) ++m.fragmentations;
      const auto n_ign = static_cast<std::int64_t>(std::count_if(ign.begin(), ign.end(), [](char c) { return c != 0; }));
      const double ratio = static_cast<double>(tracked) / static_cast<double>(static_cast<std::int64_t>(n) - n_ign);
      if (ratio > 0.8) {
        ++m.mt_count;
      } else if (ratio < 0.2) {
        ++m.ml_count;
      } else {
        ++m.pt_count;
      }
    }
  }
  m.ignored_trajectories = ignored_trajectories;
  const std::int64_t counted_trajectories = m.gt_trajectories - ignored_trajectories;
  if (counted_trajectories > 0) {
    m.mt = static_cast<double>(m.mt_count) / static_cast<double>(counted_trajectories);
    m.pt = static_cast<double>(m.pt_count) / static_cast<double>(counted_trajectories);
    m.ml = static_cast<double>(m.ml_count) / static_cast<double>(counted_trajectories);
  }
  const auto d = [](std::int64_t v) { return static_cast<double>(v); };
  if (m.fp + m.tp != 0 && m.tp + m.fn != 0) {
    m.recall = d(m.tp) / d(m.tp + m.fn);
    m.precision = d(m.tp) / d(m.fp + m.tp);
  }
  m.f1 = (m.recall + m.precision) > 0 ? 2.0 * m.precision * m.recall / (m.precision + m.recall) : 0.0;
  m.far = m.frames > 0 ? d(m.fp) / d(m.frames) : 0.0;
  if (m.n_gt == 0) {
    m.mota = m.moda = m.smota = m.motal = -std::numeric_limits<double>::infinity();
  } else {
    const double ngt = d(m.n_gt);
    m.mota = 1.0 - d(m.fn + m.fp + m.id_switches) / ngt;
    m.moda = 1.0 - d(m.fn + m.fp) / ngt;
    m.smota = std::min(1.0, std::max(0.0, 1.0 - (d(m.fn + m.fp + m.id_switches) - (1.0 - recall_threshold) * ngt) /
                                                    (recall_threshold * ngt)));
    m.motal = m.id_switches == 0 ? m.mota : 1.0 - (d(m.fn + m.fp) + std::log10(d(m.id_switches))) / ngt;
  }
  m.motp = m.tp == 0 ? 0.0 : total_cost / d(m.tp);
  m.modp = m.frames > 0 ? modp_sum / d(m.frames) : 0.0;
  return m;
}

}  // namespace

namespace {

// The two KITTI text formats differ only by the leading "frame track_id" of
// tracking lines: `lead` is 2 for them and 0 for object labels.
std::vector<KittiObject> parse_kitti_lines(std::istream& in, std::string_view source_name, KittiReadReport& report,
                                           std::size_t lead) {
  std::vector<KittiObject> out;
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> fields;
  const std::size_t plain = lead + 15;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1) erase_utf8_bom(line);
    fields.clear();
    std::istringstream ss(line);
    for (std::string f; ss >> f;) fields.push_back(f);
    if (fields.empty()) continue;
    if (fields.size() != plain && fields.size() != plain + 1) {
      add_problem(report, source_name, line_no,
                  "expected " + std::to_string(plain) + " or " + std::to_string(plain + 1) + " fields, found " +
                      std::to_string(fields.size()));
      continue;
    }
    KittiObject o;
    o.type = fields[lead];
    bool ok = (lead == 0 || (parse_int(fields[0], o.frame) && parse_int(fields[1], o.track_id))) &&
              parse_double(fields[lead + 1], o.truncated) && parse_int(fields[lead + 2], o.occluded);
    double* numbers[] = {&o.alpha, &o.x1, &o.y1, &o.x2, &o.y2, &o.h, &o.w, &o.l, &o.x, &o.y, &o.z, &o.rotation_y};
    for (std::size_t k = 0; ok && k < 12; ++k) ok = parse_double(fields[lead + 3 + k], *numbers[k]);
    if (ok && fields.size() == plain + 1) {
      ok = parse_double(fields[plain], o.score);
      o.has_score = true;
    }
    if (!ok) {
      add_problem(report, source_name, line_no, "a field is not a finite number");
      continue;
    }
    if (lead > 0 && (o.frame < 0 || o.frame >= kMaxKittiFrame)) {
      add_problem(report, source_name, line_no, "frame " + std::to_string(o.frame) + " outside [0, 1000000)");
      continue;
    }
    ++report.rows;
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace

std::vector<KittiObject> parse_kitti_tracking(std::istream& in, std::string_view source_name, KittiReadReport& report) {
  return parse_kitti_lines(in, source_name, report, 2);
}

std::vector<KittiObject> parse_kitti_object_labels(std::istream& in, std::string_view source_name,
                                                   KittiReadReport& report) {
  auto objects = parse_kitti_lines(in, source_name, report, 0);
  for (auto& o : objects) o.frame = -1;
  return objects;
}

std::string kitti_tracking_line(const KittiObject& o) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%d %d %s %g %d %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f", o.frame,
                o.track_id, o.type.c_str(), o.truncated, o.occluded, o.alpha, o.x1, o.y1, o.x2, o.y2, o.h, o.w, o.l,
                o.x, o.y, o.z, o.rotation_y);
  std::string s(buf);
  if (o.has_score) {
    std::snprintf(buf, sizeof buf, " %.6f", o.score);
    s += buf;
  }
  return s;
}

double kitti_iou_3d(const KittiObject& a, const KittiObject& b) { return iou_3d(camera_box(a), camera_box(b)); }

double kitti_iou_2d(const KittiObject& a, const KittiObject& b) {
  const double w = std::min(a.x2, b.x2) - std::max(a.x1, b.x1);
  const double h = std::min(a.y2, b.y2) - std::max(a.y1, b.y1);
  if (w <= 0.0 || h <= 0.0) return 0.0;
  const double inter = w * h;
  const double uni = (a.x2 - a.x1) * (a.y2 - a.y1) + (b.x2 - b.x1) * (b.y2 - b.y1) - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

void kitti_recall_thresholds(std::vector<double> scores, std::int64_t num_gt, int num_sample_points,
                             std::vector<double>& thresholds, std::vector<double>& recalls) {
  thresholds.clear();
  recalls.clear();
  if (num_gt <= 0 || num_sample_points < 2) return;
  std::sort(scores.begin(), scores.end(), std::greater<>());
  const double ngt = static_cast<double>(num_gt);
  const double step = 1.0 / (static_cast<double>(num_sample_points) - 1.0);
  double current_recall = 0.0;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const bool not_last = i + 1 < scores.size();
    const double l_recall = static_cast<double>(i + 1) / ngt;
    const double r_recall = not_last ? static_cast<double>(i + 2) / ngt : l_recall;
    if ((r_recall - current_recall) < (current_recall - l_recall) && not_last) continue;
    thresholds.push_back(scores[i]);
    recalls.push_back(current_recall);
    current_recall += step;
  }
  // The first entry is recall 0: dropped, as AB3DMOT does.
  if (!thresholds.empty()) {
    thresholds.erase(thresholds.begin());
    recalls.erase(recalls.begin());
  }
}

KittiClearMot evaluate_kitti_clear_mot(std::span<const KittiSequence> sequences, const KittiEvalConfig& config,
                                       double score_threshold, double recall_threshold) {
  Evaluator evaluator(sequences, config);
  return evaluator.pass(score_threshold, recall_threshold, nullptr);
}

KittiEvalResult evaluate_kitti(std::span<const KittiSequence> sequences, const KittiEvalConfig& config) {
  KittiEvalResult result;
  result.sequences = sequences.size();
  Evaluator evaluator(sequences, config);
  result.duplicate_results = evaluator.duplicate_results();
  std::vector<double> scores;
  result.all = evaluator.pass(-10000, 1.0, &scores);
  std::vector<double> thresholds, recalls;
  kitti_recall_thresholds(scores, result.all.tp + result.all.fn, config.num_sample_points, thresholds, recalls);
  double best_mota = 0.0;
  double best_threshold = -10000;
  double sum_smota = 0, sum_mota = 0, sum_motp = 0;
  for (std::size_t k = 0; k < thresholds.size(); ++k) {
    KittiClearMot m = evaluator.pass(thresholds[k], recalls[k], nullptr);
    sum_smota += m.smota;
    sum_mota += m.mota;
    sum_motp += m.motp;
    if (m.mota > best_mota) {
      best_mota = m.mota;
      best_threshold = thresholds[k];
    }
    result.sweep.push_back(m);
  }
  result.best = evaluator.pass(best_threshold, 1.0, nullptr);
  const double denom = static_cast<double>(std::max(config.num_sample_points - 1, 1));
  result.samota = sum_smota / denom;
  result.amota = sum_mota / denom;
  result.amotp = sum_motp / denom;
  return result;
}

}  // namespace cooptraj::metrics
