#pragma once
/// @file enum_option.hpp
/// Command-line options that take a config mode: the option reads the same
/// names table as the YAML key (`config::EnumName<E>` array), so a tool and a
/// config file spell a mode alike. '-' is read as '_' (`--format ins-csv` =
/// `ins_csv`, `--ins-time unix-ns` = `unix_ns`).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <string>
#include <string_view>
#include <type_traits>

#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj::app {

/// The value `text` spells in `names` ('-' read as '_').
/// @throws ConfigError naming `what` and the spellings when it spells none.
template <typename R>
[[nodiscard]] auto parse_enum_option(const R& names, std::string text, std::string_view what) {
  std::replace(text.begin(), text.end(), '-', '_');
  if (auto value = config::enum_value(names, text)) return *value;
  throw ConfigError(std::string(what) + ": '" + text + "' is not one of " + config::enum_spellings(names));
}

/// A CLI check that accepts the spellings of `names`, with '-' or '_'. `names` must outlive the app.
template <typename R>
[[nodiscard]] CLI::Validator enum_option_check(const R& names) {
  const std::string list = config::enum_spellings(names);
  return CLI::Validator(
      [&names, list](std::string& value) -> std::string {
        std::string key = value;
        std::replace(key.begin(), key.end(), '-', '_');
        if (config::enum_value(names, key)) return {};
        return "'" + value + "' is not one of " + list;
      },
      list);
}

/// Adds option `name` to `cmd`, storing the value it spells in `names` into `value` (an enum, or a
/// std::optional of one for "unset unless given"); `value` keeps its default when the option is
/// absent. `names` and `value` must outlive the app.
template <typename T, typename R>
CLI::Option* add_enum_option(CLI::App& cmd, const std::string& name, T& value, const R& names,
                             const std::string& description) {
  CLI::Option* option = cmd.add_option_function<std::string>(
      name, [&value, &names, name](const std::string& text) { value = parse_enum_option(names, text, name); },
      description);
  option->check(enum_option_check(names));
  if constexpr (std::is_enum_v<T>) option->default_str(std::string(config::enum_name(names, value)));
  return option;
}

}  // namespace cooptraj::app
