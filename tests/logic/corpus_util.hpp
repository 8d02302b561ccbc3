#pragma once
// Helpers of the logic tests: TSV reading, ProbLog query-name
// canonicalisation, and a brute-force possible-world enumerator (the oracle).

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "semap/logic/engine.hpp"
#include "semap/plugin/loader.hpp"

namespace semap::logic::testing {

/// "Kind: message" of the error grounding `text` (read as file `name`)
/// raises, the rendered diagnostics when it does not read, or "none".
inline std::string groundingError(const std::string& text, const std::string& name,
                                  const GroundingOptions& options = {}) {
  Program p;
  DiagnosticSink sink;
  if (!p.loadString(text, sink, name)) return sink.renderToString();
  try {
    p.ground(options);
  } catch (const LogicError& e) {
    return e.kind() + ": " + e.what();
  }
  return "none";
}

inline std::vector<std::vector<std::string>> readTsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) {
      header = false;
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, '\t')) cols.push_back(c);
    rows.push_back(cols);
  }
  return rows;
}

/// Removes layout outside quotes and renames variables (X4, V_0, _G1) in
/// order of appearance, so ProbLog's and our printing compare equal.
inline std::string canonicalName(const std::string& s) {
  std::string out;
  std::map<std::string, int> vars;
  for (size_t i = 0; i < s.size();) {
    char c = s[i];
    if (c == '\'' || c == '"') {
      size_t j = i + 1;
      while (j < s.size() && s[j] != c) j += s[j] == '\\' ? 2 : 1;
      out += s.substr(i, j + 1 - i);
      i = j + 1;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t j = i;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '_')) ++j;
      std::string word = s.substr(i, j - i);
      if (std::isupper(static_cast<unsigned char>(c)) || c == '_') {
        auto it = vars.find(word);
        if (it == vars.end()) it = vars.emplace(word, static_cast<int>(vars.size())).first;
        out += "_V" + std::to_string(it->second);
      } else {
        out += word;
      }
      i = j;
      continue;
    }
    out += c;
    ++i;
  }
  return out;
}

/// P(q | e) for every query by enumerating all worlds (facts independent,
/// groups: one of their facts or none). Throws when the evidence is impossible.
inline std::vector<double> bruteForce(const GroundProgram& gp, double* evidenceProbability = nullptr) {
  std::vector<int> single;
  std::vector<std::vector<int>> groups(gp.groups.size());
  for (size_t f = 0; f < gp.facts.size(); ++f) {
    if (gp.facts[f].group < 0) single.push_back(static_cast<int>(f));
    else groups[static_cast<size_t>(gp.facts[f].group)].push_back(static_cast<int>(f));
  }
  std::vector<size_t> radix(single.size(), 2);
  for (auto& g : groups) radix.push_back(g.size() + 1);
  std::vector<size_t> digit(radix.size(), 0);
  std::vector<char> val(gp.nodes.size()), on(gp.facts.size());
  std::vector<double> num(gp.queries.size(), 0);
  double den = 0;
  auto lit = [&](Literal l) {
    bool v = val[static_cast<size_t>(nodeOf(l))] != 0;
    return isNegated(l) ? !v : v;
  };
  for (;;) {
    double w = 1;
    std::fill(on.begin(), on.end(), 0);
    for (size_t i = 0; i < single.size(); ++i) {
      double p = gp.facts[static_cast<size_t>(single[i])].probability;
      on[static_cast<size_t>(single[i])] = digit[i] != 0;
      w *= digit[i] ? p : 1 - p;
    }
    for (size_t g = 0; g < groups.size(); ++g) {
      size_t d = digit[single.size() + g];
      if (d == 0) {
        double rest = 1;
        for (int f : groups[g]) rest -= gp.facts[static_cast<size_t>(f)].probability;
        w *= std::max(0.0, rest);
      } else {
        on[static_cast<size_t>(groups[g][d - 1])] = 1;
        w *= gp.facts[static_cast<size_t>(groups[g][d - 1])].probability;
      }
    }
    if (w > 0) {
      for (size_t i = 0; i < gp.nodes.size(); ++i) {
        const GroundNode& n = gp.nodes[i];
        if (n.kind == GroundNode::Kind::True) val[i] = 1;
        else if (n.kind == GroundNode::Kind::Fact) val[i] = on[static_cast<size_t>(n.fact)];
        else if (n.kind == GroundNode::Kind::And) {
          bool v = true;
          for (Literal c : n.children) v = v && lit(c);
          val[i] = v;
        } else {
          bool v = false;
          for (Literal c : n.children) v = v || lit(c);
          val[i] = v;
        }
      }
      bool ok = true;
      for (const auto& e : gp.evidence) ok = ok && lit(e.literal) == e.value;
      if (ok) {
        den += w;
        for (size_t q = 0; q < gp.queries.size(); ++q)
          if (lit(gp.queries[q].literal)) num[q] += w;
      }
    }
    size_t k = 0;
    while (k < digit.size() && ++digit[k] == radix[k]) digit[k++] = 0;
    if (k == digit.size()) break;
  }
  if (evidenceProbability) *evidenceProbability = den;
  if (den <= 0) throw ModelError("evidence has probability 0");
  for (double& x : num) x /= den;
  return num;
}

/// log2 of the number of worlds bruteForce would enumerate.
inline double worldBits(const GroundProgram& gp) {
  double bits = 0;
  std::map<int, int> sizes;
  for (const auto& f : gp.facts) {
    if (f.group < 0) bits += 1;
    else sizes[f.group]++;
  }
  for (auto& [g, n] : sizes) bits += std::log2(n + 1.0);
  return bits;
}

/// The exact inference plugin of this build, or null when it is not built.
inline std::shared_ptr<InferenceBackend> exactPlugin() {
  const std::string path = std::string(SEMAP_PLUGIN_DIR) + "/libsemap-exact.so";
  if (!std::filesystem::exists(path)) return nullptr;
  try {
    auto p = loadPluginFile(path);
    auto b = std::dynamic_pointer_cast<InferenceBackend>(p);
    if (b) b->configure(ParamSet(b->parameters()));
    return b;
  } catch (const Error&) {
    return nullptr;
  }
}

}  // namespace semap::logic::testing
