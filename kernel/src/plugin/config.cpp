// The run configuration (docs/run-config.md). toml++ stays in this file:
// the public header speaks only in kernel types.
#include "semap/plugin/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "semap/core/error.hpp"
#include "semap/core/text.hpp"
#include "semap/plugin/loader.hpp"

namespace semap {

const std::vector<ParamSpec>& solveKeys() {
  static const std::vector<ParamSpec> keys{
      ParamSpec::real("timeout", 10.0, 0.0, std::nullopt,
                      "seconds each solve (one partition's POMDP) may take, > 0; inf = no limit"),
      ParamSpec::real("precision", 1e-3, 0.0, std::nullopt,
                      "stop when upper - lower bound at the initial belief is at most this"),
      ParamSpec::integer("max_iterations", 0, 0, std::nullopt, "iterations each solve may take; 0 = no limit"),
      ParamSpec::real("memory", std::numeric_limits<double>::infinity(), 0.0, std::nullopt,
                      "resident memory in MB (2^20 bytes) past which solves stop with their best policy so far, > 0; "
                      "inf = no limit"),
  };
  return keys;
}

const std::vector<ParamSpec>& runKeys() {
  static const std::vector<ParamSpec> keys{
      ParamSpec::integer("steps", 0, 0, 1e9, "length of a simulated run in steps; 0 = the scenario's own"),
      ParamSpec::integer("runs", 4, 1, 1e6,
                         "seeds per point of a sweep (--sweep-error, --vary; --seeds overrides it), derived from the "
                         "root seed; a plain `semap run` is one run"),
      ParamSpec::integer("max_partition_steps", 25, 1, 1e9,
                         "steps a partition's policy keeps control before the knowledge layer selects again"),
      ParamSpec::integer("checkpoint_every", 0, 0, 1e9, "steps between checkpoints; 0 = none"),
      ParamSpec::string("out", "", "output folder; empty = a new folder under runs/"),
  };
  return keys;
}

namespace {

const std::vector<std::string> kSections{"solver", "inference", "partitioner", "run"};

std::optional<Category> categoryOfSection(const std::string& s) {
  if (s == "solver") return Category::Solver;
  if (s == "inference") return Category::Inference;
  if (s == "partitioner") return Category::Partitioner;
  return std::nullopt;
}

/// One `key = value` from the file or from --set, before it is checked.
struct Entry {
  std::string section;
  std::string key;
  std::optional<ParamValue> value;  ///< from TOML (typed)
  std::string text;                 ///< from --set (typed by the spec)
  std::string typeError;            ///< a TOML value of no parameter type (array, table, date)
  SourceLocation location;
  bool fromOverride = false;
};

SourceLocation locationOf(const toml::source_region& r, const std::string& file, int length = 1) {
  SourceLocation loc;
  loc.file = file;
  loc.line = static_cast<int>(r.begin.line);
  loc.column = static_cast<int>(r.begin.column);
  loc.length = std::max(1, length);
  return loc;
}

/// The first control character of `text` (U+0000 to U+001F but TAB, and
/// DEL) as "U+0000 at character 12", or empty. TOML lets a string hold one
/// through an escape (\u0000); a path or name holding one is cut there by
/// the system, and the printed configuration would not read back.
std::string controlCharacter(const std::string& text) {
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (isControlCharacter(c)) {
      char code[8];
      std::snprintf(code, sizeof code, "U+%04X", c);
      return std::string(code) + " at character " + std::to_string(i + 1);
    }
  }
  return {};
}

/// A TOML value as a parameter value, or the name of what it is instead.
std::optional<ParamValue> fromToml(const toml::node& node, std::string& what) {
  if (auto b = node.as_boolean()) return ParamValue(b->get());
  if (auto i = node.as_integer()) return ParamValue(static_cast<int64_t>(i->get()));
  if (auto f = node.as_floating_point()) return ParamValue(f->get());
  if (auto s = node.as_string()) {
    const std::string control = controlCharacter(s->get());
    if (control.empty()) return ParamValue(s->get());
    what = "a string holding a control character (" + control + ")";
    return std::nullopt;
  }
  if (node.is_array()) what = "an array";
  else if (node.is_table()) what = "a table";
  else what = "a date or time";
  return std::nullopt;
}

/// A table's entries in the order of the file: toml++ walks a table by key,
/// which put the diagnostics of a file out of line order.
std::vector<std::pair<const toml::key*, const toml::node*>> inFileOrder(const toml::table& table) {
  std::vector<std::pair<const toml::key*, const toml::node*>> out;
  for (auto&& [k, v] : table) out.emplace_back(&k, &v);
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    const toml::source_position& x = a.first->source().begin;
    const toml::source_position& y = b.first->source().begin;
    return x.line != y.line ? x.line < y.line : x.column < y.column;
  });
  return out;
}

