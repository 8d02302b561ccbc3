#include "commands.hpp"

namespace semap::cli {

void registerLogicCommands(CLI::App& app, GlobalOptions& options) {
  (void)app;
  (void)options;
}

}  // namespace semap::cli
