#pragma once
/// @file POMDPX (APPL's XML format) for factored models: a writer and a
/// reader of what it writes and of APPL's own examples (docs/pomdp-formats.md).
///
/// A FactoredModel is written with one StateVar per state factor
/// (vnamePrev "<name>_0", vnameCurr "<name>_1"), one ObsVar per observation
/// factor, the domain actions as the ActionVar "action", and each
/// information-reward factor as one more ActionVar whose values are its
/// choices plus "null", with a reward Func over (that ActionVar, its state
/// factor). Tools that flatten factored actions (SARSOP) thus see the joint
/// POMDP-IR; semap reads the IR factors back as such.
///
/// The reader supports: StateVar/ObsVar/ActionVar with ValueEnum or
/// NumValues (names s0.., o0.., a0..), CondProb and Func tables with
/// Instance entries of values, '*' and '-', ProbTable numbers, "identity"
/// and "uniform", later entries overwriting earlier ones; transitions whose
/// parents are the action and current-step state variables; observations
/// whose parents are the action and next-step state variables; an initial
/// belief as one parentless table per state variable. Intra-slice arcs, a
/// joint initial belief and several domain ActionVars are refused with a
/// clear message.

#include <iosfwd>
#include <string>

#include "semap/pomdp/factored.hpp"

namespace semap::pomdp {

/// Writes `model` as POMDPX.
void writePomdpx(const FactoredModel& model, std::ostream& out);
/// writePomdpx to a file; throws InputError naming the file if it cannot be written.
void writePomdpxFile(const FactoredModel& model, const std::string& path);
/// Parses POMDPX text; errors are InputError with `source:line:col` of the
/// offending word (or element), the source line and a caret.
/// Distributions within `tolerance` of 1 are renormalised.
FactoredModel parsePomdpx(const std::string& text, const std::string& sourceName, double tolerance = 1e-4);
/// Reads a POMDPX file; the model's name is the file stem.
FactoredModel readPomdpxFile(const std::string& path, double tolerance = 1e-4);

}  // namespace semap::pomdp