/// A hint for toml++'s "could not determine value type", which is what an
/// unquoted string gives (`name = sarsop`): the line with the value quoted.
std::string syntaxHint(const toml::parse_error& e, const std::string& text) {
  if (std::string(e.description()).find("could not determine value type") == std::string::npos) return "";
  std::istringstream lines(text);
  std::string line;
  for (size_t n = 0; n < e.source().begin.line && std::getline(lines, line);) ++n;
  auto trim = [](std::string s) {
    const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t\r");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  const size_t eq = line.find('=');
  std::string key = eq == std::string::npos ? "" : trim(line.substr(0, eq));
  std::string value = eq == std::string::npos ? "" : trim(line.substr(eq + 1));
  if (const size_t hash = value.find('#'); hash != std::string::npos) value = trim(value.substr(0, hash));
  if (key.empty() || value.empty()) return "quote strings: name = \"sarsop\"";
  return "quote strings: " + key + " = \"" + value + "\"";
}

class Builder {
 public:
  Builder() = default;

  DiagnosticSink sink;
  std::vector<Entry> entries;

  /// Reads the file's entries; false on a TOML syntax error (reported),
  /// after which nothing else is meaningful. An unknown section is reported
  /// and skipped, and the rest is still checked.
  bool readToml(const std::string& text, const std::string& name) {
    auto buffer = std::make_shared<SourceBuffer>(name, text);
    sink.addSource(buffer);
    toml::table root;
    try {
      root = toml::parse(text, name);
    } catch (const toml::parse_error& e) {
      sink.error(locationOf(e.source(), name), std::string(e.description()), syntaxHint(e, text));
      return false;
    }
    for (const auto& [keyPtr, nodePtr] : inFileOrder(root)) {
      const toml::key& key = *keyPtr;
      const toml::node& node = *nodePtr;
      const std::string section(key.str());
      SourceLocation where = locationOf(key.source(), name, static_cast<int>(section.size()));
      if (std::find(kSections.begin(), kSections.end(), section) == kSections.end()) {
        sink.error(where, "unknown section '" + section + "' (one of solver, inference, partitioner, run)",
                   didYouMean(section, kSections));
        continue;
      }
      auto table = node.as_table();
      if (!table) {
        sink.error(where, "'" + section + "' must be a section: write [" + section + "] and its keys below it");
        continue;
      }
      for (const auto& [kPtr, vPtr] : inFileOrder(*table)) {
        const toml::key& k = *kPtr;
        const toml::node& v = *vPtr;
        Entry e;
        e.section = section;
        e.key = std::string(k.str());
        e.location = locationOf(k.source(), name, static_cast<int>(e.key.size()));
        std::string what;
        e.value = fromToml(v, what);
        if (!e.value) e.typeError = what;
        e.location = locationOf(v.source(), name);  // value errors point at the value
        keyLocations_[entries.size()] = locationOf(k.source(), name, static_cast<int>(e.key.size()));
        entries.push_back(std::move(e));
      }
    }
    return true;
  }

  void readOverride(const std::string& text) {
    SourceLocation where;
    where.file = "--set " + text;
    size_t eq = text.find('=');
    size_t dot = text.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq) {
      sink.error(where, "expected section.key=value, e.g. --set solver.timeout=5");
      return;
    }
    Entry e;
    e.section = text.substr(0, dot);
    e.key = text.substr(dot + 1, eq - dot - 1);
    e.text = text.substr(eq + 1);
    e.location = where;
    e.fromOverride = true;
    if (const std::string control = controlCharacter(e.text); !control.empty()) {
      sink.error(where, "the value holds a control character (" + control + ")");
      return;
    }
    if (std::find(kSections.begin(), kSections.end(), e.section) == kSections.end()) {
      sink.error(where, "unknown section '" + e.section + "' (one of solver, inference, partitioner, run)",
                 didYouMean(e.section, kSections));
      return;
    }
    keyLocations_[entries.size()] = where;
    entries.push_back(std::move(e));
  }

  /// A command's plugin flag: wins over every `name` entry; when it differs
  /// from the file's plugin, the file's other keys of the section that are
  /// not general keys are dropped (checked in build()).
  void choose(const std::string& section, const std::string& plugin, const std::string& flag) {
    if (plugin.empty()) return;
    std::string fileName;
    for (const auto& e : entries)
      if (e.section == section && e.key == "name" && !e.fromOverride && e.value &&
          std::holds_alternative<std::string>(*e.value))
        fileName = std::get<std::string>(*e.value);
    if (plugin != fileName) dropFileValues_.push_back(section);
    Entry e;
    e.section = section;
    e.key = "name";
    e.text = plugin;
    e.location.file = flag + " " + plugin;
    e.fromOverride = true;
    keyLocations_[entries.size()] = e.location;
    entries.push_back(std::move(e));
  }

  void choose(const PluginChoices& c) {
    choose("solver", c.solver, "--solver");
    choose("inference", c.inference, c.inferenceFlag);
    choose("partitioner", c.partitioner, "--partitioner");
  }

  RunConfig build(const std::string& source) {
    RunConfig cfg;
    cfg.source = source;
    // 1. the plugin of each category: the last `name` wins (overrides, then
    // the command's flag, come last)
    std::map<std::string, const Entry*> nameEntry;
    for (const auto& e : entries)
      if (e.key == "name" && categoryOfSection(e.section)) nameEntry[e.section] = &e;
    std::map<std::string, const PluginManifest*> chosen;
    for (const auto& section : {"solver", "inference", "partitioner"}) {
      PluginSelection& sel = selection(cfg, section);
      bool mentioned = std::any_of(entries.begin(), entries.end(), [&](const Entry& e) { return e.section == section; });
      auto it = nameEntry.find(section);
      if (it != nameEntry.end()) {
        const Entry& e = *it->second;
        std::string name;
        if (e.fromOverride)
          name = unquotedValue(e.text);  // quotes optional, as for every string value of --set
        else if (e.value && std::holds_alternative<std::string>(*e.value))
          name = std::get<std::string>(*e.value);
        else {
          sink.error(e.location, "'" + std::string(section) + ".name' must be a string, the name of a " + section +
                                     " plugin");
          continue;
        }
        sel.name = name;
        sel.location = e.location;
      }
      if (!mentioned) continue;  // the default plugin is checked when it is made
      chosen[section] = findManifest(section, sel, it != nameEntry.end() ? it->second->location : SourceLocation{});
    }
    // 2. every other key, checked against its table
    for (size_t i = 0; i < entries.size(); ++i) {
      const Entry& e = entries[i];
      if (e.key == "name" && categoryOfSection(e.section)) continue;
      const std::vector<ParamSpec>* generalKeys = nullptr;
      ParamSet* generalTarget = nullptr;
      if (e.section == "solver") {
        generalKeys = &solveKeys();
        generalTarget = &cfg.solve;
      } else if (e.section == "run") {
        generalKeys = &runKeys();
        generalTarget = &cfg.run;
      }
      const ParamSpec* spec = nullptr;
      ParamSet* target = nullptr;
      if (generalKeys) {
        auto it = std::find_if(generalKeys->begin(), generalKeys->end(), [&](const ParamSpec& s) { return s.name == e.key; });
        if (it != generalKeys->end()) {
          spec = &*it;
          target = generalTarget;
        }
      }
      const PluginManifest* m = nullptr;
      if (!spec && !e.fromOverride &&
          std::find(dropFileValues_.begin(), dropFileValues_.end(), e.section) != dropFileValues_.end())
        continue;  // given in the file for the plugin the command's flag replaced
      if (!spec && categoryOfSection(e.section)) {
        auto c = chosen.find(e.section);
        if (c == chosen.end() || c->second == nullptr) {
          // The plugin's name was an error, so its own parameters cannot be
          // checked; a misspelt general key can, and is reported with it (every
          // error at once), unless some plugin of the category declares it.
          if (generalKeys && c != chosen.end()) reportMisspeltGeneralKey(e, i, *generalKeys);
          continue;
        }
        m = c->second;
        auto it = std::find_if(m->parameters.begin(), m->parameters.end(), [&](const ParamSpec& s) { return s.name == e.key; });
        if (it != m->parameters.end()) {
          spec = &*it;
          target = &selection(cfg, e.section).values;
        }
      }
      SourceLocation keyLoc = keyLocations_.count(i) ? keyLocations_[i] : e.location;
      if (!spec) {
        std::vector<std::string> names;
        auto add = [&names](const std::string& n) {
          if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
        };
        if (generalKeys)
          for (const auto& s : *generalKeys) add(s.name);
        if (m)
          for (const auto& s : m->parameters) add(s.name);
        if (categoryOfSection(e.section)) add("name");
        std::string owner = m ? toString(m->category) + " plugin '" + m->name + "'" : "section [" + e.section + "]";
        std::string known;
        for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
        std::string hint = didYouMean(e.key, names);
        if (hint.empty() && m) hint = otherOwners(*m, e.key);
        sink.error(keyLoc,
                   "unknown key '" + e.key + "' for " + owner + " (known: " + (known.empty() ? "none" : known) + ")",
                   hint);
        continue;
      }
      ParamValue value;
      std::optional<std::string> err;
      if (e.fromOverride) {
        err = parseParam(*spec, e.text, value);
      } else if (!e.value) {
        err = "parameter '" + spec->name + "' expects a " + toString(spec->type) + " value, got " + e.typeError;
      } else {
        value = *e.value;
        err = checkParam(*spec, value);
      }
      // as for `semap solve --timeout` and `--memory`, a limit is positive (the
      // spec's range, [0, inf], cannot say so); a timeout of 0 used to mean
      // "no limit" silently, which is what inf says. Negative values get the
      // same sentence.
      if (target == &cfg.solve && (spec->name == "timeout" || spec->name == "memory")) {
        const double* real = std::get_if<double>(&value);
        const int64_t* integer = std::get_if<int64_t>(&value);
        if ((real && *real <= 0) || (integer && *integer <= 0))
          err = "parameter '" + spec->name + "' = " + toString(value) +
                (spec->name == "timeout" ? " is not a time limit: give a positive number of seconds"
                                         : " is not a memory limit: give a positive number of MB") +
                ", or inf for no limit";
      }
      if (err) {
        sink.error(e.location, (m ? "plugin '" + m->name + "': " : std::string()) + *err,
                   spec->help.empty() ? std::string() : spec->name + ": " + spec->help);
        continue;
      }
      if (target != &cfg.solve && target != &cfg.run)
        selection(cfg, e.section).valueLocations[spec->name] = e.fromOverride ? e.location : keyLoc;
      target->set(spec->name, std::move(value));
    }
    // the sections were checked while reading, the values here: in the file's order
    sink.sortByLocation(source);
    sink.throwIfErrors();
    return cfg;
  }

 private:
  std::optional<std::vector<PluginManifest>> manifests_;  ///< read when a plugin section is first checked
  std::map<size_t, SourceLocation> keyLocations_;
  std::vector<std::string> dropFileValues_;  ///< sections whose plugin a command's flag replaced

  /// An `e.key` close to one of `generalKeys` that no plugin of its
  /// section's category declares: an unknown key, with "did you mean".
  void reportMisspeltGeneralKey(const Entry& e, size_t index, const std::vector<ParamSpec>& generalKeys) {
    std::vector<std::string> names;
    for (const auto& k : generalKeys) names.push_back(k.name);
    const std::string hint = didYouMean(e.key, names);
    if (hint.empty()) return;
    const Category category = *categoryOfSection(e.section);
    for (const auto& m : manifests())
      if (m.category == category &&
          std::any_of(m.parameters.begin(), m.parameters.end(), [&](const ParamSpec& p) { return p.name == e.key; }))
        return;
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    sink.error(keyLocations_.count(index) ? keyLocations_[index] : e.location,
               "unknown key '" + e.key + "' in section [" + e.section + "] (general keys: " + known +
                   "; the plugin's own are not known while its name is not)",
               hint);
  }

  const std::vector<PluginManifest>& manifests() {
    if (!manifests_) manifests_ = discoverPlugins();
    return *manifests_;
  }

  /// "'max_beliefs' is a parameter of solver plugin 'pbvi' ...": the plugins
  /// of m's category other than m that declare `key`, or "" when none does.
  std::string otherOwners(const PluginManifest& m, const std::string& key) {
    std::vector<std::string> owners;
    for (const auto& other : manifests())
      if (other.category == m.category && other.name != m.name &&
          std::any_of(other.parameters.begin(), other.parameters.end(),
                      [&](const ParamSpec& s) { return s.name == key; }))
        owners.push_back("'" + other.name + "'");
    if (owners.empty()) return "";
    std::string list;
    for (const auto& o : owners) list += (list.empty() ? "" : ", ") + o;
    return "'" + key + "' is a parameter of " + toString(m.category) + " plugin" + (owners.size() > 1 ? "s " : " ") +
           list + ", not of '" + m.name + "' (name chooses the plugin)";
  }

  static PluginSelection& selection(RunConfig& cfg, const std::string& section) {
    if (section == "solver") return cfg.solver;
    if (section == "inference") return cfg.inference;
    return cfg.partitioner;
  }

  const PluginManifest* findManifest(const std::string& section, const PluginSelection& sel, const SourceLocation& loc) {
    Category category = *categoryOfSection(section);
    std::vector<std::string> names;
    for (const auto& m : manifests()) {
      if (m.category == category && m.name == sel.name) return &m;
      if (m.category == category) names.push_back(m.name);
    }
    std::string msg = "no " + section + " plugin named '" + sel.name + "'";
    for (const auto& m : manifests())
      if (m.name == sel.name) {
        const std::string other = toString(m.category);
        const bool vowel = !other.empty() && std::string("aeiou").find(other[0]) != std::string::npos;
        msg += " ('" + sel.name + "' is " + (vowel ? "an " : "a ") + other + " plugin)";
      }
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    msg += (names.empty() ? " (no " + section + " plugins found" : " (available: " + known) + "; " +
           searchedFoldersText(pluginSearchPath());
    // a library of that name that was skipped (no manifest, ...): say which and why, as findPlugin does
    for (const auto& problem : scanPluginFolders(pluginSearchPath()).problems)
      if (problem.file.stem() == "libsemap-" + sel.name) msg += "; " + problem.message;
    SourceLocation where = loc;
    if (where.file.empty()) where.file = "[" + section + "]";
    sink.error(where, msg, didYouMeanPluginName(sel.name, names));
    return nullptr;
  }
};

}  // namespace

