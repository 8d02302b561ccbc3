#include "semap/core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"

namespace semap::log {

spdlog::logger& logger() {
  static std::shared_ptr<spdlog::logger> instance = [] {
    auto l = spdlog::stderr_color_mt("semap");
    l->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
    l->set_level(spdlog::level::warn);
    return l;
  }();
  return *instance;
}

void setLevel(const std::string& level) {
  static const std::vector<std::string> names{"trace", "debug", "info", "warn", "error", "off"};
  static const spdlog::level::level_enum levels[] = {spdlog::level::trace, spdlog::level::debug,
                                                     spdlog::level::info,  spdlog::level::warn,
                                                     spdlog::level::err,   spdlog::level::off};
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == level) {
      logger().set_level(levels[i]);
      return;
    }
  std::string hint = didYouMean(level, names);
  throw InputError("unknown log level '" + level + "' (one of trace, debug, info, warn, error, off)" +
                   (hint.empty() ? "" : "; " + hint));
}

}  // namespace semap::log
