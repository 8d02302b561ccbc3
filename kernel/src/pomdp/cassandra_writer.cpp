// Writer of Cassandra's `.pomdp` format: every non-zero of T and O as a
// single entry, R(s,a) as `R: a : s : * : *`, numbers in shortest
// round-trip form so that reading the file back gives the same model.

#include <charconv>
#include <fstream>
#include <ostream>
#include <sstream>
#include <unordered_set>

#include "semap/core/error.hpp"
#include "semap/core/files.hpp"
#include "semap/pomdp/io.hpp"
#include "shortest_number.hpp"

namespace semap::pomdp {

namespace {

std::string num(double x) { return detail::shortestNumber(x); }

bool reserved(const std::string& s) {
  return s == "discount" || s == "values" || s == "states" || s == "actions" || s == "observations" ||
         s == "start" || s == "T" || s == "O" || s == "R" || s == "uniform" || s == "identity" || s == "reward" ||
         s == "cost" || s == "include" || s == "exclude" || s == "reset";
}

/// Names as the format allows them ([a-zA-Z][a-zA-Z0-9_-]*, unique, not a
/// keyword); a list of "0".."n-1" is written as a count (empty result).
std::vector<std::string> legalNames(const std::vector<std::string>& names, char prefix) {
  bool counted = true;
  for (size_t i = 0; i < names.size() && counted; ++i) counted = names[i] == std::to_string(i);
  if (counted) return {};
  std::vector<std::string> out;
  std::unordered_set<std::string> used;
  for (size_t i = 0; i < names.size(); ++i) {
    std::string s;
    for (char c : names[i]) {
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
      s += ok ? c : '_';
    }
    if (s.empty() || !((s[0] >= 'a' && s[0] <= 'z') || (s[0] >= 'A' && s[0] <= 'Z'))) s = std::string(1, prefix) + s;
    if (reserved(s)) s += "_";
    if (used.count(s)) s += "_" + std::to_string(i);
    while (used.count(s)) s += "_";
    used.insert(s);
    out.push_back(std::move(s));
  }
  return out;
}

void writeNames(std::ostream& out, const char* what, const std::vector<std::string>& legal, size_t n) {
  out << what << ":";
  if (legal.empty()) {
    out << " " << n << "\n";
    return;
  }
  size_t width = std::char_traits<char>::length(what) + 1;
  for (const auto& s : legal) {
    if (width + s.size() + 1 > 100) {
      out << "\n ";
      width = 1;
    }
    out << " " << s;
    width += s.size() + 1;
  }
  out << "\n";
}

}  // namespace

void writePomdp(const Model& input, std::ostream& out) {
  const Model* mp = &input;
  Model flat;
  if (input.hasInformationRewards()) {
    flat = flattenInformationRewards(input);
    mp = &flat;
  }
  const Model& m = *mp;
  m.validate(1e-4);
  const auto states = legalNames(m.stateNames, 's');
  const auto actions = legalNames(m.actionNames, 'a');
  const auto observations = legalNames(m.observationNames, 'o');
  auto ref = [](const std::vector<std::string>& legal, Eigen::Index i) {
    return legal.empty() ? std::to_string(i) : legal[static_cast<size_t>(i)];
  };
  out << "# " << (m.name.empty() ? std::string("model") : m.name) << ", written by semap\n";
  if (input.hasInformationRewards())
    out << "# information-reward factors flattened: each action is a domain action with one choice per factor\n";
  out << "discount: " << num(m.discount) << "\n";
  out << "values: reward\n";
  writeNames(out, "states", states, m.stateNames.size());
  writeNames(out, "actions", actions, m.actionNames.size());
  writeNames(out, "observations", observations, m.observationNames.size());
  out << "start:";
  for (Eigen::Index s = 0; s < m.initialBelief.size(); ++s) out << " " << num(m.initialBelief[s]);
  out << "\n\n";
  for (int a = 0; a < m.numActions(); ++a) {
    const std::string an = ref(actions, a);
    for (int s = 0; s < m.numStates(); ++s)
      for (SparseMatrix::InnerIterator it(m.transition[a], s); it; ++it)
        if (it.value() != 0)
          out << "T: " << an << " : " << ref(states, s) << " : " << ref(states, it.col()) << " " << num(it.value())
              << "\n";
  }
  out << "\n";
  for (int a = 0; a < m.numActions(); ++a) {
    const std::string an = ref(actions, a);
    for (int s = 0; s < m.numStates(); ++s)
      for (SparseMatrix::InnerIterator it(m.observation[a], s); it; ++it)
        if (it.value() != 0)
          out << "O: " << an << " : " << ref(states, s) << " : " << ref(observations, it.col()) << " "
              << num(it.value()) << "\n";
  }
  out << "\n";
  for (int a = 0; a < m.numActions(); ++a)
    for (int s = 0; s < m.numStates(); ++s)
      if (m.reward(s, a) != 0)
        out << "R: " << ref(actions, a) << " : " << ref(states, s) << " : * : * " << num(m.reward(s, a)) << "\n";
}

void writePomdpFile(const Model& model, const std::string& path) {
  // whole or absent: a write that fails half-way leaves no truncated file
  writeFileAtomically(path, [&](std::ostream& out) { writePomdp(model, out); });
}

std::string toPomdpString(const Model& model) {
  std::ostringstream ss;
  writePomdp(model, ss);
  return ss.str();
}

}  // namespace semap::pomdp
