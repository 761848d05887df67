#pragma once
// Lets a reader's destructor wait for middleware callbacks in flight without
// holding a lock of ours while the callback calls back into the middleware
// (a mutex held across take() deadlocks against the middleware's own reader
// lock when discovery and data callbacks run on different threads).

#include <atomic>
#include <thread>

#if defined(__SANITIZE_THREAD__)
#include <sanitizer/tsan_interface.h>
#endif

namespace cooptraj::dds::detail {

/// Fast DDS and Cyclone DDS are not built with ThreadSanitizer, so it cannot
/// see how they hand an endpoint (and everything its creator did before) from
/// the creating thread to the threads that call its listener, and it reports
/// every first callback as a race with the endpoint's construction. The
/// endpoint calls hand_over(this) just before it gives itself to the
/// middleware and each callback calls take_over(this) first: a
/// release/acquire pair for TSan only; without -fsanitize=thread both are empty.
inline void hand_over([[maybe_unused]] const void* endpoint) noexcept {
#if defined(__SANITIZE_THREAD__)
  __tsan_release(const_cast<void*>(endpoint));
#endif
}
inline void take_over([[maybe_unused]] const void* endpoint) noexcept {
#if defined(__SANITIZE_THREAD__)
  __tsan_acquire(const_cast<void*>(endpoint));
#endif
}

class CallbackGuard {
 public:
  /// RAII entry of one callback; false when the reader is closing.
  class Scope {
   public:
    explicit Scope(CallbackGuard& guard) : guard_(guard), entered_(guard.enter()) {}
    ~Scope() {
      if (entered_) guard_.leave();
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;
    explicit operator bool() const noexcept { return entered_; }

   private:
    CallbackGuard& guard_;
    bool entered_;
  };

  /// Refuses new callbacks and waits until the running ones returned.
  void close() {
    closed_.store(true);
    while (in_flight_.load() > 0) std::this_thread::yield();
  }

 private:
  bool enter() {
    in_flight_.fetch_add(1);
    if (closed_.load()) {
      in_flight_.fetch_sub(1);
      return false;
    }
    return true;
  }
  void leave() { in_flight_.fetch_sub(1); }

  std::atomic<bool> closed_{false};
  std::atomic<int> in_flight_{0};
};

}  // namespace cooptraj::dds::detail
