#pragma once
// Semantic checks: parsed files (in load order, imports first) -> the checked
// WorldModel. Private to the DSL module.

#include <string>
#include <vector>

#include "ast.hpp"
#include "semap/dsl/loader.hpp"
#include "semap/world/world_model.hpp"

namespace semap::dsl {

struct CheckInput {
  std::vector<const ast::File*> files;  ///< load order: a file after everything it imports
  const ast::File* main = nullptr;
  std::vector<std::string> brokenNames; ///< names declared by statements that had syntax errors
  bool syntaxErrors = false;
};

world::WorldModel check(const CheckInput& input, DiagnosticSink& sink, const LoadOptions& options);

}  // namespace semap::dsl
