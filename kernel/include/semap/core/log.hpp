#pragma once
/// @file Logging through spdlog: one named logger of the kernel, shared by
/// the program and every plugin (it lives in libsemap.so).

#include <spdlog/spdlog.h>

#include <string>

namespace semap::log {

/// The kernel's logger ("semap"), created on first use, writing to stderr.
spdlog::logger& logger();
/// Sets the level from "trace|debug|info|warn|error|off"; throws InputError otherwise.
void setLevel(const std::string& level);

template <typename... Args>
void info(fmt::format_string<Args...> f, Args&&... args) { logger().info(f, std::forward<Args>(args)...); }
template <typename... Args>
void debug(fmt::format_string<Args...> f, Args&&... args) { logger().debug(f, std::forward<Args>(args)...); }
template <typename... Args>
void warn(fmt::format_string<Args...> f, Args&&... args) { logger().warn(f, std::forward<Args>(args)...); }
template <typename... Args>
void error(fmt::format_string<Args...> f, Args&&... args) { logger().error(f, std::forward<Args>(args)...); }

}  // namespace semap::log
