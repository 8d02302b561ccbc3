#include "semap/pomdp/model_file.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <new>

#include "semap/core/error.hpp"
#include "semap/pomdp/factored.hpp"
#include "semap/pomdp/io.hpp"
#include "semap/pomdp/pomdpx.hpp"

namespace semap::pomdp {

namespace {

bool endsWithNoCase(const std::string& s, const std::string& lowerSuffix) {
  if (s.size() < lowerSuffix.size()) return false;
  return std::equal(lowerSuffix.rbegin(), lowerSuffix.rend(), s.rbegin(),
                    [](char want, char c) { return std::tolower(static_cast<unsigned char>(c)) == want; });
}

}  // namespace

std::string modelNameFromPath(const std::string& path) {
  const std::string name = std::filesystem::path(path).filename().string();
  for (const char* ext : {".pomdpx", ".pomdp"}) {
    const std::string e(ext);
    if (name.size() > e.size() && endsWithNoCase(name, e)) return name.substr(0, name.size() - e.size());
  }
  return name;
}

ModelFormat detectModelFormat(const std::string& path) {
  if (endsWithNoCase(path, ".pomdpx")) return ModelFormat::Pomdpx;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  char head[1024];
  in.read(head, sizeof head);
  const std::streamsize n = in.gcount();
  for (std::streamsize i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(head[i]);
    if (std::isspace(c)) continue;
    // a UTF-8 byte-order mark may precede an XML declaration
    if (c == 0xEF && i + 2 < n && static_cast<unsigned char>(head[i + 1]) == 0xBB &&
        static_cast<unsigned char>(head[i + 2]) == 0xBF) {
      i += 2;
      continue;
    }
    return c == '<' ? ModelFormat::Pomdpx : ModelFormat::Cassandra;
  }
  return ModelFormat::Cassandra;  // empty: the .pomdp reader says what is missing
}

Model readModelFile(const std::string& path, double tolerance) {
  try {
    if (detectModelFormat(path) == ModelFormat::Cassandra) {
      PomdpReadOptions options;
      options.tolerance = tolerance;
      return readPomdpFile(path, options);
    }
    try {
      return toFlat(readPomdpxFile(path, tolerance));
    } catch (const ModelError& e) {
      // a table that does not fit its variables, or a joint model too large
      const std::string what = e.what();
      throw InputError(what.rfind(path, 0) == 0 ? what : path + ": error: " + what);
    }
  } catch (const std::bad_alloc&) {
    // e.g. a 120-byte file declaring ten million states with dense rows
    throw InputError(path +
                     ": error: out of memory while reading the model: it is too large for this machine's memory");
  }
}

}  // namespace semap::pomdp
