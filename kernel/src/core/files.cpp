#include "semap/core/files.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <system_error>

#include "semap/core/error.hpp"

namespace semap {

void createOutputFolder(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) throw InputError(path + ": cannot create the output folder (" + ec.message() + ")");
  if (!std::filesystem::is_directory(path, ec))
    throw InputError(path + ": cannot create the output folder (a file of that name is in the way)");
}

void refuseOverwritingInput(const std::string& output, const std::vector<std::string>& inputs,
                            const std::string& option) {
  if (output.empty()) throw InputError(option + ": an empty file name");
  std::error_code ec;
  if (!std::filesystem::exists(output, ec)) return;
  for (const auto& input : inputs) {
    std::error_code same;
    if (std::filesystem::equivalent(output, input, same) && !same)
      throw InputError(option + " " + output + ": that is the input file " + input +
                       "; writing there would destroy it (choose another name)");
  }
}

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec)) {  // a device or a pipe: nothing to replace
    std::ofstream out(path, std::ios::binary);
    if (!out) throw InputError(path + ": cannot open file for writing");
    write(out);
    out.flush();
    if (!out) throw InputError(path + ": write error");
    return;
  }
  const fs::path target(path);
  fs::path temporary = target;
  temporary.replace_filename("." + target.filename().string() + "." + std::to_string(::getpid()) + ".tmp");
  auto discard = [&] {
    std::error_code ignored;
    fs::remove(temporary, ignored);
  };
  try {
    {
      std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
      if (!out) throw InputError(path + ": cannot open file for writing");
      write(out);
      out.flush();
      if (!out) throw InputError(path + ": write error");
    }
    fs::rename(temporary, target, ec);
    if (ec) throw InputError(path + ": cannot write (" + ec.message() + ")");
  } catch (...) {
    discard();
    throw;
  }
}

}  // namespace semap
