// Errors that reach the user: one actionable line naming the input and what is wrong.
//
//   if (!file) orate::fail("{}: cannot open file", path.string());
//
// Inner code throws orate::Error; the CLI catches it at the top, prints what(), and exits non-zero.
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace orate {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
  throw Error(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace orate
