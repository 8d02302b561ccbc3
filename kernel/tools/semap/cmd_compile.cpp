// semap compile / semap stats: a world file becomes its ProbLog program and
// one POMDP-IR per partition.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "semap/compile/compiler.hpp"
#include "semap/core/error.hpp"
#include "semap/core/files.hpp"
#include "semap/core/seeder.hpp"
#include "semap/dsl/loader.hpp"
#include "semap/plugin/config.hpp"
#include "semap/plugin/loader.hpp"
#include "semap/pomdp/io.hpp"
#include "semap/pomdp/pomdpx.hpp"

namespace semap::cli {
namespace {

struct CompileOptions {
  std::string file;
  std::string emit = "problog,pomdp";
  std::string out = ".";
  std::string inference;  ///< empty: the run config's ([inference] name, default exact)
  std::string partitioner;
  bool json = false;
};

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) items.push_back(item);
  return items;
}

void writeText(const std::filesystem::path& path, const std::string& text) {
  // write-then-rename: a failed run never leaves half a file (or its temporary) behind
  writeFileAtomically(path.string(), [&](std::ostream& out) { out << text; });
}

nlohmann::json partitionJson(const compile::CompiledPartition& p, const world::WorldModel& w) {
  nlohmann::json j;
  j["name"] = p.partition.name;
  j["states"] = p.model.numStates();
  j["observations"] = p.model.numObservations();
  j["domain_actions"] = p.model.actionNames;
  for (size_t f = 0; f < p.factored.stateFactors.size(); ++f)
    j["state_factors"].push_back({{"name", p.factored.stateFactors[f].name}, {"values", p.factored.stateFactors[f].values}});
  for (const auto& ir : p.model.informationRewards) j["information_rewards"].push_back({{"name", ir.name}, {"choices", ir.choiceNames}});
  for (int q : p.waypoints) {
    const auto& pl = w.placements[q];
    j["waypoints"].push_back({{"name", pl.name}, {"source", pl.location.str()}});
  }
  for (const auto& o : p.objects) {
    nlohmann::json values = nlohmann::json::array();
    for (int q : o.localPlacements) values.push_back(w.placements[q].name);
    values.push_back("none");
    j["objects"].push_back({{"name", w.objects[o.object].name}, {"source", w.objects[o.object].location.str()}, {"values", values}});
  }
  j["source"] = p.partition.location.str();
  return j;
}

int runCompile(const CompileOptions& o, const GlobalOptions& options) {
  PluginChoices flags;
  flags.inference = o.inference;
  flags.partitioner = o.partitioner;
  RunConfig config = runConfigFor(options.configFile, options.overrides, flags);
  dsl::LoadOptions load;
  load.partitionsReplaced = config.partitionerNamed();
  world::WorldModel world = dsl::loadWorldOrThrow(o.file, load);
  auto parts = compile::makePartitions(world, config.partitioner);  // as `semap run` makes them
  auto backend = config.makeInferenceBackend();
  if (!backend->capabilities().exact) announceSeed(options);
  backend->setSeed(Seeder(options.seed).seedFor("inference"));  // as `semap run` seeds it: the same models
  compile::Compiler compiler(world, backend);
  createOutputFolder(o.out);
  std::string stem = std::filesystem::path(o.file).stem().string();
  const auto emits = splitList(o.emit);  // checked by emitFormats() with the command line
  auto wants = [&](const std::string& e) { return std::find(emits.begin(), emits.end(), e) != emits.end(); };
  std::vector<std::string> written;
  // never over a file the world was read from (`semap compile st.pl --out .`)
  const std::vector<std::string> inputs = world.files.empty() ? std::vector<std::string>{o.file} : world.files;
  auto writeText = [&](const std::filesystem::path& path, const std::string& text) {
    refuseOverwritingInput(path.string(), inputs, "--out");
    cli::writeText(path, text);
  };
  if (wants("problog")) {
    auto path = std::filesystem::path(o.out) / (stem + ".pl");
    writeText(path, compiler.problogProgram(compile::GlobalBelief::initial(world)));
    written.push_back(path.string());
  }
  nlohmann::json manifest;
  manifest["world"] = o.file;
  // the partitions' models are built only for what needs them: --emit problog alone needs none
  const bool models = wants("pomdp") || wants("pomdpx") || wants("json");
  for (const auto& part : models ? parts : std::vector<world::Partition>{}) {
    compile::CompiledPartition cp = compiler.compilePartition(part);
    std::string base = stem + "-" + part.name;
    if (wants("pomdp")) {
      auto path = std::filesystem::path(o.out) / (base + ".pomdp");
      writeText(path, pomdp::toPomdpString(pomdp::flattenInformationRewards(cp.model)));
      written.push_back(path.string());
    }
    if (wants("pomdpx")) {
      auto path = std::filesystem::path(o.out) / (base + ".pomdpx");
      std::ostringstream ss;
      pomdp::writePomdpx(cp.factored, ss);
      writeText(path, ss.str());
      written.push_back(path.string());
    }
    manifest["partitions"].push_back(partitionJson(cp, world));
  }
  if (wants("json")) {
    auto path = std::filesystem::path(o.out) / (stem + ".json");
    writeText(path, manifest.dump(2) + "\n");
    written.push_back(path.string());
  }
  for (const auto& f : written) std::cout << "wrote " << f << "\n";
  return 0;
}

