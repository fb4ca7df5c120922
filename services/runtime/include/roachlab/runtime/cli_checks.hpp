// Flag checks for every roachlab executable. CLI11 2.1's Range / PositiveNumber let "nan" through
// (every comparison with NaN is false), and an unsigned option takes "-1" as a huge number; a
// value that cannot work must fail at start-up (exit 2, "--flag: ..."), not run a service with
// it. Header-only: CLI11 validators are value types.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <string>

namespace roachlab::cli_checks {

namespace detail {
// The whole text as a finite number, or false.
inline bool finite_number(const std::string& text, double* out) {
  if (text.empty())
    return false;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v))
    return false;
  *out = v;
  return true;
}
}  // namespace detail

// A finite number in [lo, hi] (integers too: "5" is 5.0).
inline CLI::Validator Range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](const std::string& text) {
        double v = 0.0;
        if (!detail::finite_number(text, &v))
          return "'" + text + "' is not a finite number";
        if (v < lo || v > hi)
          return "'" + text + "' is outside [" + CLI::detail::to_string(lo) + ", " +
                 CLI::detail::to_string(hi) + "]";
        return std::string();
      },
      "[" + CLI::detail::to_string(lo) + " - " + CLI::detail::to_string(hi) + "]");
}

namespace detail {
// A finite number for which ok(v) holds; else "'<text>' is not a finite number<what>".
inline CLI::Validator number_check(bool (*ok)(double), const std::string& what,
                                   const std::string& name) {
  return CLI::Validator(
      [ok, what](const std::string& text) {
        double v = 0.0;
        if (!finite_number(text, &v) || !ok(v))
          return "'" + text + "' is not a finite number" + what;
        return std::string();
      },
      name);
}
}  // namespace detail

// A finite number > 0.
inline const CLI::Validator PositiveNumber =
    detail::number_check([](double v) { return v > 0.0; }, " > 0", "POSITIVE");
// A finite number >= 0.
inline const CLI::Validator NonNegativeNumber =
    detail::number_check([](double v) { return v >= 0.0; }, " >= 0", "NONNEGATIVE");
// Any finite number (positions, angles).
inline const CLI::Validator Finite =
    detail::number_check([](double) { return true; }, "", "FINITE");

// Decimal digits only (for unsigned options: no sign, so "-1" is not 2^64 - 1).
inline const CLI::Validator Unsigned = CLI::Validator(
    [](const std::string& text) {
      if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
        return "'" + text + "' is not a non-negative integer";
      return std::string();
    },
    "UINT");

}  // namespace roachlab::cli_checks