RunConfig parseRunConfig(const std::string& text, const std::string& sourceName, const std::vector<std::string>& overrides,
                         const PluginChoices& choices) {
  Builder b;
  if (!b.readToml(text, sourceName)) b.sink.throwIfErrors();  // a syntax error: nothing else is meaningful
  for (const auto& o : overrides) b.readOverride(o);
  b.choose(choices);
  return b.build(sourceName);
}

RunConfig loadRunConfig(const std::string& path, const std::vector<std::string>& overrides,
                        const PluginChoices& choices) {
  auto buffer = SourceBuffer::fromFile(path);
  return parseRunConfig(buffer->text(), path, overrides, choices);
}

RunConfig RunConfig::fromOverrides(const std::vector<std::string>& overrides, const PluginChoices& choices) {
  Builder b;
  for (const auto& o : overrides) b.readOverride(o);
  b.choose(choices);
  return b.build("");
}

RunConfig runConfigFor(const std::string& path, const std::vector<std::string>& overrides,
                       const PluginChoices& choices) {
  return path.empty() ? RunConfig::fromOverrides(overrides, choices) : loadRunConfig(path, overrides, choices);
}

pomdp::Termination RunConfig::termination() const {
  pomdp::Termination t;
  t.timeLimitSeconds = solve.getReal("timeout");  // positive (checked when read); inf = no limit
  t.precision = solve.getReal("precision");
  int64_t it = solve.getInt("max_iterations");
  t.maxIterations = it > 0 ? it : std::numeric_limits<int64_t>::max();
  return t;
}

