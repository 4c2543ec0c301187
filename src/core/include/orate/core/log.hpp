// Logging to stderr through spdlog. Library code logs warnings a user should see (a transcript that
// does not match, a slow renderer); everything else is debug or info.
//
//   orate::log::warn("{}: transcript confidence {:.2f} is low", file, confidence);
#pragma once

#include <spdlog/spdlog.h>

namespace orate::log {

enum class Level { debug, info, warn, error, off };
void set_level(Level level);  // default: warn

namespace detail {
spdlog::logger& logger();  // "orate: LEVEL: message" on stderr
}

template <typename... Args>
void debug(spdlog::format_string_t<Args...> format, Args&&... args) {
  detail::logger().debug(format, std::forward<Args>(args)...);
}
template <typename... Args>
void info(spdlog::format_string_t<Args...> format, Args&&... args) {
  detail::logger().info(format, std::forward<Args>(args)...);
}
template <typename... Args>
void warn(spdlog::format_string_t<Args...> format, Args&&... args) {
  detail::logger().warn(format, std::forward<Args>(args)...);
}

}  // namespace orate::log
