#pragma once
/// @file parallel.hpp
/// Data-parallel loops for the app layer: the pure cores take a
/// `parallel_for` callback and never start threads themselves.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace cooptraj::app {

/// Runs body(i) for every i in [0, count) on up to `threads` threads (the
/// caller's included) and returns when all are done. Indices are handed out
/// one at a time, so uneven work balances. The first exception a body throws
/// is rethrown here after every thread has stopped.
class ParallelFor {
 public:
  explicit ParallelFor(std::size_t threads) : threads_(std::max<std::size_t>(1, threads)) {}

  void operator()(std::size_t count, const std::function<void(std::size_t)>& body) const {
    const std::size_t workers = std::min(threads_, count);
    if (workers <= 1) {
      for (std::size_t i = 0; i < count; ++i) body(i);
      return;
    }
    std::atomic<std::size_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    const auto work = [&] {
      for (std::size_t i = next++; i < count; i = next++) {
        try {
          body(i);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
          next = count;
        }
      }
    };
    std::vector<std::jthread> helpers;
    helpers.reserve(workers - 1);
    for (std::size_t t = 1; t < workers; ++t) helpers.emplace_back(work);
    work();
    helpers.clear();  // joins
    if (error) std::rethrow_exception(error);
  }

  [[nodiscard]] std::size_t threads() const noexcept { return threads_; }

 private:
  std::size_t threads_;
};

}  // namespace cooptraj::app
