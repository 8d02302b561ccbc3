#include "commands.hpp"

namespace semap::cli {

void registerCompileCommands(CLI::App& app, GlobalOptions& options) {
  (void)app;
  (void)options;
}

}  // namespace semap::cli
