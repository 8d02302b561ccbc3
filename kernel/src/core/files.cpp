#include "semap/core/files.hpp"

#include <filesystem>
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

}  // namespace semap
