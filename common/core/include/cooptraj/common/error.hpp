#pragma once
/// @file error.hpp
/// The one exception root of CoopTraj. Start-up and construction failures throw
/// `cooptraj::Error` (or a subclass); `main` catches it once, prints one line and
/// exits non-zero. Per-packet / per-frame problems never throw: they return a
/// `Status` (see status.hpp).

#include <stdexcept>
#include <string>

namespace cooptraj {

/// Root of every exception thrown by CoopTraj code.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// A configuration file or value is invalid (unknown, mistyped or missing key,
/// out-of-range value). Programs exit with code 2 on this error.
class ConfigError : public Error {
 public:
  explicit ConfigError(const std::string& what) : Error(what) {}
};

/// A file could not be opened, read or written.
class IoError : public Error {
 public:
  explicit IoError(const std::string& what) : Error(what) {}
};

/// The DDS middleware refused an operation (participant, topic, writer, reader).
class DdsError : public Error {
 public:
  explicit DdsError(const std::string& what) : Error(what) {}
};

/// Exit codes shared by every CoopTraj program.
namespace exit_code {
inline constexpr int kOk = 0;
inline constexpr int kFailure = 1;      ///< runtime failure (I/O, DDS, ...)
inline constexpr int kConfigError = 2;  ///< bad command line or configuration
}  // namespace exit_code

}  // namespace cooptraj
