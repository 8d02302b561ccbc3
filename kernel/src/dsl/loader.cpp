// Loading a world: read the main file, follow its imports (relative to the
// importing file, then LoadOptions::importPath), parse each file once, detect
// import cycles, then check everything together.

#include "semap/dsl/loader.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>

#include "ast.hpp"
#include "check.hpp"

namespace semap::dsl {
namespace {

namespace fs = std::filesystem;

class Loader {
 public:
  Loader(DiagnosticSink& sink, const LoadOptions& options) : sink_(sink), options_(options) {}

  /// Parses `source` and (first) everything it imports; appends to order_.
  const ast::File* load(std::shared_ptr<const SourceBuffer> source, const std::string& key) {
    sink_.addSource(source);
    stack_.push_back(key);
    auto parsed = std::make_unique<ast::ParseResult>(ast::parse(*source, sink_));
    if (parsed->file.syntaxErrors) syntaxErrors_ = true;
    brokenNames_.insert(brokenNames_.end(), parsed->brokenNames.begin(), parsed->brokenNames.end());
    const ast::File* file = &parsed->file;
    files_.push_back(std::move(parsed));
    done_[key] = file;
    fs::path dir = fs::path(source->name()).parent_path();
    for (const auto& imp : file->imports) importFile(imp, dir);
    stack_.pop_back();
    order_.push_back(file);
    return file;
  }

  void importFile(const ast::Import& imp, const fs::path& dir) {
    std::vector<fs::path> candidates{dir / imp.path};
    if (fs::path(imp.path).is_absolute()) candidates = {fs::path(imp.path)};
    else
      for (const auto& extra : options_.importPath) candidates.push_back(fs::path(extra) / imp.path);
    fs::path found;
    for (const auto& c : candidates) {
      std::error_code ec;
      if (fs::is_regular_file(c, ec)) {
        found = c;
        break;
      }
    }
    if (imp.path.empty()) {
      sink_.error(imp.loc, "an import needs a file name", "e.g. import \"house.world\"");
      syntaxErrors_ = true;
      return;
    }
    if (found.empty()) {
      for (const auto& c : candidates) {
        std::error_code ec;
        if (fs::is_directory(c, ec)) {
          sink_.error(imp.loc, "imported \"" + imp.path + "\" is a folder, not a world file",
                      "import a .world file inside it, e.g. import \"" +
                          (fs::path(imp.path) / "house.world").generic_string() + "\"");
          syntaxErrors_ = true;
          return;
        }
      }
      // a name the system refuses to follow (a loop of symbolic links, a name
      // too long, no permission): its own reason, as consult/1 says it
      for (const auto& c : candidates) {
        struct stat st {};
        if (::stat(c.c_str(), &st) != 0 && errno != ENOENT && errno != ENOTDIR) {
          sink_.error(imp.loc, "cannot read imported file \"" + imp.path + "\": " + std::strerror(errno),
                      "looked for " + c.lexically_normal().string());
          syntaxErrors_ = true;
          return;
        }
      }
      std::string hint = "looked for " + candidates.front().lexically_normal().string();
      // a near miss in the same folder
      std::error_code ec;
      std::vector<std::string> siblings;
      fs::path wanted = candidates.front();
      // "impmiss.world" run from its own folder: the folder is the current one
      const fs::path folder = wanted.parent_path().empty() ? fs::path(".") : wanted.parent_path();
      if (fs::is_directory(folder, ec))
        for (const auto& e : fs::directory_iterator(folder, ec))
          if (e.path().extension() == ".world") siblings.push_back(e.path().filename().string());
      std::string guess = closestMatch(wanted.filename().string(), siblings);
      if (!guess.empty() && guess != wanted.filename().string())
        hint = "did you mean '" + (fs::path(imp.path).parent_path() / guess).string() + "'?";
      sink_.error(imp.loc, "cannot find imported file \"" + imp.path + "\"", hint);
      syntaxErrors_ = true;  // the world is incomplete: skip the whole-house checks
      return;
    }
    std::error_code ec;
    fs::path canonical = fs::weakly_canonical(found, ec);
    std::string key = ec ? found.lexically_normal().string() : canonical.string();
    for (size_t i = 0; i < stack_.size(); ++i)
      if (stack_[i] == key) {
        std::string chain;
        for (size_t j = i; j < stack_.size(); ++j) chain += fs::path(stack_[j]).filename().string() + " -> ";
        chain += fs::path(key).filename().string();
        sink_.error(imp.loc, "cyclic import of \"" + imp.path + "\"", "the chain is " + chain);
        syntaxErrors_ = true;
        return;
      }
    if (done_.count(key)) return;  // a diamond: read once
    std::shared_ptr<const SourceBuffer> source;
    try {
      // keep the path as written relative to the importer, so diagnostics read naturally
      source = SourceBuffer::fromFile(found.lexically_normal().string());
    } catch (const Error& e) {
      sink_.error(imp.loc, "cannot read imported file \"" + imp.path + "\"", e.what());
      syntaxErrors_ = true;
      return;
    }
    load(source, key);
  }

  world::WorldModel finish(const ast::File* main) {
    CheckInput in;
    in.files = order_;
    in.main = main;
    in.brokenNames = brokenNames_;
    in.syntaxErrors = syntaxErrors_;
    world::WorldModel w = check(in, sink_, options_);
    w.files.clear();
    w.files.push_back(main->path);
    for (const auto* f : order_)
      if (f != main) w.files.push_back(f->path);
    return w;
  }

 private:
  DiagnosticSink& sink_;
  const LoadOptions& options_;
  std::vector<std::unique_ptr<ast::ParseResult>> files_;
  std::vector<const ast::File*> order_;
  std::map<std::string, const ast::File*> done_;
  std::vector<std::string> stack_;
  std::vector<std::string> brokenNames_;
  bool syntaxErrors_ = false;
};

std::string keyOf(const std::string& path) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::path(path), ec);
  return ec ? fs::path(path).lexically_normal().string() : c.string();
}

}  // namespace

world::WorldModel loadWorldFromString(const std::string& text, const std::string& name, DiagnosticSink& sink,
                                      const LoadOptions& options) {
  Loader loader(sink, options);
  const ast::File* main = loader.load(std::make_shared<SourceBuffer>(name, text), keyOf(name));
  return loader.finish(main);
}

world::WorldModel loadWorld(const std::string& path, DiagnosticSink& sink, const LoadOptions& options) {
  std::shared_ptr<const SourceBuffer> source;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    sink.error({path, 0, 0, 1}, "no such file");
    return {};
  }
  if (fs::is_directory(path, ec)) {
    sink.error({path, 0, 0, 1}, "is a folder, not a world file");
    return {};
  }
  try {
    source = SourceBuffer::fromFile(path);
  } catch (const Error& e) {
    sink.error({path, 0, 0, 1}, "cannot read the file", e.what());
    return {};
  }
  Loader loader(sink, options);
  const ast::File* main = loader.load(source, keyOf(path));
  return loader.finish(main);
}

world::WorldModel loadWorldOrThrow(const std::string& path, const LoadOptions& options) {
  DiagnosticSink sink;
  world::WorldModel w = loadWorld(path, sink, options);
  if (sink.hasErrors()) throw InputError(sink.renderToString());
  return w;
}

}  // namespace semap::dsl
