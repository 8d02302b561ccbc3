// POMDPX writer for factored models (see pomdpx.hpp for the supported
// subset); the reader is pomdpx_reader.cpp.

#include "semap/pomdp/pomdpx.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "semap/core/error.hpp"
#include "semap/core/files.hpp"
#include "shortest_number.hpp"

namespace semap::pomdp {

namespace {

std::string num(double x) { return detail::shortestNumber(x); }

std::string token(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isspace(static_cast<unsigned char>(c)) || c == '<' || c == '>' || c == '&') ? '_' : c;
  return out.empty() ? std::string("_") : out;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? " " : "") + token(v[i]);
  return s;
}

// ---- writer -----------------------------------------------------------------

void writeTable(std::ostream& out, const std::string& var, const std::vector<std::string>& parents,
                const std::vector<std::pair<std::string, std::vector<double>>>& entries, bool prob) {
  out << (prob ? "<CondProb>" : "<Func>") << "<Var>" << var << "</Var><Parent>"
      << (parents.empty() ? std::string("null") : join(parents)) << "</Parent><Parameter type=\"TBL\">\n";
  for (const auto& [instance, values] : entries) {
    out << "<Entry><Instance>" << instance << "</Instance><" << (prob ? "ProbTable" : "ValueTable") << ">";
    for (size_t i = 0; i < values.size(); ++i) out << (i ? " " : "") << num(values[i]);
    out << "</" << (prob ? "ProbTable" : "ValueTable") << "></Entry>\n";
  }
  out << "</Parameter>" << (prob ? "</CondProb>" : "</Func>") << "\n";
}

std::string dashes(size_t n) {
  std::string s;
  for (size_t i = 0; i < n; ++i) s += (i ? " -" : "-");
  return s;
}

/// One CondProb per variable lists the same parents for every action: the
/// union of the per-action tables' parents, in factor order, and each
/// action's table expanded over them (a table may use a subset of them, in
/// any order). `tableOf(a)` is action a's table of the variable, whose
/// values number `n`.
std::vector<std::pair<std::string, std::vector<double>>> entriesOverSharedParents(
    const FactoredModel& m, const std::function<const ConditionalTable&(size_t)>& tableOf, size_t n,
    std::vector<int>& parents) {
  parents.clear();
  for (size_t a = 0; a < m.actionNames.size(); ++a)
    for (int p : tableOf(a).parents)
      if (std::find(parents.begin(), parents.end(), p) == parents.end()) parents.push_back(p);
  std::sort(parents.begin(), parents.end());
  std::vector<std::pair<std::string, std::vector<double>>> entries;
  for (size_t a = 0; a < m.actionNames.size(); ++a) {
    const ConditionalTable& t = tableOf(a);
    size_t rows = 1;
    for (int p : parents) rows *= static_cast<size_t>(m.stateFactors[p].size());
    std::vector<double> table(rows * n);
    std::vector<int> vals(m.stateFactors.size(), 0);
    for (size_t r = 0; r < rows; ++r) {
      size_t idx = r;
      for (size_t i = parents.size(); i-- > 0;) {
        const size_t sz = static_cast<size_t>(m.stateFactors[parents[i]].size());
        vals[parents[i]] = static_cast<int>(idx % sz);
        idx /= sz;
      }
      size_t row = 0;
      for (int p : t.parents) row = row * static_cast<size_t>(m.stateFactors[p].size()) + static_cast<size_t>(vals[p]);
      std::copy_n(t.probabilities.begin() + static_cast<std::ptrdiff_t>(row * n), n,
                  table.begin() + static_cast<std::ptrdiff_t>(r * n));
    }
    entries.emplace_back(token(m.actionNames[a]) + " " + dashes(parents.size() + 1), std::move(table));
  }
  return entries;
}

}  // namespace

