#pragma once
/// @file The operator table of the ProbLog language (Prolog's standard table
/// plus `::`, `<-`, `=>`), shared by the reader and the printer.

#include <string>

namespace semap::logic {

/// Operator types as in op/3.
enum class OpType { XFX, XFY, YFX, FY, FX, XF, YF };

/// One operator definition.
struct OpDef {
  int priority = 0;
  OpType type = OpType::XFX;
};

/// The infix definition of `name`, or nullptr.
const OpDef* infixOp(const std::string& name);
/// The prefix definition of `name`, or nullptr.
const OpDef* prefixOp(const std::string& name);

}  // namespace semap::logic
