// Finding, checking and loading plugins. See docs/abi-policy.md for the
// checks and docs/plugin-guide.md for the plugin side.
#include "semap/plugin/loader.hpp"

#include <boost/core/demangle.hpp>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>

#include <nlohmann/json.hpp>

#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"
#include "semap/core/files.hpp"
#include "semap/core/log.hpp"
#include "semap/core/version.hpp"
#include "semap/plugin/config.hpp"
#include "semap/plugin/descriptor.hpp"

#ifndef SEMAP_INSTALL_PLUGIN_DIR
#define SEMAP_INSTALL_PLUGIN_DIR "/usr/local/lib/semap/plugins"
#endif

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace semap {

// ---- search path -------------------------------------------------------------

namespace {

void addUnique(std::vector<fs::path>& out, const fs::path& p) {
  if (p.empty()) return;
  std::error_code ec;
  fs::path norm = fs::weakly_canonical(p, ec);
  if (ec) norm = p.lexically_normal();
  if (std::find(out.begin(), out.end(), norm) == out.end()) out.push_back(norm);
}

/// The folders $SEMAP_PLUGIN_PATH names (':'-separated, empty entries skipped), in order.
std::vector<fs::path> pluginPathEntries() {
  std::vector<fs::path> out;
  const char* env = std::getenv("SEMAP_PLUGIN_PATH");
  if (!env) return out;
  const std::string s(env);
  for (size_t start = 0; start <= s.size();) {
    size_t end = s.find(':', start);
    if (end == std::string::npos) end = s.size();
    if (end > start) out.emplace_back(s.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

}  // namespace

std::vector<std::string> pluginPathProblems() {
  std::vector<std::string> out;
  for (const fs::path& entry : pluginPathEntries()) {
    std::error_code ec;
    const auto status = fs::status(entry, ec);
    if (!fs::exists(status))
      out.push_back("SEMAP_PLUGIN_PATH names " + entry.string() + ", which does not exist");
    else if (!fs::is_directory(status))
      out.push_back("SEMAP_PLUGIN_PATH names " + entry.string() +
                    ", which is not a folder (name the folder that holds the libsemap-*.so files)");
  }
  return out;
}

std::string searchedFoldersText(const std::vector<fs::path>& searchPath) {
  std::string dirs;
  for (const auto& d : searchPath) dirs += (dirs.empty() ? "" : ":") + d.string();
  std::string text =
      "searched " + (dirs.empty() ? std::string("nothing") : dirs) + ", set SEMAP_PLUGIN_PATH to add folders)";
  for (const auto& p : pluginPathProblems()) text += "; " + p;
  return text;
}

std::vector<fs::path> pluginSearchPath() {
  std::vector<fs::path> out;
  for (const fs::path& entry : pluginPathEntries()) addUnique(out, entry);
  // The running program: <build>/bin/semap -> <build>/lib/semap/plugins, and
  // the same for <prefix>/bin/semap.
  try {
    fs::path exe = boost::dll::program_location();
    addUnique(out, exe.parent_path().parent_path() / "lib" / "semap" / "plugins");
  } catch (const std::exception&) {
  }
  // libsemap itself: <dir>/libsemap.so -> <dir>/semap/plugins (covers programs
  // outside the tree that link an installed kernel).
  try {
    fs::path self = boost::dll::this_line_location();
    addUnique(out, self.parent_path() / "semap" / "plugins");
  } catch (const std::exception&) {
  }
  addUnique(out, fs::path(SEMAP_INSTALL_PLUGIN_DIR));
  return out;
}

// ---- manifests ---------------------------------------------------------------

namespace {

json paramValueToJson(const ParamValue& v) {
  switch (v.index()) {
    case 0: return std::get<bool>(v);
    case 1: return std::get<int64_t>(v);
    case 2: {
      double d = std::get<double>(v);
      if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
      return d;
    }
    default: return std::get<std::string>(v);
  }
}

ParamValue paramValueFromJson(const json& j, ParamType type) {
  switch (type) {
    case ParamType::Bool: return j.get<bool>();
    case ParamType::Int: return j.get<int64_t>();
    case ParamType::Real:
      if (j.is_string()) {
        std::string s = j.get<std::string>();
        if (s == "inf") return std::numeric_limits<double>::infinity();
        if (s == "-inf") return -std::numeric_limits<double>::infinity();
        throw Error("a real parameter default is the string '" + s + "'");
      }
      return j.get<double>();
    case ParamType::String:
    case ParamType::Choice: return j.get<std::string>();
  }
  return j.get<double>();
}

ParamType parseParamType(const std::string& s) {
  for (ParamType t : {ParamType::Bool, ParamType::Int, ParamType::Real, ParamType::String, ParamType::Choice})
    if (toString(t) == s) return t;
  throw Error("unknown parameter type '" + s + "'");
}

json boundToJson(const std::optional<double>& b) {
  if (!b) return nullptr;
  if (std::isinf(*b)) return *b > 0 ? "inf" : "-inf";
  return *b;
}

std::optional<double> boundFromJson(const json& j) {
  if (j.is_null()) return std::nullopt;
  if (j.is_string()) return j.get<std::string>() == "-inf" ? -std::numeric_limits<double>::infinity()
                                                            : std::numeric_limits<double>::infinity();
  return j.get<double>();
}

json toJson(const PluginManifest& m) {
  json j;
  j["name"] = m.name;
  j["category"] = toString(m.category);
  j["version"] = m.version;
  j["summary"] = m.summary;
  j["abi"] = m.abi;
  j["kernel_version"] = m.kernelVersion;
  j["compiler"] = m.compiler;
  j["cxx_abi"] = m.cxxAbi;
  j["library"] = m.library.filename().string();
  const Capabilities& c = m.capabilities;
  j["capabilities"] = {{"anytime", c.anytime},       {"upper_bound", c.upperBound},
                       {"information_rewards", c.informationRewards},
                       {"exact", c.exact},           {"evidence", c.evidence},
                       {"incremental", c.incremental}, {"deterministic", c.deterministic},
                       {"parallel", c.parallel}};
  json params = json::array();
  for (const auto& p : m.parameters) {
    json pj;
    pj["name"] = p.name;
    pj["type"] = toString(p.type);
    pj["default"] = paramValueToJson(p.defaultValue);
    pj["min"] = boundToJson(p.min);
    pj["max"] = boundToJson(p.max);
    pj["choices"] = p.choices;
    pj["help"] = p.help;
    params.push_back(pj);
  }
  j["parameters"] = params;
  return j;
}

}  // namespace

std::string manifestToJson(const PluginManifest& manifest, int indent) { return toJson(manifest).dump(indent); }

void writeManifest(const PluginManifest& manifest, const fs::path& jsonPath) {
  writeFileAtomically(jsonPath.string(), [&](std::ostream& out) { out << manifestToJson(manifest) << "\n"; });
}

PluginManifest readManifest(const fs::path& jsonPath) {
  std::ifstream in(jsonPath);
  if (!in) throw InputError(jsonPath.string() + ": cannot open the plugin manifest");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    // e.byte is the offset of the error; report line:col from it
    std::ifstream again(jsonPath, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>());
    int line = 1, col = 1;
    for (size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    throw InputError(jsonPath.string() + ":" + std::to_string(line) + ":" + std::to_string(col) +
                     ": error: malformed plugin manifest: " + e.what());
  } catch (const json::exception& e) {  // e.g. out_of_range: a number like 1e999
    throw InputError(jsonPath.string() + ": error: malformed plugin manifest: " + e.what());
  }
  try {
    PluginManifest m;
    m.name = j.at("name").get<std::string>();
    m.category = parseCategory(j.at("category").get<std::string>());
    m.version = j.value("version", "");
    m.summary = j.value("summary", "");
    m.abi = j.at("abi").get<unsigned>();
    m.kernelVersion = j.value("kernel_version", "");
    m.compiler = j.value("compiler", "");
    m.cxxAbi = j.value("cxx_abi", "");
    m.library = jsonPath.parent_path() / j.at("library").get<std::string>();
    if (j.contains("capabilities")) {
      const json& c = j["capabilities"];
      Capabilities& k = m.capabilities;
      k.anytime = c.value("anytime", false);
      k.upperBound = c.value("upper_bound", false);
      k.informationRewards = c.value("information_rewards", false);
      k.exact = c.value("exact", false);
      k.evidence = c.value("evidence", false);
      k.incremental = c.value("incremental", false);
      k.deterministic = c.value("deterministic", true);
      k.parallel = c.value("parallel", false);
    }
    for (const json& pj : j.value("parameters", json::array())) {
      ParamSpec p;
      p.name = pj.at("name").get<std::string>();
      p.type = parseParamType(pj.at("type").get<std::string>());
      p.defaultValue = paramValueFromJson(pj.at("default"), p.type);
      p.min = boundFromJson(pj.value("min", json()));
      p.max = boundFromJson(pj.value("max", json()));
      p.choices = pj.value("choices", std::vector<std::string>{});
      p.help = pj.value("help", "");
      m.parameters.push_back(std::move(p));
    }
    return m;
  } catch (const json::exception& e) {
    throw InputError(jsonPath.string() + ": error: malformed plugin manifest: " + e.what());
  } catch (const Error& e) {
    throw InputError(jsonPath.string() + ": error: malformed plugin manifest: " + e.what());
  }
}

PluginScan scanPluginFolders(const std::vector<fs::path>& searchPath) {
  PluginScan scan;
  std::set<std::pair<int, std::string>> seen;  // (category, name) of the entries so far
  for (const auto& dir : searchPath) {
    std::set<std::pair<int, std::string>> here;  // ... in this folder
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> libraries, manifests;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() == ".so") libraries.push_back(it->path());
      if (it->path().extension() == ".json") manifests.push_back(it->path());
    }
    std::sort(libraries.begin(), libraries.end());
    std::sort(manifests.begin(), manifests.end());
    for (const auto& manifest : manifests) {  // a plugin whose library was removed or never built
      fs::path lib = manifest;
      lib.replace_extension(".so");
      if (!fs::exists(lib, ec))
        scan.problems.push_back({manifest, manifest.string() + ": a plugin manifest without its library " +
                                               lib.filename().string() + "; skipped"});
    }
    for (const auto& lib : libraries) {
      fs::path manifestPath = lib;
      manifestPath.replace_extension(".json");
      if (!fs::exists(manifestPath, ec)) {
        scan.problems.push_back({lib, lib.string() + ": no manifest " + manifestPath.filename().string() +
                                          " beside it; skipped (semap plugins --check says whether it loads; "
                                          "semap-manifest writes the manifest)"});
        continue;
      }
      try {
        PluginManifest m = readManifest(manifestPath);
        auto key = std::make_pair(static_cast<int>(m.category), m.name);
        if (!here.insert(key).second) {  // which one wins would depend on file names
          scan.problems.push_back({lib, lib.string() + ": a second " + toString(m.category) + " plugin named '" +
                                            m.name + "' in " + dir.string() + "; skipped"});
        } else if (!seen.insert(key).second) {
          scan.shadowed.push_back(std::move(m));
        } else {
          scan.plugins.push_back(std::move(m));
        }
      } catch (const Error& e) {
        scan.problems.push_back({manifestPath, std::string(e.what()) + "; skipped"});
      }
    }
  }
  std::stable_sort(scan.plugins.begin(), scan.plugins.end(), [](const PluginManifest& a, const PluginManifest& b) {
    if (a.category != b.category) return a.category < b.category;
    return a.name < b.name;
  });
  return scan;
}

namespace {

/// Warns about each problem of the plugin folders once per process: a command
/// scans them more than once (to check the run configuration, then to find
/// each plugin it loads), and the same sentence twice reads as two problems.
void warnAbout(const std::vector<PluginProblem>& problems) {
  static std::mutex mutex;
  static std::set<std::string> warned;
  std::lock_guard<std::mutex> lock(mutex);
  for (const auto& p : problems)
    if (warned.insert(p.message).second) log::warn("{}", p.message);
}

}  // namespace

std::vector<PluginManifest> discoverPlugins(const std::vector<fs::path>& searchPath) {
  PluginScan scan = scanPluginFolders(searchPath);
  warnAbout(scan.problems);
  for (const auto& m : scan.shadowed)
    log::debug("{}: {} plugin '{}' is shadowed by one earlier on the search path", m.library.string(),
               toString(m.category), m.name);
  return std::move(scan.plugins);
}

// ---- loading -----------------------------------------------------------------

namespace {

/// Major and minor of "M.m.p"; nullopt when unreadable.
std::optional<std::pair<int, int>> majorMinor(const char* version) {
  if (!version) return std::nullopt;
  int major = 0, minor = 0;
  char dot = 0;
  std::istringstream in(version);
  if (!(in >> major >> dot >> minor) || dot != '.') return std::nullopt;
  return std::make_pair(major, minor);
}

/// Finds another ABI number's descriptor symbol, to say what the plugin was built for.
std::optional<unsigned> otherAbi(const boost::dll::shared_library& lib) {
  for (unsigned n = 0; n <= 256; ++n) {
    if (n == SEMAP_PLUGIN_ABI_VERSION) continue;
    if (lib.has(SEMAP_PLUGIN_SYMBOL_PREFIX + std::to_string(n))) return n;
  }
  return std::nullopt;
}

bool nullOrEmpty(const char* s) { return s == nullptr || *s == '\0'; }

/// dlopen's own sentence out of Boost.DLL's exception: "load() failed
/// (dlerror system message: X): Bad file descriptor" is X. The errno text
/// Boost appends is whatever errno held, unrelated to the library.
std::string dlopenReason(const std::exception& e) {
  const std::string what = e.what();
  const std::string marker = "dlerror system message: ";
  const size_t start = what.find(marker);
  const size_t end = what.rfind(')');
  if (start != std::string::npos && end != std::string::npos && end > start + marker.size())
    return what.substr(start + marker.size(), end - start - marker.size());
  if (const auto* system = dynamic_cast<const std::system_error*>(&e)) {
    const std::string tail = ": " + system->code().message();
    if (what.size() > tail.size() && what.compare(what.size() - tail.size(), tail.size(), tail) == 0)
      return what.substr(0, what.size() - tail.size());
  }
  return what;
}

struct Checked {
  std::shared_ptr<boost::dll::shared_library> library;
  const semap_plugin_descriptor* descriptor = nullptr;
  Category category = Category::Solver;
};

/// Loads the library and checks every descriptor field; nothing of the
/// plugin's code has run yet except its static initialisers.
Checked openAndCheck(const fs::path& file) {
  const std::string f = file.string();
  auto refuse = [&](const std::string& why) { return PluginError::withMessage(f, f + ": " + why); };
  std::error_code ec;
  if (!fs::exists(file, ec)) throw refuse("no such plugin file");
  if (!fs::is_regular_file(file, ec)) throw refuse("is not a regular file");

  Checked c;
  try {
    c.library = std::make_shared<boost::dll::shared_library>(file, boost::dll::load_mode::rtld_now |
                                                                     boost::dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    throw refuse("is not a loadable shared library (" + dlopenReason(e) + ")");
  }
  const auto& lib = *c.library;
  if (!lib.has(SEMAP_PLUGIN_SYMBOL_NAME)) {
    if (auto n = otherAbi(lib)) {
      if (*n < SEMAP_PLUGIN_ABI_VERSION)
        throw refuse("was built for plugin ABI " + std::to_string(*n) + ", this kernel has ABI " +
                     std::to_string(SEMAP_PLUGIN_ABI_VERSION) + "; rebuild the plugin against this semap SDK");
      throw refuse("was built for plugin ABI " + std::to_string(*n) + ", this kernel has ABI " +
                   std::to_string(SEMAP_PLUGIN_ABI_VERSION) + "; it needs a newer semap kernel");
    }
    throw refuse("has no semap plugin descriptor (no symbol '" SEMAP_PLUGIN_SYMBOL_NAME
                 "'); declare the plugin with SEMAP_EXPORT_PLUGIN");
  }
  const semap_plugin_descriptor* d = nullptr;
  try {
    d = &lib.get<const semap_plugin_descriptor>(SEMAP_PLUGIN_SYMBOL_NAME);
  } catch (const std::exception& e) {
    throw refuse(std::string("cannot read its descriptor (") + e.what() + ")");
  }
  if (d == nullptr) throw refuse("its descriptor symbol is null");
  c.descriptor = d;

  // Size and alignment first: until they match, no field past the first
  // three may be read.
  if (d->abi_version != SEMAP_PLUGIN_ABI_VERSION)
    throw refuse("its descriptor says plugin ABI " + std::to_string(d->abi_version) + " under the symbol of ABI " +
                 std::to_string(SEMAP_PLUGIN_ABI_VERSION) + ", this kernel has ABI " +
                 std::to_string(SEMAP_PLUGIN_ABI_VERSION));
  if (d->descriptor_size != sizeof(semap_plugin_descriptor) ||
      d->descriptor_align != alignof(semap_plugin_descriptor))
    throw refuse("its descriptor is " + std::to_string(d->descriptor_size) + " bytes with alignment " +
                 std::to_string(d->descriptor_align) + ", this kernel expects " +
                 std::to_string(sizeof(semap_plugin_descriptor)) + " bytes with alignment " +
                 std::to_string(alignof(semap_plugin_descriptor)) +
                 "; it was built against a different semap SDK");
  if (nullOrEmpty(d->name)) throw refuse("its descriptor has no name");
  const std::string name = d->name;
  if (nullOrEmpty(d->category))
    throw refuse("plugin '" + name + "' declares no category (one of solver, inference, partitioner)");
  try {
    c.category = parseCategory(d->category);
  } catch (const Error& e) {
    throw refuse("plugin '" + name + "' declares " + e.what());
  }
  if (nullOrEmpty(d->compiler) || std::strcmp(d->compiler, SEMAP_COMPILER_TAG) != 0)
    throw refuse("plugin '" + name + "' was built with compiler '" + (d->compiler ? d->compiler : "") +
                 "', this kernel with '" SEMAP_COMPILER_TAG "'");
  if (nullOrEmpty(d->cxx_abi) || std::strcmp(d->cxx_abi, SEMAP_CXX_ABI_TAG) != 0)
    throw refuse("plugin '" + name + "' was built for the C++ library ABI '" + (d->cxx_abi ? d->cxx_abi : "") +
                 "', this kernel for '" SEMAP_CXX_ABI_TAG "'");
  auto theirs = majorMinor(d->kernel_version);
  auto ours = majorMinor(SEMAP_VERSION_STRING);
  if (!theirs || !ours || *theirs != *ours)
    throw refuse("plugin '" + name + "' was built against semap " + (d->kernel_version ? d->kernel_version : "?") +
                 ", this kernel is semap " SEMAP_VERSION_STRING " (major.minor must match)");
  if (d->create == nullptr || d->destroy == nullptr)
    throw refuse("plugin '" + name + "' has no create/destroy functions in its descriptor");
  return c;
}

/// True when `p` implements the interface of `category`.
bool implements(const Plugin* p, Category category) {
  switch (category) {
    case Category::Solver: return dynamic_cast<const Solver*>(p) != nullptr;
    case Category::Inference: return dynamic_cast<const InferenceBackend*>(p) != nullptr;
    case Category::Partitioner: return dynamic_cast<const Partitioner*>(p) != nullptr;
  }
  return false;
}

std::string describeException(const std::exception& e) {
  return boost::core::demangle(typeid(e).name()) + ": " + e.what();
}

/// Why no run could ever set a parameter called `name` of a `category`
/// plugin, as the end of a sentence; nullopt when it is a usable name. The
/// section's own keys win over a plugin's (`name` chooses the plugin; in
/// [solver], timeout, precision, ... set the termination), so such a
/// parameter would keep its default forever; and the run configuration is
/// printed as TOML (`semap config`, run manifests) with the names unquoted.
std::optional<std::string> unusableParameterName(Category category, const std::string& name) {
  const std::string section = "[" + toString(category) + "]";
  if (name == "name") return "but 'name' is the " + section + " key that chooses the plugin; rename the parameter";
  if (category == Category::Solver) {
    std::string general;
    bool reserved = false;
    for (const auto& k : solveKeys()) {
      general += (general.empty() ? "" : ", ") + k.name;
      reserved = reserved || k.name == name;
    }
    if (reserved)
      return "a general solve key of " + section + " (" + general + ") that sets the termination every solver " +
             "gets (pomdp::Termination), so the parameter could never be set; read the termination instead, " +
             "or rename the parameter";
  }
  const bool bare = std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  if (!bare)
    return "which is not a TOML bare key (only letters, digits, '_' and '-'): the printed run configuration "
           "could not be read back; rename the parameter";
  return std::nullopt;
}

}  // namespace

namespace {

/// Creates the instance of a library whose descriptor passed openAndCheck.
std::shared_ptr<Plugin> createInstance(const fs::path& file, const Checked& c) {
  const semap_plugin_descriptor* d = c.descriptor;
  const std::string f = file.string();
  const std::string name = d->name;
  Plugin* raw = nullptr;
  try {
    raw = d->create();
  } catch (const std::exception& e) {
    throw PluginError::withMessage(name, f + ": plugin '" + name + "': its factory threw " + describeException(e));
  } catch (...) {
    throw PluginError::withMessage(name, f + ": plugin '" + name + "': its factory threw an unknown exception");
  }
  if (raw == nullptr)
    throw PluginError::withMessage(name, f + ": plugin '" + name + "': its factory returned no instance");
  // The deleter holds the library: it stays loaded until the instance is gone.
  auto destroy = d->destroy;
  std::shared_ptr<boost::dll::shared_library> library = c.library;
  std::shared_ptr<Plugin> instance(raw, [destroy, library](Plugin* p) mutable {
    destroy(p);
    library.reset();
  });
  if (!implements(raw, c.category))
    throw PluginError::withMessage(name, f + ": plugin '" + name + "' declares category '" + toString(c.category) +
                                             "' but its class does not implement that interface");
  return instance;
}

/// What a library declares, and the instance that declared it.
struct Described {
  PluginManifest manifest;
  std::shared_ptr<Plugin> instance;
};

/// Loads `file`, creates one instance and reads what it declares; refuses
/// (PluginError naming the file) what no manifest could fix: info()
/// disagreeing with the descriptor, malformed parameter declarations. What
/// semap-manifest, --check and the loader all run.
Described describeLoaded(const fs::path& file) {
  Checked c = openAndCheck(file);
  const semap_plugin_descriptor* d = c.descriptor;
  Described out;
  PluginManifest& m = out.manifest;
  m.library = file;
  m.name = d->name;
  m.category = c.category;
  m.version = d->version ? d->version : "";
  m.summary = d->summary ? d->summary : "";
  m.abi = d->abi_version;
  m.kernelVersion = d->kernel_version;
  m.compiler = d->compiler;
  m.cxxAbi = d->cxx_abi;
  out.instance = createInstance(file, c);
  const std::string f = file.string();
  const std::string calls = "info(), capabilities() or parameters() threw ";
  PluginInfo info;
  try {
    m.capabilities = out.instance->capabilities();
    m.parameters = out.instance->parameters();
    info = out.instance->info();
  } catch (const std::exception& e) {
    throw PluginError::withMessage(m.name, f + ": plugin '" + m.name + "': " + calls + describeException(e));
  } catch (...) {
    throw PluginError::withMessage(
        m.name, f + ": plugin '" + m.name + "': " + calls + "an exception that is not a std::exception");
  }
  // the version is the descriptor's too: a manifest lists it, and the two must agree
  if (info.name != m.name || info.category != m.category || info.version != m.version)
    throw PluginError::withMessage(m.name, f + ": plugin '" + m.name + "': info() says " + toString(info.category) +
                                               " '" + info.name + "' version " + info.version +
                                               ", its descriptor (SEMAP_EXPORT_PLUGIN) " + toString(m.category) + " '" +
                                               m.name + "' version " + m.version + "; make them agree");
  // Declared parameters must be well-formed: unique names, valid defaults.
  std::set<std::string> names;
  for (auto& p : m.parameters) {
    if (p.name.empty()) throw PluginError::withMessage(m.name, f + ": plugin '" + m.name + "' declares a parameter without a name");
    if (auto why = unusableParameterName(m.category, p.name))
      throw PluginError::withMessage(m.name,
                                     f + ": plugin '" + m.name + "' declares parameter '" + p.name + "', " + *why);
    if (!names.insert(p.name).second)
      throw PluginError::withMessage(m.name, f + ": plugin '" + m.name + "' declares parameter '" + p.name + "' twice");
    // `semap plugins` shows the help to users; the conformance suite asked for it, the build did not
    if (p.help.find_first_not_of(" \t\n") == std::string::npos)
      throw PluginError::withMessage(m.name, f + ": plugin '" + m.name + "': parameter '" + p.name +
                                                 "' has no help text (the last argument of ParamSpec::...: what it "
                                                 "does, for `semap plugins`)");
    if (p.type == ParamType::Choice && p.choices.empty())
      throw PluginError::withMessage(m.name, f + ": plugin '" + m.name + "': choice parameter '" + p.name + "' has no choices");
    ParamValue v = p.defaultValue;
    if (auto err = checkParam(p, v))
      throw PluginError::withMessage(m.name, f + ": plugin '" + m.name + "': the default of " + *err);
    p.defaultValue = v;  // as the manifest stores it (an Int default of a Real as Real)
  }
  return out;
}

}  // namespace

std::shared_ptr<Plugin> loadPluginFile(const fs::path& file) { return createInstance(file, openAndCheck(file)); }

PluginManifest describePluginFile(const fs::path& file) { return describeLoaded(file).manifest; }

namespace {

/// A manifest value in a sentence: numbers as short as they round-trip,
/// strings quoted, lists in parentheses.
std::string shown(const json& v) {
  if (v.is_null()) return "none";
  if (v.is_string()) return "'" + v.get<std::string>() + "'";
  if (v.is_number_float()) {
    std::array<char, 32> text{};
    const auto end = std::to_chars(text.data(), text.data() + text.size(), v.get<double>()).ptr;
    return std::string(text.data(), end);
  }
  if (v.is_array()) {
    std::string list;
    for (const auto& e : v) list += (list.empty() ? "" : ", ") + shown(e);
    return "(" + list + ")";
  }
  return v.dump();
}

/// The first field in which `listed` (a manifest) and `actual` (what the
/// library declares) differ, as a phrase naming that field; nullopt when
/// they agree. Kernel versions that differ only in the patch number agree,
/// as the loader accepts such a library (docs/abi-policy.md); `note` then
/// says so.
std::optional<std::string> manifestDifference(const PluginManifest& listed, const PluginManifest& actual,
                                              std::string* note = nullptr) {
  auto differs = [](const std::string& field, const std::string& a, const std::string& b) {
    return std::optional<std::string>(field + " " + a + " in the manifest, " + b + " in the library");
  };
  if (listed.category != actual.category || listed.name != actual.name)
    return differs("plugin", toString(listed.category) + " '" + listed.name + "'",
                   toString(actual.category) + " '" + actual.name + "'");
  if (listed.version != actual.version) return differs("version", listed.version, actual.version);
  if (listed.abi != actual.abi) return differs("ABI", std::to_string(listed.abi), std::to_string(actual.abi));
  if (listed.kernelVersion != actual.kernelVersion) {
    auto a = majorMinor(listed.kernelVersion.c_str()), b = majorMinor(actual.kernelVersion.c_str());
    if (!a || !b || *a != *b) return differs("kernel version", listed.kernelVersion, actual.kernelVersion);
    if (note)
      *note = "the manifest says kernel version " + listed.kernelVersion + ", the library " + actual.kernelVersion +
              ": only the patch number differs, which the loader allows (semap-manifest on " + actual.library.string() +
              " updates the manifest)";
  }
  if (listed.compiler != actual.compiler) return differs("compiler", listed.compiler, actual.compiler);
  if (listed.cxxAbi != actual.cxxAbi) return differs("C++ ABI", listed.cxxAbi, actual.cxxAbi);
  // capabilities and parameters: compared as the manifest writes them, field by field
  const json a = toJson(listed), b = toJson(actual);
  for (const auto& [capability, value] : a["capabilities"].items())
    if (!b["capabilities"].contains(capability) || b["capabilities"][capability] != value)
      return differs("capability " + capability, shown(value), shown(b["capabilities"].value(capability, json())));
  if (a["parameters"] != b["parameters"]) {
    std::string la, lb;
    for (const auto& p : a["parameters"]) la += (la.empty() ? "" : ", ") + p["name"].get<std::string>();
    for (const auto& p : b["parameters"]) lb += (lb.empty() ? "" : ", ") + p["name"].get<std::string>();
    if (la != lb) return differs("parameters", "(" + la + ")", "(" + lb + ")");
    for (size_t i = 0; i < a["parameters"].size(); ++i) {
      const json& pa = a["parameters"][i];
      const json& pb = b["parameters"][i];
      for (const auto& [field, value] : pa.items())
        if (!pb.contains(field) || pb[field] != value)
          return differs("parameter '" + pa["name"].get<std::string>() + "': " + field, shown(value),
                         shown(pb.value(field, json())));
    }
  }
  return std::nullopt;
}

PluginError staleManifest(const PluginManifest& m, const std::string& difference) {
  fs::path json = m.library;
  json.replace_extension(".json");
  return PluginError::withMessage(m.name, json.string() + ": the manifest of " + toString(m.category) + " plugin '" +
                                              m.name + "' is stale (" + difference + "); rebuild the plugin or run " +
                                              "semap-manifest on " + m.library.string());
}

}  // namespace

std::string verifyPlugin(const PluginManifest& manifest) {
  PluginManifest actual = describePluginFile(manifest.library);
  std::string note;
  if (auto difference = manifestDifference(manifest, actual, &note)) throw staleManifest(manifest, *difference);
  return note;
}

std::string didYouMeanPluginName(const std::string& name, const std::vector<std::string>& candidates) {
  auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  const std::string wanted = lower(name);
  std::vector<std::string> prefixed;
  for (const auto& c : candidates) {
    if (c == name) continue;
    if (lower(c) == wanted) return "did you mean '" + c + "'? (names are case-sensitive)";
    if (wanted.size() >= 3 && lower(c).compare(0, wanted.size(), wanted) == 0) prefixed.push_back(c);
  }
  const std::string typo = didYouMean(name, candidates);
  if (!typo.empty()) return typo;
  return prefixed.size() == 1 ? "did you mean '" + prefixed[0] + "'?" : std::string();
}

PluginManifest findPlugin(Category category, const std::string& name, const std::vector<fs::path>& searchPath) {
  PluginScan scan = scanPluginFolders(searchPath);
  warnAbout(scan.problems);
  const std::vector<PluginManifest>& all = scan.plugins;
  std::vector<std::string> sameCategory;
  for (const auto& m : all) {
    if (m.category == category && m.name == name) return m;
    if (m.category == category) sameCategory.push_back(m.name);
  }
  for (const auto& m : all)
    if (m.name == name)
      throw PluginError::withMessage(
          name, "'" + name + "' is a " + toString(m.category) + " plugin, not a " + toString(category) + " plugin");
  std::string msg = "no " + toString(category) + " plugin named '" + name + "'";
  std::string hint = didYouMeanPluginName(name, sameCategory);
  if (!hint.empty()) msg += "; " + hint;
  if (sameCategory.empty()) {
    msg += " (no " + toString(category) + " plugins found";
  } else {
    msg += " (available:";
    for (const auto& n : sameCategory) msg += " " + n;
  }
  msg += "; " + searchedFoldersText(searchPath);
  // a library of that name that was skipped: say which and why
  for (const auto& p : scan.problems)
    if (p.file.stem() == "libsemap-" + name) msg += "; " + p.message;
  throw PluginError::withMessage(name, msg);
}

std::shared_ptr<Plugin> loadPlugin(Category category, const std::string& name) {
  PluginManifest m = findPlugin(category, name);
  // The run configuration was checked against the manifest: it must still
  // describe this library (what --check's verifyPlugin compares too).
  Described actual = describeLoaded(m.library);
  if (auto difference = manifestDifference(m, actual.manifest)) throw staleManifest(m, *difference);
  std::shared_ptr<Plugin> p = std::move(actual.instance);
  switch (category) {
    case Category::Solver: return guard(std::dynamic_pointer_cast<Solver>(p));
    case Category::Inference: return guard(std::dynamic_pointer_cast<InferenceBackend>(p));
    case Category::Partitioner: return guard(std::dynamic_pointer_cast<Partitioner>(p));
  }
  return p;
}

std::shared_ptr<Solver> loadSolver(const std::string& name) {
  return std::static_pointer_cast<Solver>(loadPlugin(Category::Solver, name));
}
std::shared_ptr<InferenceBackend> loadInferenceBackend(const std::string& name) {
  return std::static_pointer_cast<InferenceBackend>(loadPlugin(Category::Inference, name));
}
std::shared_ptr<Partitioner> loadPartitioner(const std::string& name) {
  return std::static_pointer_cast<Partitioner>(loadPlugin(Category::Partitioner, name));
}

}  // namespace semap
