// Errors that reach the user: one actionable line naming the input and what is wrong.
//
//   if (!file) orate::fail("{}: cannot open file", path.string());
//
// Inner code throws orate::Error; the CLI catches it at the top, prints what(), and exits non-zero.
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

namespace orate {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
  throw Error(fmt::format(format, std::forward<Args>(args)...));
}

// Option range checks, one message everywhere:
//   "{what}: option {name} = {value} is outside [{low}, {high}]" ("(low" when open_low).
// A value that is not finite is always outside.
inline void check_option(std::string_view what, std::string_view name, double value, double low,
                         double high, bool open_low = false) {
  const bool above = open_low ? value > low : value >= low;
  if (!std::isfinite(value) || !above || value > high)
    fail("{}: option {} = {} is outside {}{}, {}]", what, name, value, open_low ? "(" : "[", low,
         high);
}

}  // namespace orate
