#include "orate/core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

namespace orate::log {

void set_level(Level level) {
  static auto logger = [] {
    auto sink = spdlog::stderr_color_st("orate");
    sink->set_pattern("orate: %l: %v");
    spdlog::set_default_logger(sink);
    return sink;
  }();
  switch (level) {
    case Level::debug: logger->set_level(spdlog::level::debug); break;
    case Level::info: logger->set_level(spdlog::level::info); break;
    case Level::warn: logger->set_level(spdlog::level::warn); break;
    case Level::error: logger->set_level(spdlog::level::err); break;
    case Level::off: logger->set_level(spdlog::level::off); break;
  }
}

}  // namespace orate::log
