#pragma once
// Lets a reader's destructor wait for middleware callbacks in flight without
// holding a lock of ours while the callback calls back into the middleware
// (a mutex held across take() deadlocks against the middleware's own reader
// lock when discovery and data callbacks run on different threads).

#include <atomic>
#include <thread>

namespace cooptraj::dds::detail {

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
