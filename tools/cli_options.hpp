// What every subcommand shares when it registers its options: the action type, validators whose
// messages read as rules, former option names. Units as the library's. Thread-safety:
// single-threaded CLI.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <sstream>
#include <type_traits>
#include <string>

#include "tools/cli_support.hpp"

namespace qsphere::cli {

/// A subcommand's action, run after parsing; returns the process exit code.
using Action = std::function<int()>;

/// Validators whose messages read as rules: "--rays: must be an integer from 1 to 100000000,
/// got 0" (CLI11's own print 17-digit bounds). T integral: whole numbers only.
template <class T>
CLI::Validator in_range(T lo, T hi) {
  const auto text = [](T v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  const std::string rule = std::string(std::is_integral_v<T> ? "an integer" : "a number") + " from " + text(lo) + " to " + text(hi);
  return CLI::Validator(
      [lo, hi, rule](std::string& in) -> std::string {
        std::istringstream s(in);
        long double v = 0;
        s >> v;
        const bool whole = !std::is_integral_v<T> || in.find_first_of(".eE") == std::string::npos;
        if (!s || !s.eof() || !whole || v < static_cast<long double>(lo) || v > static_cast<long double>(hi))
          return "must be " + rule + ", got " + in;
        return {};
      },
      "in [" + text(lo) + ", " + text(hi) + "]");
}
/// A number > 0 (bound = false) or ≥ 0 (true).
inline CLI::Validator at_least_zero(bool zero_allowed) {
  const std::string rule = zero_allowed ? "a number >= 0" : "a number > 0";
  return CLI::Validator(
      [zero_allowed, rule](std::string& in) -> std::string {
        std::istringstream s(in);
        long double v = 0;
        s >> v;
        if (!s || !s.eof() || !(zero_allowed ? v >= 0 : v > 0)) return "must be " + rule + ", got " + in;
        return {};
      },
      zero_allowed ? ">= 0" : "> 0");
}

/// A former spelling of option `now` (docs/vocabulary.md): accepted into the same `target`,
/// hidden from --help, and warned about on stderr, so scripts keep working while the command
/// line speaks one vocabulary.
template <class T>
CLI::Option* former_name(CLI::App* cmd, const std::string& old_name, const std::string& now, T& target) {
  return cmd->add_option(old_name, target)->group("")->each([old_name, now](const std::string&) {
    std::fprintf(stderr, "qsphere: warning: %s is now %s (docs/vocabulary.md)\n", old_name.c_str(), now.c_str());
  });
}


}  // namespace qsphere::cli
