// `semap check FILE`: parse and check a world file (and its imports); print a
// one-line summary on success, every diagnostic on stderr otherwise.

#include <fmt/format.h>

#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "semap/core/error.hpp"
#include "semap/dsl/loader.hpp"
#include "semap/world/partitioning.hpp"

namespace semap::cli {
namespace {

struct CheckOptions {
  std::string file;
  std::string scenario;
  bool verbose = false;
  bool warningsAsErrors = false;
};

/// The partitions the world's bundled partitioner makes, or -1 when it is a plugin not bundled.
long bundledPartitionCount(const world::WorldModel& w) {
  if (!w.partitions.empty()) return static_cast<long>(w.partitions.size());
  if (w.partitioner == "rooms") return static_cast<long>(world::partitionByRooms(w).size());
  if (w.partitioner == "whole") return static_cast<long>(world::partitionWhole(w).size());
  if (w.partitioner == "cluster") {
    world::ClusterOptions o;
    auto p = w.partitionerParameters;
    try {
      if (p.count("max_placements")) o.maxPlacements = std::stoi(p["max_placements"]);
      if (p.count("max_states")) o.maxStates = std::stoll(p["max_states"]);
      if (p.count("max_link_distance")) o.maxLinkDistance = std::stod(p["max_link_distance"]);
      if (p.count("linkage")) o.linkage = p["linkage"];
    } catch (const std::exception&) {
      return -1;
    }
    return static_cast<long>(world::partitionByClusters(w, o).size());
  }
  return -1;
}

/// "1 room", "2 rooms".
std::string count(size_t n, const std::string& noun) { return std::to_string(n) + " " + noun + (n == 1 ? "" : "s"); }

std::string summary(const world::WorldModel& w) {
  std::ostringstream o;
  o << w.name << ": " << count(w.rooms.size(), "room") << ", " << count(w.placements.size(), "placement") << ", "
    << count(w.connections.size(), "connection") << ", " << count(w.objects.size(), "object") << ", ";
  long n = bundledPartitionCount(w);
  if (!w.partitions.empty())
    o << count(static_cast<size_t>(n), "explicit partition");
  else o << "partitions by " << w.partitioner << (n >= 0 ? " (" + std::to_string(n) + ")" : std::string());
  if (w.objective.kind == world::Objective::Kind::InformationGain)
    o << ", objective information gain (beta " << fmt::format("{}", w.objective.beta)
      << ")";  // as written: 0.9999999999 is not 1
  else
    o << ", objective task carry " << w.objects[w.objective.carried].name << " " << w.objective.relation << " "
      << w.objects[w.objective.target].name;
  if (w.scenario)
    o << ", scenario '" << w.scenario->name << "' (" << count(static_cast<size_t>(w.scenario->steps), "step") << ", "
      << count(w.scenario->moves.size(), "move") << ", E " << fmt::format("{}", w.scenario->sensorErrorFactor) << ")";
  if (w.scenarios.size() > 1) o << " of " << w.scenarios.size();
  o << ", " << count(w.files.size(), "file");
  return o.str();
}

}  // namespace

void registerDslCommands(CLI::App& app, GlobalOptions& options) {
  (void)options;
  auto opts = std::make_shared<CheckOptions>();
  auto* check = app.add_subcommand("check", "Check a world file and its imports; print a summary or every error");
  check->add_option("file", opts->file, "the .world file")->required()->check(inputFile());
  check->add_option("--scenario", opts->scenario, "select a scenario by name (default: the first)");
  check->add_flag("-v,--verbose", opts->verbose, "print the whole checked world model");
  check->add_flag("--werror", opts->warningsAsErrors, "treat warnings as errors");
  check->callback([opts] {
    DiagnosticSink sink;
    dsl::LoadOptions load;
    load.scenario = opts->scenario;
    world::WorldModel w = dsl::loadWorld(opts->file, sink, load);
    sink.render(std::cerr);
    const size_t warnings = sink.diagnostics().size() - sink.errorCount();
    if (sink.hasErrors() || (opts->warningsAsErrors && warnings > 0)) {
      std::cerr << opts->file << ": " << sink.errorCount() << (sink.errorCount() == 1 ? " error" : " errors");
      if (opts->warningsAsErrors && warnings > 0)
        std::cerr << ", " << warnings << (warnings == 1 ? " warning" : " warnings") << " (errors under --werror)";
      std::cerr << "\n";
      std::exit(1);
    }
    std::cout << summary(w) << "\n";
    if (opts->verbose) std::cout << w.describe();
  });
}

}  // namespace semap::cli
