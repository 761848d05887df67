// bench_bag: how fast the bag storage records and how exactly it replays.
//
//   BM_BagWrite/<bytes>                                 batched commits (what the recorder does)
//   BM_BagWrite__baseline_transaction_per_message/<bytes>  one transaction per sample
//     One op = one sample of <bytes> bytes (64 and 16384) into a real .db3 file
//     in the temp dir (WAL, synchronous=NORMAL); counters: samples/s, MB/s.
//   BM_PlaybackTiming                                   replay at 1x with SteadyTimer (sleep, then spin the last 100 us)
//   BM_PlaybackTiming__baseline_sleep_only              the same with a plain sleep
//     One op = one played message of a 1 kHz schedule; counters: p50/p99/max
//     deviation from the recorded schedule [us].

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "cooptraj/bag/player.hpp"
#include "cooptraj/bag/storage.hpp"

namespace {

using namespace cooptraj;
namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("cooptraj_bench_bag_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  return dir;
}

std::vector<std::uint8_t> sample_bytes(std::size_t size) {
  std::mt19937 rng(42);
  std::vector<std::uint8_t> out(size);
  for (auto& b : out) b = static_cast<std::uint8_t>(rng());
  out[0] = 0;
  out[1] = 1;
  return out;
}

void run_write(benchmark::State& state, bool per_message) {
  const auto size = static_cast<std::size_t>(state.range(0));
  const fs::path dir = fresh_dir("write_" + std::to_string(size) + (per_message ? "_txn" : ""));
  bag::BagWriterOptions options;
  options.transaction_per_message = per_message;
  options.split.max_bag_size_bytes = 512ULL << 20;  // bound the file size of a long run
  const std::vector<std::uint8_t> data = sample_bytes(size);
  {
    bag::BagWriter writer(dir, options);
    const std::size_t topic = writer.add_topic({"bench/topic", "cooptraj_msgs/msg/CompressedImage", "cdr", ""}).value();
    TimestampNs stamp = 1'700'000'000'000'000'000;
    for (auto _ : state) {
      Status s = writer.write(topic, stamp, stamp - 1000, "0123456789abcdef0123456789abcdef", data);
      if (!s) {
        state.SkipWithError(s.message().c_str());
        break;
      }
      stamp += 10'000;
    }
    if (Status s = writer.close(); !s) state.SkipWithError(s.message().c_str());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(size));
  state.counters["samples_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["MB_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(size) / 1e6,
                         benchmark::Counter::kIsRate);
  fs::remove_all(dir);
}

void BM_BagWrite(benchmark::State& state) { run_write(state, false); }
void BM_BagWrite__baseline_transaction_per_message(benchmark::State& state) { run_write(state, true); }
BENCHMARK(BM_BagWrite)->Arg(64)->Arg(16384)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_BagWrite__baseline_transaction_per_message)->Arg(64)->Arg(16384)->UseRealTime()->MinTime(2.0);

class NullSink final : public bag::PlaybackSink {
 public:
  Status publish(const std::string&, const bag::StoredMessage& m, TimestampNs) override {
    benchmark::DoNotOptimize(m.cdr.data());
    return Status::ok();
  }
};

/// Plays a 1 kHz, 1.5 s bag once per iteration and reports the deviations.
void run_playback(benchmark::State& state, DurationNs spin_ns) {
  constexpr int kMessages = 1500;
  const fs::path dir = fresh_dir(spin_ns > 0 ? "play" : "play_sleep");
  {
    bag::BagWriter writer(dir);
    const std::size_t topic = writer.add_topic({"bench/topic", "cooptraj_msgs/msg/TrackArray", "cdr", ""}).value();
    const std::vector<std::uint8_t> data = sample_bytes(512);
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> jitter_us(-300, 300);  // an irregular schedule around 1 kHz
    for (int i = 0; i < kMessages; ++i) {
      const TimestampNs stamp = 1'700'000'000'000'000'000 + i * kNsPerMs + jitter_us(rng) * 1000;
      (void)writer.write(topic, stamp, 0, "", data);
    }
    (void)writer.close();
  }
  const bag::BagReader reader(dir);
  std::vector<DurationNs> all;
  for (auto _ : state) {
    bag::SteadyTimer timer(spin_ns);
    NullSink sink;
    bag::PlaybackControl control;
    Result<bag::PlayStats> stats = bag::play(reader, bag::PlayOptions{}, sink, timer, control);
    if (!stats) {
      state.SkipWithError(stats.status().message().c_str());
      break;
    }
    all.insert(all.end(), stats->lateness_ns.begin(), stats->lateness_ns.end());
  }
  bag::PlayStats merged;
  merged.lateness_ns = all;
  state.SetItemsProcessed(static_cast<std::int64_t>(all.size()));
  state.counters["p50_us"] = static_cast<double>(merged.lateness_quantile_ns(0.5)) / 1e3;
  state.counters["p99_us"] = static_cast<double>(merged.lateness_quantile_ns(0.99)) / 1e3;
  state.counters["max_us"] = static_cast<double>(merged.lateness_quantile_ns(1.0)) / 1e3;
  fs::remove_all(dir);
}

void BM_PlaybackTiming(benchmark::State& state) { run_playback(state, 100'000); }
void BM_PlaybackTiming__baseline_sleep_only(benchmark::State& state) { run_playback(state, 0); }
BENCHMARK(BM_PlaybackTiming)->Iterations(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlaybackTiming__baseline_sleep_only)->Iterations(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