int runStats(const CompileOptions& o, const GlobalOptions& options) {
  PluginChoices flags;
  flags.partitioner = o.partitioner;
  const RunConfig config = runConfigFor(options.configFile, options.overrides, flags);
  dsl::LoadOptions load;
  load.partitionsReplaced = config.partitionerNamed();
  world::WorldModel world = dsl::loadWorldOrThrow(o.file, load);
  auto parts = compile::makePartitions(world, config.partitioner);
  world::Partition whole{"whole", {}, {}};
  for (size_t q = 0; q < world.placements.size(); ++q) whole.placements.push_back(static_cast<int>(q));
  std::vector<compile::PartitionSize> sizes;
  for (const auto& p : parts) sizes.push_back(compile::partitionSize(world, p));
  compile::PartitionSize flat = compile::partitionSize(world, whole);
  double total = 0;
  for (const auto& s : sizes) total += s.statesExact;
  // counts past 10^15 (a whole house's product) in scientific form, exact below
  auto number = [](double x) {
    std::ostringstream out;
    if (x < 1e15)
      out << static_cast<unsigned long long>(x);
    else
      out << std::setprecision(3) << std::scientific << x;
    return out.str();
  };
  auto jsonNumber = [](double x) { return x < 9e15 ? nlohmann::json(static_cast<uint64_t>(x)) : nlohmann::json(x); };
  if (o.json) {
    nlohmann::json j;
    j["world"] = o.file;
    auto one = [&jsonNumber](const compile::PartitionSize& s) {
      return nlohmann::json{{"name", s.name},
                            {"states", jsonNumber(s.statesExact)},
                            {"domain_actions", s.domainActions},
                            {"ir_factors", s.informationRewardChoices},
                            {"observations", s.observations},
                            {"joint_actions", s.jointActions}};
    };
    for (const auto& s : sizes) j["partitions"].push_back(one(s));
    j["whole"] = one(flat);
    j["total_states"] = jsonNumber(total);
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  auto count = [](size_t n, const char* noun) { return std::to_string(n) + " " + noun + (n == 1 ? "" : "s"); };
  std::cout << "world " << world.name << " (" << o.file << "): " << count(world.placements.size(), "placement") << ", "
            << count(world.objects.size(), "object") << ", " << count(parts.size(), "partition") << "\n\n";
  // IR choices per factor, a run of four or more equal ones as a power (8^40, not 8x8x...x8)
  auto irText = [](const compile::PartitionSize& s) {
    std::ostringstream ir;
    const auto& c = s.informationRewardChoices;
    for (size_t i = 0; i < c.size();) {
      size_t j = i;
      while (j < c.size() && c[j] == c[i]) ++j;
      for (size_t k = i; k < (j - i >= 4 ? i + 1 : j); ++k) ir << (ir.tellp() > 0 ? "x" : "") << c[k];
      if (j - i >= 4) ir << "^" << j - i;
      i = j;
    }
    return ir.str().empty() ? std::string("-") : ir.str();
  };
  // the name and IR columns widen to their longest entry, so the columns stay aligned
  size_t nameWidth = 16, irWidth = 14;
  for (const auto& s : sizes) {
    nameWidth = std::max(nameWidth, s.name.size() + 2);
    irWidth = std::max(irWidth, irText(s).size() + 2);
  }
  irWidth = std::max(irWidth, irText(flat).size() + 2);
  const auto nw = static_cast<int>(nameWidth), iw = static_cast<int>(irWidth);
  auto row = [&](const compile::PartitionSize& s) {
    std::cout << std::left << std::setw(nw) << s.name << std::right << std::setw(10) << number(s.statesExact)
              << std::setw(10) << s.domainActions << std::setw(iw) << irText(s) << std::setw(15)
              << number(static_cast<double>(s.observations)) << std::setw(14) << std::setprecision(4) << s.jointActions
              << "\n";
  };
  std::cout << std::left << std::setw(nw) << "partition" << std::right << std::setw(10) << "|S|" << std::setw(10)
            << "|A_d|" << std::setw(iw) << "IR choices" << std::setw(15) << "|O|" << std::setw(14) << "joint |A|"
            << "\n";
  for (const auto& s : sizes) row(s);
  std::cout << std::string(nameWidth + irWidth + 49, '-') << "\n";
  row(flat);
  std::cout << "\npartitioned: " << number(total) << " states in all; one flat model: " << number(flat.statesExact)
            << " states (" << std::setprecision(3) << (total > 0 ? flat.statesExact / total : 0) << "x more)\n";
  return 0;
}

}  // namespace

