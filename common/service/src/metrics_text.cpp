// Prometheus text exposition format (see metrics_text.hpp).

#include "cooptraj/service/metrics_text.hpp"

#include <cmath>
#include <cstdio>

namespace cooptraj::service {

namespace {

std::string number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// A label value (quotes escaped too) or a HELP text: backslash and line feed escaped.
std::string escaped(std::string_view text, bool label_value) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '"' && label_value) {
      out += "\\\"";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

bool MetricsText::valid_name(std::string_view name) {
  if (name.empty()) return false;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool letter = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == ':';
    if (!letter && !(i > 0 && c >= '0' && c <= '9')) return false;
  }
  return true;
}

void MetricsText::family(std::string_view name, std::string_view type, std::string_view help) {
  family_.clear();
  if (!valid_name(name)) {
    text_ += "# invalid metric name skipped\n";
    return;
  }
  family_ = std::string(name);
  text_ += "# HELP " + family_ + " " + escaped(help, false) + "\n";
  text_ += "# TYPE " + family_ + " " + std::string(type) + "\n";
}

void MetricsText::line(std::string_view name, const Labels& labels, double value) {
  std::string s(name);
  if (!labels.empty()) {
    s += '{';
    bool first = true;
    for (const auto& [k, v] : labels) {
      if (!valid_name(k) || k.starts_with("__")) continue;
      if (!first) s += ',';
      first = false;
      s += k + "=\"" + escaped(v, true) + "\"";
    }
    s += '}';
    if (first) s.resize(s.size() - 2);  // every label was invalid
  }
  text_ += s + " " + number(value) + "\n";
}

void MetricsText::sample(const Labels& labels, double value) {
  if (family_.empty()) return;  // no (valid) family started
  line(family_, labels, value);
}

void MetricsText::histogram(std::string_view name, std::string_view help, const HistogramSnapshot& h,
                            const Labels& labels) {
  family(name, "histogram", help);
  if (family_.empty()) return;
  for (std::size_t i = 0; i <= h.upper_bounds.size() && i < h.cumulative.size(); ++i) {
    Labels l = labels;
    l.emplace_back("le", i < h.upper_bounds.size() ? number(h.upper_bounds[i]) : "+Inf");
    line(family_ + "_bucket", l, static_cast<double>(h.cumulative[i]));
  }
  line(family_ + "_sum", labels, h.sum);
  line(family_ + "_count", labels, static_cast<double>(h.count));
}

DurationHistogram::DurationHistogram()
    : bounds_{0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0} {}

void DurationHistogram::observe(double seconds) {
  if (!(seconds >= 0)) return;  // NaN or negative: not a duration
  std::size_t i = 0;
  while (i < kBuckets && seconds > bounds_[i]) ++i;
  counts_[i].fetch_add(1, std::memory_order_relaxed);
  const double ns = std::min(seconds * 1e9, 1e15);
  sum_ns_.fetch_add(static_cast<std::uint64_t>(ns), std::memory_order_relaxed);
}

HistogramSnapshot DurationHistogram::snapshot() const {
  HistogramSnapshot h;
  h.upper_bounds.assign(bounds_.begin(), bounds_.end());
  std::uint64_t running = 0;
  for (std::size_t i = 0; i <= kBuckets; ++i) {
    running += counts_[i].load(std::memory_order_relaxed);
    h.cumulative.push_back(running);
  }
  h.count = running;
  h.sum = static_cast<double>(sum_ns_.load(std::memory_order_relaxed)) * 1e-9;
  return h;
}

}  // namespace cooptraj::service
