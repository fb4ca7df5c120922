// The flag checks of every executable (services/runtime/include/roachlab/runtime/cli_checks.hpp):
// values that cannot work are refused with the flag's name, NaN and signs included.
#include "roachlab/runtime/cli_checks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace cc = roachlab::cli_checks;

namespace {

// Parses `args` with one option checked by `check`; returns the error text ("" when accepted).
template <class T>
std::string parse(const std::string& value, const CLI::Validator& check, T* out) {
  CLI::App app;
  app.add_option("--x", *out)->check(check);
  std::vector<std::string> args{"--x", value};
  std::reverse(args.begin(), args.end());  // CLI11 parses a reversed vector
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CliChecks, RangeRefusesNanInfinityAndValuesOutside) {
  double v = 0.0;
  EXPECT_EQ(parse("2.5", cc::Range(0.0, 10.0), &v), "");
  EXPECT_EQ(v, 2.5);
  EXPECT_EQ(parse("10", cc::Range(0.0, 10.0), &v), "");
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "10.01", "-1", "1e400", "3x", ""})
    EXPECT_NE(parse(bad, cc::Range(0.0, 10.0), &v), "") << bad;
  EXPECT_NE(parse("nan", cc::Range(0.0, 10.0), &v).find("--x"), std::string::npos);
  int n = 0;
  EXPECT_EQ(parse("7", cc::Range(1, 100), &n), "");
  EXPECT_EQ(n, 7);
  EXPECT_NE(parse("0", cc::Range(1, 100), &n), "");
}

TEST(CliChecks, SignsAndFinitenessOfTheOtherChecks) {
  double v = 0.0;
  EXPECT_EQ(parse("0.1", cc::PositiveNumber, &v), "");
  EXPECT_NE(parse("0", cc::PositiveNumber, &v), "");
  EXPECT_NE(parse("nan", cc::PositiveNumber, &v), "");
  EXPECT_EQ(parse("0", cc::NonNegativeNumber, &v), "");
  EXPECT_NE(parse("-5", cc::NonNegativeNumber, &v), "");
  EXPECT_EQ(parse("-3.5", cc::Finite, &v), "");
  EXPECT_NE(parse("inf", cc::Finite, &v), "");
  std::uint64_t u = 0;
  EXPECT_EQ(parse("18446744073709551615", cc::Unsigned, &u), "");
  EXPECT_EQ(u, 18446744073709551615ULL);
  for (const char* bad : {"-1", "+1", "1.5", "", " 1"})
    EXPECT_NE(parse(bad, cc::Unsigned, &u), "") << bad;
}
