#pragma once
/// @file Loading a world file: parse (ANTLR4) → AST → semantic checks → the
/// checked world::WorldModel. The parse tree and the AST never leave the DSL
/// module; this header is all of its public API.
///
/// Typical use (compiler, coordinator, CLI):
///   semap::DiagnosticSink sink;
///   semap::world::WorldModel world = semap::dsl::loadWorld("examples/apartment/static.world", sink);
///   if (sink.hasErrors()) { sink.render(std::cerr); return 1; }
///
/// Contract:
///  - Every problem of the input is reported to `sink` at once: syntax errors
///    of every file read (the main file and its imports), then the semantic
///    checks, each as `file:line:col: error: message` with a hint where one
///    helps. The sink also receives every source read, so render() quotes lines.
///  - loadWorld never throws for bad input (a missing file, a cyclic import
///    and a syntax error are diagnostics too); when the sink has errors the
///    returned model is partial and must not be used.
///  - A model returned without errors satisfies: every name unique within its
///    kind; every placement in a room; every room reachable from the robot's
///    start room; every object has a non-empty sorted `placements` and a prior
///    that is empty or sums to 1 over it; explicit partitions, if any, hold
///    every placement exactly once; probabilities in [0, 1]; scenario moves
///    sorted by step and within the run; `scenario` is the selected scenario.
///  - Import paths are relative to the importing file; a file imported twice
///    (a diamond) is read once; a cycle is an error naming the chain.

#include <optional>
#include <string>
#include <vector>

#include "semap/core/diagnostics.hpp"
#include "semap/world/world_model.hpp"

namespace semap::dsl {

/// Choices a caller makes when loading a world file.
struct LoadOptions {
  /// Select the scenario of this name; empty selects the first one declared.
  /// An unknown name is an error (with "did you mean").
  std::string scenario;
  /// Override the selected scenario's sensor error factor E (the robustness sweep).
  std::optional<double> sensorErrorFactor;
  /// Folders searched for an import after the importing file's own folder.
  std::vector<std::string> importPath;
  /// The run configuration names a partitioner, which replaces the world's
  /// own partitions: these are not checked (a room too big to solve whole is
  /// why one names `cluster`); the compiler checks the plugin's instead.
  bool partitionsReplaced = false;
};

/// Reads, parses and checks the world file `path` and its imports. Errors go to
/// `sink` (never thrown); see the contract above.
world::WorldModel loadWorld(const std::string& path, DiagnosticSink& sink, const LoadOptions& options = {});

/// The same for text held in memory; `name` is the file name used in
/// diagnostics and imports resolve relative to its folder.
world::WorldModel loadWorldFromString(const std::string& text, const std::string& name, DiagnosticSink& sink,
                                      const LoadOptions& options = {});

/// loadWorld that throws InputError carrying every rendered diagnostic
/// (warnings included) when there is any error; without errors, warnings are dropped.
world::WorldModel loadWorldOrThrow(const std::string& path, const LoadOptions& options = {});

}  // namespace semap::dsl