void writePomdpx(const FactoredModel& m, std::ostream& out) {
  m.validate(1e-6);
  const std::string actionVar = "action";
  auto prev = [&](int f) { return token(m.stateFactors[f].name) + "_0"; };
  auto curr = [&](int f) { return token(m.stateFactors[f].name) + "_1"; };
  out << "<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>\n";
  out << "<pomdpx version=\"0.1\" id=\"" << token(m.name.empty() ? "model" : m.name)
      << "\" xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" xsi:noNamespaceSchemaLocation=\"pomdpx.xsd\">\n";
  out << "<Description>written by semap" << (m.informationRewards.empty() ? "" : "; information-reward factors are ActionVars with a null choice") << "</Description>\n";
  out << "<Discount>" << num(m.discount) << "</Discount>\n<Variable>\n";
  for (size_t f = 0; f < m.stateFactors.size(); ++f)
    out << "<StateVar vnamePrev=\"" << prev(static_cast<int>(f)) << "\" vnameCurr=\"" << curr(static_cast<int>(f))
        << "\" fullyObs=\"false\"><ValueEnum>" << join(m.stateFactors[f].values) << "</ValueEnum></StateVar>\n";
  for (const auto& k : m.observationFactors)
    out << "<ObsVar vname=\"" << token(k.name) << "\"><ValueEnum>" << join(k.values) << "</ValueEnum></ObsVar>\n";
  out << "<ActionVar vname=\"" << actionVar << "\"><ValueEnum>" << join(m.actionNames) << "</ValueEnum></ActionVar>\n";
  for (const auto& ir : m.informationRewards) {
    std::vector<std::string> choices = ir.choiceNames;
    choices.push_back("null");
    out << "<ActionVar vname=\"" << token(ir.name) << "\"><ValueEnum>" << join(choices) << "</ValueEnum></ActionVar>\n";
  }
  for (size_t i = 0; i < m.rewards.size(); ++i) out << "<RewardVar vname=\"reward_" << i << "\"/>\n";
  for (size_t i = 0; i < m.informationRewards.size(); ++i) out << "<RewardVar vname=\"ir_reward_" << i << "\"/>\n";
  out << "</Variable>\n<InitialStateBelief>\n";
  for (size_t f = 0; f < m.stateFactors.size(); ++f) {
    std::vector<double> b = m.initialBelief[f];
    if (b.empty()) b.assign(static_cast<size_t>(m.stateFactors[f].size()), 1.0 / m.stateFactors[f].size());
    writeTable(out, prev(static_cast<int>(f)), {}, {{"-", b}}, true);
  }
  out << "</InitialStateBelief>\n<StateTransitionFunction>\n";
  for (size_t f = 0; f < m.stateFactors.size(); ++f) {
    std::vector<int> parents;
    const auto entries = entriesOverSharedParents(
        m, [&](size_t a) -> const ConditionalTable& { return m.transitions[a][f]; },
        static_cast<size_t>(m.stateFactors[f].size()), parents);
    std::vector<std::string> names{actionVar};
    for (int p : parents) names.push_back(prev(p));
    writeTable(out, curr(static_cast<int>(f)), names, entries, true);
  }
  out << "</StateTransitionFunction>\n<ObsFunction>\n";
  for (size_t k = 0; k < m.observationFactors.size(); ++k) {
    std::vector<int> parents;
    const auto entries = entriesOverSharedParents(
        m, [&](size_t a) -> const ConditionalTable& { return m.observations[a][k]; },
        static_cast<size_t>(m.observationFactors[k].size()), parents);
    std::vector<std::string> names{actionVar};
    for (int p : parents) names.push_back(curr(p));
    writeTable(out, token(m.observationFactors[k].name), names, entries, true);
  }
  out << "</ObsFunction>\n<RewardFunction>\n";
  for (size_t i = 0; i < m.rewards.size(); ++i) {
    const RewardTable& r = m.rewards[i];
    std::vector<std::string> names{actionVar};
    for (int p : r.parents) names.push_back(prev(p));
    const std::string a = r.action < 0 ? std::string("*") : token(m.actionNames[static_cast<size_t>(r.action)]);
    const std::string inst = r.parents.empty() ? a : a + " " + dashes(r.parents.size());
    writeTable(out, "reward_" + std::to_string(i), names, {{inst, r.values}}, false);
  }
  for (size_t i = 0; i < m.informationRewards.size(); ++i) {
    const InformationRewardSpec& ir = m.informationRewards[i];
    std::vector<double> values;
    for (const auto& row : ir.reward) values.insert(values.end(), row.begin(), row.end());
    values.insert(values.end(), static_cast<size_t>(m.stateFactors[ir.stateFactor].size()), 0.0);  // null
    writeTable(out, "ir_reward_" + std::to_string(i), {token(ir.name), prev(ir.stateFactor)}, {{"- -", values}}, false);
  }
  out << "</RewardFunction>\n</pomdpx>\n";
}

void writePomdpxFile(const FactoredModel& model, const std::string& path) {
  // whole or absent: a write that fails half-way leaves no truncated file
  writeFileAtomically(path, [&](std::ostream& out) { writePomdpx(model, out); });
}

}  // namespace semap::pomdp
