// Internal to the pomdp area: the shortest text that reads back as the same
// double (std::to_chars), shared by the .pomdp, POMDPX and .policy writers so
// that every file round-trips exactly.
#pragma once

#include <charconv>
#include <string>

namespace semap::pomdp::detail {

inline std::string shortestNumber(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

}  // namespace semap::pomdp::detail
