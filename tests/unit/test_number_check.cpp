// app::finite_number / finite_above / integer_in: command-line numbers that CLI11's Range and
// PositiveNumber let through (NaN, infinity, overflow, a negative value for an unsigned option).

#include "cooptraj/app/number_check.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace cooptraj::app {
namespace {

/// The error CLI11 reports for `args` on a command with `--x` (double), `--n` (uint64) and `--v` (doubles).
std::string parse_error(std::vector<std::string> args) {
  CLI::App cli;
  double x = 0;
  std::uint64_t n = 0;
  std::vector<double> v;
  cli.add_option("--x", x)->check(finite_above(0.0, 86400.0));
  cli.add_option("--n", n)->check(integer_in(0, 1000));
  cli.add_option("--v", v)->delimiter(',')->check(finite_number(0.0, 100.0));
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    cli.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

TEST(NumberCheck, RefusesNanInfinityOverflowAndOutOfRange) {
  for (const char* bad : {"nan", "-nan", "inf", "1e308", "1e400", "0", "-1", "86400.5", "12x", ""}) {
    const std::string e = parse_error({"--x", bad});
    EXPECT_NE(e.find("must be a finite number in (0, 86400]"), std::string::npos) << bad << ": " << e;
  }
  EXPECT_EQ(parse_error({"--x", "60"}), "");
  EXPECT_EQ(parse_error({"--x", "86400"}), "");
  EXPECT_EQ(parse_error({"--x", "1e-3"}), "");
}

TEST(NumberCheck, IntegersAreDecimalAndNotWrapped) {
  for (const char* bad : {"-1", "1001", "1.5", "0x10", "99999999999999999999", "nan"}) {
    const std::string e = parse_error({"--n", bad});
    EXPECT_NE(e.find("must be an integer in [0, 1000]"), std::string::npos) << bad << ": " << e;
  }
  EXPECT_EQ(parse_error({"--n", "0"}), "");
  EXPECT_EQ(parse_error({"--n", "1000"}), "");
}

TEST(NumberCheck, EveryValueOfAListIsChecked) {
  EXPECT_EQ(parse_error({"--v", "0,20,40"}), "");
  const std::string e = parse_error({"--v", "0,nan,40"});
  EXPECT_NE(e.find("(got nan)"), std::string::npos) << e;
}

}  // namespace
}  // namespace cooptraj::app
