#include "cooptraj/common/csv.hpp"
#include "cooptraj/common/text.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

namespace cooptraj {

namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

/// True while `text` ends inside a quoted field. Only a quote that starts a field
/// (after blanks) opens one; a stray quote inside a plain field is text.
bool open_quote(std::string_view text, char delimiter) {
  bool in_quotes = false;
  bool field_start = true;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_quotes) {
      if (c != '"') continue;
      if (i + 1 < text.size() && text[i + 1] == '"') {
        ++i;  // an escaped quote
      } else {
        in_quotes = false;
      }
    } else if (c == delimiter) {
      field_start = true;
    } else if (field_start && c == '"') {
      in_quotes = true;
      field_start = false;
    } else if (c != ' ' && c != '\t') {
      field_start = false;
    }
  }
  return in_quotes;
}

}  // namespace

bool read_csv_record(std::istream& in, std::string& record, std::size_t* lines, char delimiter) {
  record.clear();
  std::string line;
  if (!std::getline(in, line)) return false;
  erase_utf8_bom(line);  // a table saved by Excel or Notepad starts with one
  record = std::move(line);
  std::size_t read = 1;
  while (open_quote(record, delimiter) && std::getline(in, line)) {
    record += '\n';
    record += line;
    ++read;
  }
  if (lines != nullptr) *lines += read;
  return true;
}

std::vector<std::string> split_csv(std::string_view record, char delimiter) {
  std::vector<std::string> fields;
  std::size_t i = 0;
  const std::size_t n = record.size();
  for (;;) {
    // Leading blanks, then a quoted or a plain field.
    std::size_t start = i;
    while (start < n && (record[start] == ' ' || record[start] == '\t')) ++start;
    std::string field;
    if (start < n && record[start] == '"') {
      std::size_t k = start + 1;
      for (; k < n; ++k) {
        if (record[k] != '"') {
          field += record[k];
        } else if (k + 1 < n && record[k + 1] == '"') {
          field += '"';
          ++k;
        } else {
          break;  // the closing quote
        }
      }
      const std::size_t end = record.find(delimiter, k < n ? k + 1 : n);
      if (k + 1 < n)
        field += trim(record.substr(k + 1, end == std::string_view::npos ? std::string_view::npos : end - k - 1));
      fields.push_back(std::move(field));
      if (end == std::string_view::npos) return fields;
      i = end + 1;
    } else {
      const std::size_t end = record.find(delimiter, i);
      fields.emplace_back(trim(record.substr(i, end == std::string_view::npos ? std::string_view::npos : end - i)));
      if (end == std::string_view::npos) return fields;
      i = end + 1;
    }
  }
}

std::string csv_field(std::string_view field, char delimiter) {
  const bool quote = field.find_first_of(std::string{delimiter, '"', '\n', '\r'}) != std::string_view::npos ||
                     (!field.empty() && (is_blank(field.front()) || is_blank(field.back())));
  if (!quote) return std::string(field);
  std::string out = "\"";
  for (const char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

bool parse_csv_time(std::string_view field, TimestampNs& time_ns) {
  std::string_view text = trim(field);
  if (text.empty()) return false;
  bool negative = false;
  if (text.front() == '-' || text.front() == '+') {
    negative = text.front() == '-';
    text.remove_prefix(1);
  }
  const std::size_t dot = text.find('.');
  const std::string_view whole = text.substr(0, dot);
  const std::string_view fraction = dot == std::string_view::npos ? std::string_view{} : text.substr(dot + 1);
  if ((whole.empty() && fraction.empty()) || fraction.size() > 9) return false;
  std::int64_t seconds = 0;
  for (const char c : whole) {
    if (c < '0' || c > '9') return false;
    if (seconds > (std::numeric_limits<std::int64_t>::max() / kNsPerSecond) / 10) return false;
    seconds = seconds * 10 + (c - '0');
  }
  std::int64_t nanos = 0;
  for (std::size_t i = 0; i < 9; ++i) {
    const char c = i < fraction.size() ? fraction[i] : '0';
    if (c < '0' || c > '9') return false;
    nanos = nanos * 10 + (c - '0');
  }
  if (seconds > (std::numeric_limits<std::int64_t>::max() - nanos) / kNsPerSecond) return false;  // overflow
  const std::int64_t total = seconds * kNsPerSecond + nanos;
  time_ns = negative ? -total : total;
  return true;
}

std::string csv_time(TimestampNs time_ns) {
  const bool negative = time_ns < 0;
  const auto magnitude = negative ? -static_cast<unsigned long long>(time_ns) : static_cast<unsigned long long>(time_ns);
  const auto ns_per_s = static_cast<unsigned long long>(kNsPerSecond);
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%s%llu.%09llu", negative ? "-" : "", magnitude / ns_per_s, magnitude % ns_per_s);
  return buffer;
}

bool parse_csv_number(std::string_view field, double& value) {
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  if (field.empty()) return false;
  const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  return ec == std::errc() && ptr == field.data() + field.size() && std::isfinite(value);
}

}  // namespace cooptraj
