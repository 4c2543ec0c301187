#include "orate/core/log.hpp"

#include <spdlog/sinks/stdout_sinks.h>

namespace orate::log {

namespace detail {
spdlog::logger& logger() {
  static auto instance = [] {
    auto made = spdlog::stderr_logger_mt("orate");
    made->set_pattern("orate: %l: %v");
    made->set_level(spdlog::level::warn);
    return made;
  }();
  return *instance;
}
}  // namespace detail

void set_level(Level level) {
  auto& logger = detail::logger();
  switch (level) {
    case Level::debug:
      logger.set_level(spdlog::level::debug);
      break;
    case Level::info:
      logger.set_level(spdlog::level::info);
      break;
    case Level::warn:
      logger.set_level(spdlog::level::warn);
      break;
    case Level::error:
      logger.set_level(spdlog::level::err);
      break;
    case Level::off:
      logger.set_level(spdlog::level::off);
      break;
  }
}

}  // namespace orate::log
