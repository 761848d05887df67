#pragma once
/// @file status.hpp
/// `Status` and `Result<T>`: the return type of every per-packet / per-frame
/// operation that can fail on bad input. Cheap to return, never thrown.

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace cooptraj {

/// Why an operation failed. Stable values: they are used as counter keys.
enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  ///< the input is malformed (garbage, NaN, bad checksum)
  kTruncated,        ///< the input ended early
  kOutOfRange,       ///< a value is outside its valid range
  kNotFound,         ///< a referenced thing does not exist
  kOutOfOrder,       ///< a timestamp went backwards or repeated
  kUnavailable,      ///< the resource is not ready or gone (timeout, closed)
  kIoError,          ///< the operating system refused a read or write
  kInternal,         ///< a bug: an invariant did not hold
};

/// Short stable name of a code, e.g. "truncated".
const char* to_string(StatusCode code) noexcept;

/// Outcome of an operation: ok, or a code with a human-readable message.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status ok() { return {}; }

  [[nodiscard]] bool is_ok() const noexcept { return code_ == StatusCode::kOk; }
  explicit operator bool() const noexcept { return is_ok(); }
  [[nodiscard]] StatusCode code() const noexcept { return code_; }
  [[nodiscard]] const std::string& message() const noexcept { return message_; }
  /// "truncated: packet has 12 of 1206 bytes" (or "ok").
  [[nodiscard]] std::string to_string() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

/// A value or the `Status` that explains why there is none.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : storage_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Status status) : storage_(std::move(status)) {}  // NOLINT(google-explicit-constructor)

  [[nodiscard]] bool is_ok() const noexcept { return std::holds_alternative<T>(storage_); }
  explicit operator bool() const noexcept { return is_ok(); }

  /// The value; only valid when `is_ok()`.
  [[nodiscard]] T& value() & { return std::get<T>(storage_); }
  [[nodiscard]] const T& value() const& { return std::get<T>(storage_); }
  [[nodiscard]] T&& value() && { return std::get<T>(std::move(storage_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  /// The failure; `Status::ok()` when a value is held.
  [[nodiscard]] Status status() const {
    return is_ok() ? Status::ok() : std::get<Status>(storage_);
  }

 private:
  std::variant<T, Status> storage_;
};

}  // namespace cooptraj
