#pragma once
/// @file Alpha-vector policies in APPL/SARSOP's `.policy` XML form, so that
/// other tools (pomdpsim, pomdpeval, ...) can read what semap writes and
/// semap can execute SARSOP's policies.
///
///   <?xml version="1.0" encoding="ISO-8859-1"?>
///   <Policy version="0.1" type="value" model="tiger.95" xmlns:xsi="..." xsi:noNamespaceSchemaLocation="policyx.xsd">
///   <AlphaVector vectorLength="2" numObsValue="1" numVectors="5">
///   <Vector action="0" obsValue="0">-81.59 3.01</Vector>
///   ...
///   </AlphaVector>
///   </Policy>
///
/// semap adds the attribute irChoices="c1 c2 ..." (one per information-reward
/// factor, -1 = null) to a Vector when the policy has IR choices; other tools
/// ignore it. The reader also accepts SARSOP's <SparseVector> with <Entry>i v</Entry>.

#include <iosfwd>
#include <string>

#include "semap/pomdp/policy.hpp"

namespace semap::pomdp {

/// Writes the policy; `modelName` goes in the model attribute.
void writePolicy(const Policy& policy, std::ostream& out, const std::string& modelName = "");
/// writePolicy to a file; throws InputError naming the file if it cannot be written.
void writePolicyFile(const Policy& policy, const std::string& path, const std::string& modelName = "");
/// Parses `.policy` XML text; errors are InputError with `source:line:col`.
/// `modelName`, when given, receives the Policy element's model attribute
/// ("" when it has none).
Policy parsePolicy(const std::string& text, const std::string& sourceName, std::string* modelName = nullptr);
/// Reads a `.policy` file.
Policy readPolicyFile(const std::string& path, std::string* modelName = nullptr);

}  // namespace semap::pomdp
