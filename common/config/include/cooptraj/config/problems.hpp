#pragma once
/// @file problems.hpp
/// The problems a config struct's own check finds (see `Problem`): a light
/// header for library headers that declare `problems(const X&)`; the binding
/// side (`Node::check`, `require_in`) is config.hpp.

#include <string>
#include <string_view>
#include <vector>

namespace cooptraj::config {

/// One unusable value a struct's check function found. A library keeps one such
/// function per config struct (`std::vector<Problem> problems(const X&)`): its
/// binding reports the first problem at the key in the file (`Node::check`),
/// its constructor throws it with the struct's name (`throw_if_problems`), so a
/// file and code are held to the same rules.
struct Problem {
  std::string key;      ///< YAML key relative to the struct, dotted below it ("process_noise.jerk"); "" = the struct
  std::string message;  ///< what is wrong, e.g. "must be > 0 (got -1)"
};
using Problems = std::vector<Problem>;

/// Throws ConfigError "<what>: <key>: <message>" for the first of `problems`
/// ("<what>: <message>" when its key is empty); nothing when there is none.
void throw_if_problems(std::string_view what, const Problems& problems);

/// Appends `inner` to `out` with each key prefixed by `prefix.` (a member struct's problems).
void add_problems(Problems& out, std::string_view prefix, Problems inner);

/// Adds a problem at `key` when `ok` is false.
inline void require(Problems& out, bool ok, std::string_view key, std::string_view message) {
  if (!ok) out.push_back({std::string(key), std::string(message)});
}

}  // namespace cooptraj::config