double RunConfig::memoryLimitBytes() const { return solve.getReal("memory") * 1024.0 * 1024.0; }

std::shared_ptr<Solver> RunConfig::makeSolver() const {
  auto s = loadSolver(solver.name);
  s->configure(solver.values);
  return s;
}

std::shared_ptr<InferenceBackend> RunConfig::makeInferenceBackend() const {
  auto b = loadInferenceBackend(inference.name);
  b->configure(inference.values);
  return b;
}

std::shared_ptr<Partitioner> RunConfig::makePartitioner() const {
  auto p = loadPartitioner(partitioner.name);
  p->configure(partitioner.values);
  return p;
}

std::string RunConfig::toToml() const {
  std::ostringstream out;
  auto quoted = [](const std::string& s) { return toString(ParamValue(s)); };
  out << "[solver]\nname = " << quoted(solver.name) << "\n";
  for (const auto& [k, v] : solve.values()) out << k << " = " << toString(v) << "\n";
  for (const auto& [k, v] : solver.values.values()) out << k << " = " << toString(v) << "\n";
  out << "\n[inference]\nname = " << quoted(inference.name) << "\n";
  for (const auto& [k, v] : inference.values.values()) out << k << " = " << toString(v) << "\n";
  // A partitioner is written only when the configuration named one: unnamed,
  // the world's own partitions apply, and writing the default "rooms" would
  // make the printed configuration replace them when it is read back.
  if (partitionerNamed()) {
    out << "\n[partitioner]\nname = " << quoted(partitioner.name) << "\n";
    for (const auto& [k, v] : partitioner.values.values()) out << k << " = " << toString(v) << "\n";
  } else {
    out << "\n# [partitioner] not named: the world's own partitions (its 'partition' or 'partitions by')\n";
  }
  out << "\n[run]\n";
  for (const auto& [k, v] : run.values()) out << k << " = " << toString(v) << "\n";
  return out.str();
}

}  // namespace semap
