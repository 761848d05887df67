// libFuzzer harness: arbitrary bytes as an INS CSV, through the file reader
// (InsCsvReader) and the streamed decoder (InsCsvLineDecoder, fed in uneven
// chunks), with the time format and angle unit chosen by the input's size.
// Errors are statuses per row (ConfigError / IoError from the reader's
// header); every decoded sample has a finite position, and the decoder's
// counters agree with what it returned.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/common/error.hpp"
#include "cooptraj/gnss/ins_csv.hpp"

namespace {
using namespace cooptraj::gnss;

void fail(const char* what) {
  std::fprintf(stderr, "fuzz_ins_csv invariant broken: %s\n", what);
  std::abort();
}

void check(const GnssSample& s) {
  if (!std::isfinite(s.latitude_deg) || !std::isfinite(s.longitude_deg)) fail("decoded sample without a finite position");
  if (!s.has_sensor_time) fail("decoded sample without its time");
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  InsCsvConfig config;
  config.time_format = static_cast<InsCsvConfig::TimeFormat>(size % 4);
  if (config.time_format == InsCsvConfig::TimeFormat::kGpsWeekSeconds) config.week = "Week";
  config.angle_unit = (size / 4) % 2 ? InsCsvConfig::AngleUnit::kRadians : InsCsvConfig::AngleUnit::kDegrees;
  config.fix_quality = (size / 8) % 2 ? "Fix" : "";

  try {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    InsCsvReader reader(in, config, "fuzz.csv");
    std::uint64_t ok = 0;
    while (auto row = reader.next()) {
      if (*row) {
        check(row->value());
        ++ok;
      } else if (row->status().message().empty()) {
        fail("row error without a message");
      }
    }
    if (reader.stats().decoded != ok) fail("reader's decoded count is not the samples returned");
  } catch (const cooptraj::ConfigError&) {
  } catch (const cooptraj::IoError&) {
  }

  InsCsvLineDecoder decoder(config, 512);
  std::vector<cooptraj::Result<GnssSample>> out;
  const std::span<const std::uint8_t> bytes(data, size);
  std::size_t at = 0;
  for (std::size_t step = 1; at < size; step = step * 3 % 97 + 1) {
    const std::size_t n = std::min(step, size - at);
    decoder.push(bytes.subspan(at, n), out);
    at += n;
  }
  decoder.finish(out);
  std::uint64_t ok = 0;
  for (const auto& r : out) {
    if (r) {
      check(r.value());
      ++ok;
    }
  }
  if (decoder.stats().decoded != ok) fail("decoder's decoded count is not the samples returned");
  return 0;
}
