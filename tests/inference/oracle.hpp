#pragma once
// Test-only helpers: a brute-force possible-world enumerator (the oracle) and
// a generator of random ground programs.

#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "semap/core/seeder.hpp"
#include "semap/logic/ground_program.hpp"

namespace semap::testing {

/// The ground program as text, for a failing test's trace.
inline std::string dump(const logic::GroundProgram& gp) {
  std::ostringstream os;
  gp.print(os);
  return os.str();
}

/// P(e) and P(q_i and e) by enumerating every possible world.
struct OracleAnswer {
  double evidence = 0;
  std::vector<double> joint;  // per query
  /// P(q_i | e).
  double conditional(size_t i) const { return joint[i] / evidence; }
};

inline bool literalValue(const std::vector<char>& value, logic::Literal l) {
  const bool v = value[static_cast<size_t>(logic::nodeOf(l))] != 0;
  return logic::isNegated(l) ? !v : v;
}

/// Calls visit(weight, factTrue, nodeValue) for every possible world of
/// positive weight (independent facts: 2^n; groups: a member or none).
template <typename Visit>
void forEachWorld(const logic::GroundProgram& gp, Visit&& visit) {
  using logic::GroundNode;
  std::vector<int> independent;
  for (size_t f = 0; f < gp.facts.size(); ++f)
    if (gp.facts[f].group < 0) independent.push_back(static_cast<int>(f));
  std::vector<char> factTrue(gp.facts.size(), 0);
  std::vector<size_t> choice(gp.groups.size(), 0);  // 0 = none, i = member i-1
  std::vector<char> value(gp.nodes.size(), 0);
  const size_t worlds = size_t{1} << independent.size();
  while (true) {
    for (size_t mask = 0; mask < worlds; ++mask) {
      double w = 1;
      std::fill(factTrue.begin(), factTrue.end(), 0);
      for (size_t k = 0; k < independent.size(); ++k) {
        const auto f = static_cast<size_t>(independent[k]);
        const bool on = (mask >> k) & 1u;
        factTrue[f] = on;
        w *= on ? gp.facts[f].probability : 1 - gp.facts[f].probability;
      }
      for (size_t g = 0; g < gp.groups.size(); ++g) {
        if (choice[g] == 0) {
          double s = 0;
          for (int m : gp.groups[g].facts) s += gp.facts[static_cast<size_t>(m)].probability;
          w *= std::max(0.0, 1 - s);
        } else {
          const int m = gp.groups[g].facts[choice[g] - 1];
          factTrue[static_cast<size_t>(m)] = 1;
          w *= gp.facts[static_cast<size_t>(m)].probability;
        }
      }
      if (w == 0) continue;
      for (size_t i = 0; i < gp.nodes.size(); ++i) {
        const GroundNode& n = gp.nodes[i];
        switch (n.kind) {
          case GroundNode::Kind::True: value[i] = 1; break;
          case GroundNode::Kind::Fact: value[i] = factTrue[static_cast<size_t>(n.fact)]; break;
          case GroundNode::Kind::And: {
            bool v = true;
            for (auto c : n.children) v = v && literalValue(value, c);
            value[i] = v;
            break;
          }
          case GroundNode::Kind::Or: {
            bool v = false;
            for (auto c : n.children) v = v || literalValue(value, c);
            value[i] = v;
            break;
          }
        }
      }
      visit(w, factTrue, value);
    }
    // next combination of group choices
    size_t g = 0;
    for (; g < gp.groups.size(); ++g) {
      if (++choice[g] <= gp.groups[g].facts.size()) break;
      choice[g] = 0;
    }
    if (g == gp.groups.size()) break;
  }
}

inline bool holds(const std::vector<char>& value, const std::vector<logic::EvidenceItem>& evidence) {
  for (const auto& e : evidence)
    if (literalValue(value, e.literal) != e.value) return false;
  return true;
}

inline OracleAnswer enumerateWorlds(const logic::GroundProgram& gp, const std::vector<logic::EvidenceItem>& evidence) {
  OracleAnswer out;
  out.joint.assign(gp.queries.size(), 0.0);
  forEachWorld(gp, [&](double w, const std::vector<char>&, const std::vector<char>& value) {
    if (!holds(value, evidence)) return;
    out.evidence += w;
    for (size_t q = 0; q < gp.queries.size(); ++q)
      if (literalValue(value, gp.queries[q].literal)) out.joint[q] += w;
  });
  return out;
}

/// The largest P(world) over the worlds where `evidence` holds (0 if none):
/// the most probable explanation's probability, by enumeration.
inline double bestWorldProbability(const logic::GroundProgram& gp, const std::vector<logic::EvidenceItem>& evidence) {
  double best = 0;
  forEachWorld(gp, [&](double w, const std::vector<char>&, const std::vector<char>& value) {
    if (w > best && holds(value, evidence)) best = w;
  });
  return best;
}

/// New probabilities for about half the independent facts (anywhere in
/// [0, 1]) and every group's members (rescaled to sum to at most 1; half the
/// groups to exactly 1).
inline std::vector<logic::ProbabilityUpdate> randomProbabilityUpdates(const logic::GroundProgram& gp, Rng& rng) {
  std::vector<logic::ProbabilityUpdate> updates;
  for (size_t f = 0; f < gp.facts.size(); ++f)
    if (gp.facts[f].group < 0 && rng() % 2) updates.push_back({static_cast<int>(f), (rng() % 1000) / 999.0});
  for (const auto& grp : gp.groups) {
    double left = (rng() % 2) ? 1.0 : (rng() % 1000) / 1000.0;
    for (int m : grp.facts) {
      const double p = left * ((rng() % 1000) / 1000.0);
      updates.push_back({m, p});
      left -= p;
    }
  }
  return updates;
}

/// The umbrella HMM of `steps` steps (two weather states as annotated
/// disjunctions, an umbrella seen or not at every step as evidence, drawn
/// by `Rng(seed)`), queried for the last step's sun; with the answer and
/// ln P(e) by the forward algorithm.
struct UmbrellaHmm {
  logic::GroundProgram program;
  double sunAtEnd = 0;
  double logEvidence = 0;
};
inline UmbrellaHmm umbrellaHmm(int steps, uint64_t seed) {
  using logic::Literal;
  UmbrellaHmm out;
  logic::GroundProgram& gp = out.program;
  const auto T = static_cast<size_t>(steps);
  std::vector<Literal> sun(T + 1), rain(T + 1);
  std::vector<bool> obs(T + 1);
  Rng rng(seed);
  for (size_t t = 1; t <= T; ++t) obs[t] = (rng() % 3) == 0;
  const int g0 = gp.addGroup("w0");
  sun[0] = gp.addFact("sun0", 0.5, g0);
  rain[0] = gp.addFact("rain0", 0.5, g0);
  for (size_t t = 1; t <= T; ++t) {
    const int gs = gp.addGroup("from sun");
    const Literal ss = gp.addFact("ss", 0.6, gs), sr = gp.addFact("sr", 0.4, gs);
    const int gr = gp.addGroup("from rain");
    const Literal rs = gp.addFact("rs", 0.2, gr), rr = gp.addFact("rr", 0.8, gr);
    sun[t] = gp.addOr({gp.addAnd({sun[t - 1], ss}), gp.addAnd({rain[t - 1], rs})}, "sun");
    rain[t] = gp.addOr({gp.addAnd({sun[t - 1], sr}), gp.addAnd({rain[t - 1], rr})}, "rain");
    const Literal ur = gp.addFact("ur", 0.9), us = gp.addFact("us", 0.2);
    const Literal umbrella = gp.addOr({gp.addAnd({rain[t], ur}), gp.addAnd({sun[t], us})}, "umbrella");
    gp.evidence.push_back(logic::EvidenceItem{umbrella, obs[t]});
  }
  gp.queries = {logic::Query{"sun(T)", sun[T]}};
  // forward algorithm, normalised each step, ln P(e) accumulated
  double fs = 0.5, fr = 0.5;
  for (size_t t = 1; t <= T; ++t) {
    double ns = fs * 0.6 + fr * 0.2, nr = fs * 0.4 + fr * 0.8;
    ns *= obs[t] ? 0.2 : 0.8;
    nr *= obs[t] ? 0.9 : 0.1;
    const double z = ns + nr;
    out.logEvidence += std::log(z);
    fs = ns / z;
    fr = nr / z;
  }
  out.sunAtEnd = fs;
  return out;
}

/// A random ground program: independent facts (some of probability 0 or 1),
/// annotated-disjunction groups with dyadic probabilities (some summing to
/// exactly 1), a DAG of And/Or nodes with negation, queries and evidence.
inline logic::GroundProgram randomProgram(Rng& rng, int maxIndependent = 7, int maxGroups = 2, int maxDerived = 16) {
  auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  auto coin = [&](double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; };
  logic::GroundProgram gp;
  std::vector<logic::Literal> pool{logic::GroundProgram::trueLiteral()};
  const int nIndep = uniform(1, maxIndependent);
  const int nGroups = uniform(0, maxGroups);
  int madeIndep = 0, madeGroups = 0, factNo = 0;
  while (madeIndep < nIndep || madeGroups < nGroups) {
    const bool makeGroup = madeGroups < nGroups && (madeIndep >= nIndep || coin(0.3));
    if (makeGroup) {
      const int g = gp.addGroup("ad" + std::to_string(madeGroups));
      const int k = uniform(1, 3);
      // dyadic probabilities (multiples of 1/64): sums are exact
      int left = coin(0.4) ? 64 : uniform(k, 63);
      std::vector<int> parts(static_cast<size_t>(k), 0);
      for (int i = 0; i < k; ++i) {
        const int take = i + 1 == k ? left : uniform(0, left);
        parts[static_cast<size_t>(i)] = take;
        left -= take;
      }
      for (int i = 0; i < k; ++i)
        pool.push_back(gp.addFact("c" + std::to_string(factNo++), parts[static_cast<size_t>(i)] / 64.0, g));
      ++madeGroups;
    } else {
      double p = std::uniform_real_distribution<double>(0.02, 0.98)(rng);
      if (coin(0.06)) p = coin(0.5) ? 0.0 : 1.0;
      pool.push_back(gp.addFact("f" + std::to_string(factNo++), p));
      ++madeIndep;
    }
  }
  const int nDerived = uniform(2, maxDerived);
  for (int d = 0; d < nDerived; ++d) {
    const int k = uniform(1, 4);
    std::vector<logic::Literal> kids;
    for (int i = 0; i < k; ++i) {
      // prefer recent nodes so that deep structure arises
      const int hi = static_cast<int>(pool.size()) - 1;
      const int lo = coin(0.6) ? std::max(0, hi - 6) : 0;
      logic::Literal l = pool[static_cast<size_t>(uniform(lo, hi))];
      if (coin(0.3)) l = -l;
      kids.push_back(l);
    }
    const logic::Literal r = coin(0.5) ? gp.addAnd(kids, "d" + std::to_string(d)) : gp.addOr(kids, "d" + std::to_string(d));
    pool.push_back(r);
  }
  const int nq = uniform(1, 4);
  for (int q = 0; q < nq; ++q) {
    logic::Literal l = pool[static_cast<size_t>(uniform(0, static_cast<int>(pool.size()) - 1))];
    if (coin(0.2)) l = -l;
    gp.queries.push_back(logic::Query{"q" + std::to_string(q), l});
  }
  const int ne = uniform(0, 3);
  for (int e = 0; e < ne; ++e) {
    const logic::Literal l = pool[static_cast<size_t>(uniform(1, static_cast<int>(pool.size()) - 1))];
    gp.evidence.push_back(logic::EvidenceItem{l, coin(0.6)});
  }
  return gp;
}

}  // namespace semap::testing