namespace {

// --emit's formats: an empty or unknown one is a usage error (exit 2)
CLI::Validator emitFormats() {
  return CLI::Validator(
      [](std::string& text) {
        const std::vector<std::string> known{"problog", "pomdp", "pomdpx", "json"};
        const auto emits = splitList(text);
        if (emits.empty()) return std::string("no format given (problog, pomdp, pomdpx, json)");
        for (const auto& e : emits)
          if (std::find(known.begin(), known.end(), e) == known.end())
            return "unknown format '" + e + "' (problog, pomdp, pomdpx, json)" +
                   (didYouMean(e, known).empty() ? "" : "; " + didYouMean(e, known));
        return std::string();
      },
      "FORMATS");
}

}  // namespace

void registerCompileCommands(CLI::App& app, GlobalOptions& options) {
  auto compileOpts = std::make_shared<CompileOptions>();
  auto* compile = app.add_subcommand("compile", "compile a world to its ProbLog program and one POMDP-IR per partition");
  compile->add_option("file", compileOpts->file, "world file")->required()->check(inputFile());
  compile->add_option("--emit", compileOpts->emit, "comma-separated: problog, pomdp, pomdpx, json")
      ->capture_default_str()
      ->check(emitFormats());
  compile->add_option("--out", compileOpts->out, "output folder")->capture_default_str();
  compile->add_option("--inference", compileOpts->inference,
                      "inference backend plugin (default: the run config's, exact; its parameters: --set inference.KEY=V)");
  compile->add_option("--partitioner", compileOpts->partitioner, "partitioner plugin (default: the run config's when it names one, else the world's)");
  compile->callback([compileOpts, &options] {
    if (int rc = runCompile(*compileOpts, options)) throw CLI::RuntimeError(rc);
  });

  auto statsOpts = std::make_shared<CompileOptions>();
  auto* stats = app.add_subcommand("stats", "sizes of each partition's POMDP-IR against one flat model of the house");
  stats->add_option("file", statsOpts->file, "world file")->required()->check(inputFile());
  stats->add_option("--partitioner", statsOpts->partitioner, "partitioner plugin (default: the run config's when it names one, else the world's)");
  stats->add_flag("--json", statsOpts->json, "one JSON object");
  stats->callback([statsOpts, &options] {
    if (int rc = runStats(*statsOpts, options)) throw CLI::RuntimeError(rc);
  });
}

}  // namespace semap::cli
