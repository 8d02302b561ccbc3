// Learning from interpretations (ProbLog2's lfi) by expectation
// maximisation: the E-step is one marginals() call per example on a circuit
// compiled once, the M-step each learnable clause's expected frequencies.

#include "semap/logic/learning.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "semap/core/error.hpp"
#include "semap/logic/reader.hpp"

namespace semap::logic {

namespace {

bool isSeparatorLine(const std::string& text, size_t begin, size_t end) {
  while (begin < end && (text[begin] == ' ' || text[begin] == '\t')) ++begin;
  return end - begin >= 3 && text.compare(begin, 3, "---") == 0;
}

}  // namespace

std::vector<Example> readExamplesText(const std::string& text, DiagnosticSink& sink, const std::string& name) {
  // separator lines are read as blank lines (every other line keeps its
  // number and columns, and a message quotes the line as written); a
  // clause belongs to the example its first line is in
  std::string blanked;
  blanked.reserve(text.size());
  std::vector<int> separators;  // their line numbers, in order
  int line = 1;
  for (size_t begin = 0; begin < text.size(); ++line) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    if (isSeparatorLine(text, begin, end))
      separators.push_back(line);
    else
      blanked.append(text, begin, end - begin);
    if (end < text.size()) blanked += '\n';
    begin = end + 1;
  }
  auto buffer = std::make_shared<SourceBuffer>(name, blanked);
  TermStore store;
  const SymbolId evidence = store.symbol("evidence");
  std::vector<Example> out;
  Example current;
  size_t currentIndex = 0;                                      // separators before the current example
  std::map<std::string, std::pair<bool, SourceLocation>> seen;  // this example's atoms
  auto close = [&] {
    if (!current.evidence.empty()) out.push_back(std::move(current));
    current = Example{};
    seen.clear();
  };
  for (const ReadClause& rc : readProgram(store, buffer, sink)) {
    const auto index = static_cast<size_t>(std::lower_bound(separators.begin(), separators.end(), rc.location.line) -
                                           separators.begin());
    if (index != currentIndex) {
      close();
      currentIndex = index;
    }
    const TermId t = rc.term;
    TermId atom = 0;
    bool value = true;
    if (store.is(t, evidence, 1)) {
      atom = store.arg(t, 0);
      if (store.is(atom, store.sNot, 1)) {
        atom = store.arg(atom, 0);
        value = false;
      }
    } else if (store.is(t, evidence, 2)) {
      atom = store.arg(t, 0);
      const TermId v = store.arg(t, 1);
      if (store.is(v, store.sTrue, 0) || store.is(v, store.sFalse, 0)) {
        value = store.is(v, store.sTrue, 0);
      } else {
        sink.error(rc.location, "the value of '" + store.str(t) + "' is neither true nor false");
        continue;
      }
    } else {
      sink.error(rc.location,
                 "an example holds evidence(Atom), evidence(Atom, true|false) and evidence(\\+Atom) "
                 "facts, with examples separated by lines starting with ---; not '" +
                     store.str(t) + "'");
      continue;
    }
    if (!store.callable(atom) || !store.ground(atom)) {
      sink.error(rc.location, "the evidence of an example must be a ground atom, not '" + store.str(atom) + "'");
      continue;
    }
    const std::string key = store.str(atom);
    auto [it, fresh] = seen.emplace(key, std::make_pair(value, rc.location));
    if (!fresh) {
      if (it->second.first != value) {
        sink.error(rc.location, "'" + key + "' is " + (value ? "true" : "false") + " here and " +
                                    (value ? "false" : "true") + " earlier in the same example");
        sink.note(it->second.second, "the earlier evidence");
      }
      continue;
    }
    if (current.evidence.empty()) current.location = rc.location;
    current.evidence.emplace_back(store.source(atom), value);
    current.where.push_back(rc.location);
  }
  close();
  return out;
}

std::vector<Example> readExamples(const std::string& path, DiagnosticSink& sink) {
  std::shared_ptr<const SourceBuffer> buffer;
  try {
    buffer = SourceBuffer::fromFile(path);
  } catch (const InputError& e) {
    sink.error(SourceLocation{path, 0, 0, 1}, e.what());
    return {};
  }
  return readExamplesText(buffer->text(), sink, path);
}

LearningResult learnParameters(Program& program, const std::vector<Example>& examples, InferenceBackend& backend,
                               const LearningOptions& options) {
  const std::vector<Program::Parameter> params = program.learnableParameters();
  const std::vector<Program::LearnableClause> clauses = program.learnableClauses();
  if (params.empty()) throw InputError("lfi: the program has no learnable probability (t(_)::a. or t(0.5)::a.)");
  if (examples.empty()) throw InputError("lfi: no examples (each a set of evidence facts; separate them with ---)");

  const size_t modelClauses = program.clauseCount();
  // every atom the examples name, once, as a query of the one grounding;
  // read once for its name as a query is named and its predicate
  struct Atom {
    std::string name;       ///< as the ground program names it
    std::string predicate;  ///< and its predicate's name and arity
    unsigned arity = 0;
  };
  std::vector<Atom> atoms;
  std::map<std::string, size_t> atomIndex;
  {
    TermStore scratch;
    for (const Example& ex : examples)
      for (const auto& [text, value] : ex.evidence) {
        if (!atomIndex.emplace(text, atoms.size()).second) continue;
        const TermId t = readTerm(scratch, text);
        const std::string& functor = scratch.symbolName(scratch.name(t));
        atoms.push_back(Atom{scratch.str(t), functor, scratch.arity(t)});
        program.addQuery(text);
      }
  }
  GroundingOptions grounding = options.grounding;
  grounding.learning = true;
  GroundProgram gp;
  try {
    gp = program.ground(grounding);
  } catch (const LogicError& e) {
    // an example about a predicate the model lacks: say where the example says it
    if (e.kind() != "UnknownClause") throw;
    for (const Example& ex : examples)
      for (size_t i = 0; i < ex.evidence.size(); ++i) {
        const Atom& atom = atoms[atomIndex.at(ex.evidence[i].first)];
        if (program.definition(atom.predicate, atom.arity)) continue;
        DiagnosticSink sink;
        const SourceLocation at = i < ex.where.size() ? ex.where[i] : ex.location;
        sink.addSourceIfReadable(at.file);
        sink.error(at, "the model has no clause for '" + atom.predicate + "/" + std::to_string(atom.arity) +
                           "', which this example gives evidence on (UnknownClause)");
        throw LogicError("UnknownClause", sink.renderMessage());
      }
    throw;
  }
  const std::vector<Program::FactOrigin> origins = program.factOrigins();

  std::map<std::string, Literal> queryLiteral;
  for (const Query& q : gp.queries) queryLiteral.emplace(q.name, q.literal);
  std::vector<Literal> atomLiteral(atoms.size(), 0);
  for (size_t i = 0; i < atoms.size(); ++i) {
    const auto it = queryLiteral.find(atoms[i].name);
    if (it == queryLiteral.end()) throw Error("lfi: internal: no query for the example atom '" + atoms[i].name + "'");
    atomLiteral[i] = it->second;
  }

  // the facts of learnable clauses, each asked for as a query; an instance
  // is one grounding of a clause (a group's members, or a single fact)
  struct Member {
    int head;
    size_t query;  ///< index in the marginals
  };
  struct Instance {
    int clause;
    std::vector<Member> members;
  };
  std::vector<Instance> instances;
  std::vector<int> instanceOfFact(gp.facts.size(), -1);
  std::map<int, int> instanceOfGroup;
  std::vector<ProbabilityUpdate> updates;  // one per learnable fact, values set each iteration
  std::vector<int> updateParameter;
  for (size_t f = 0; f < gp.facts.size(); ++f) {
    const Program::FactOrigin o = f < origins.size() ? origins[f] : Program::FactOrigin{};
    if (o.clause < 0) continue;
    const int group = gp.facts[f].group;
    int inst = -1;
    if (group >= 0) {
      auto [it, fresh] = instanceOfGroup.emplace(group, static_cast<int>(instances.size()));
      if (fresh) instances.push_back(Instance{o.clause, {}});
      inst = it->second;
    } else {
      inst = static_cast<int>(instances.size());
      instances.push_back(Instance{o.clause, {}});
    }
    instanceOfFact[f] = inst;
    instances[static_cast<size_t>(inst)].members.push_back(Member{o.head, gp.queries.size()});
    gp.queries.push_back(Query{gp.facts[f].name, gp.factLiteral(static_cast<int>(f))});
    const int param = clauses[static_cast<size_t>(o.clause)].parameters[static_cast<size_t>(o.head)];
    if (param >= 0) {
      updates.push_back(ProbabilityUpdate{static_cast<int>(f), 0.0});
      updateParameter.push_back(param);
    }
  }

  // each example's evidence, and the instances its evidence depends on
  // (ProbLog2 counts a grounding for an example when the example's ground
  // program holds it)
  std::vector<std::vector<EvidenceItem>> evidence(examples.size());
  std::vector<std::vector<int>> cone(examples.size());
  {
    std::vector<uint32_t> stamp(gp.nodes.size(), 0), instStamp(instances.size(), 0);
    std::vector<int32_t> stack;
    for (size_t e = 0; e < examples.size(); ++e) {
      evidence[e] = gp.evidence;
      for (const auto& [atom, value] : examples[e].evidence)
        evidence[e].push_back(EvidenceItem{atomLiteral[atomIndex.at(atom)], value});
      const auto mark = static_cast<uint32_t>(e + 1);
      for (const EvidenceItem& item : evidence[e]) stack.push_back(nodeOf(item.literal));
      while (!stack.empty()) {
        const auto n = static_cast<size_t>(stack.back());
        stack.pop_back();
        if (stamp[n] == mark) continue;
        stamp[n] = mark;
        const GroundNode& node = gp.nodes[n];
        if (node.kind == GroundNode::Kind::Fact) {
          const int inst = instanceOfFact[static_cast<size_t>(node.fact)];
          if (inst >= 0 && instStamp[static_cast<size_t>(inst)] != mark) {
            instStamp[static_cast<size_t>(inst)] = mark;
            cone[e].push_back(inst);
          }
        }
        for (Literal c : node.children) stack.push_back(nodeOf(c));
      }
    }
  }

  LearningResult result;
  result.examples = examples.size();
  result.facts =
      static_cast<size_t>(std::count_if(instanceOfFact.begin(), instanceOfFact.end(), [](int i) { return i >= 0; }));

  // starts: t(P) at P; the t(_) of a clause share what its other heads leave,
  // in proportions drawn at random (ProbLog2's start)
  std::vector<double> value(params.size(), 0.0);
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<double> fixedMass(clauses.size(), 0.0);
  for (size_t c = 0; c < clauses.size(); ++c) {
    const auto& lc = clauses[c];
    double claimed = 0;
    std::vector<int> random;
    for (size_t h = 0; h < lc.parameters.size(); ++h) {
      const int p = lc.parameters[h];
      if (p < 0) {
        fixedMass[c] += lc.fixed[h];
        claimed += lc.fixed[h];
      } else if (params[static_cast<size_t>(p)].initial) {
        value[static_cast<size_t>(p)] = *params[static_cast<size_t>(p)].initial;
        claimed += value[static_cast<size_t>(p)];
      } else {
        random.push_back(p);
      }
    }
    if (random.empty()) continue;
    std::vector<double> draw(random.size() + 1);
    double total = 0;
    for (double& d : draw) total += (d = 1e-3 + uniform(rng));
    const double available = std::max(0.0, 1.0 - claimed);
    for (size_t k = 0; k < random.size(); ++k) value[static_cast<size_t>(random[k])] = draw[k] * available / total;
  }
  result.initial = value;

  // one pass over the examples at `value`: the log-likelihood, and with
  // `update` the M-step
  std::vector<double> count(params.size()), none(clauses.size());
  size_t iteration = 0;
  auto pass = [&](bool update, size_t updatesBefore) {
    for (size_t u = 0; u < updates.size(); ++u) updates[u].probability = value[static_cast<size_t>(updateParameter[u])];
    backend.setProbabilities(updates);
    std::fill(count.begin(), count.end(), 0.0);
    std::fill(none.begin(), none.end(), 0.0);
    double score = 0;
    for (size_t e = 0; e < examples.size(); ++e) {
      InferenceResult r;
      try {
        r = backend.marginals(evidence[e], false);
      } catch (const ImpossibleEvidence&) {
        DiagnosticSink sink;
        sink.addSourceIfReadable(examples[e].location.file);
        sink.error(examples[e].location,
                   "example " + std::to_string(e + 1) + " has probability 0 in the model" +
                       (updatesBefore > 0 ? " at the parameters after iteration " + std::to_string(updatesBefore)
                                          : std::string(" at the start values")) +
                       " (InconsistentEvidenceError)");
        throw LogicError("InconsistentEvidenceError", sink.renderMessage());
      }
      score += r.logEvidence();  // finite below the double range of P(example)
      if (!update) continue;
      for (int inst : cone[e]) {
        const Instance& in = instances[static_cast<size_t>(inst)];
        const auto& lc = clauses[static_cast<size_t>(in.clause)];
        std::vector<char> present(lc.parameters.size(), 0);
        double seenMass = 0;
        for (const Member& m : in.members) {
          const double post = std::clamp(r.marginals[m.query].probability, 0.0, 1.0);
          present[static_cast<size_t>(m.head)] = 1;
          seenMass += post;
          const int p = lc.parameters[static_cast<size_t>(m.head)];
          if (p >= 0) count[static_cast<size_t>(p)] += post;
        }
        // what the grounded heads leave goes to the heads this example's
        // program did not need and to "none", as their probabilities share it
        double pNone = 1, pAbsent = 0;
        for (size_t h = 0; h < lc.parameters.size(); ++h) {
          const int p = lc.parameters[h];
          const double ph = p >= 0 ? value[static_cast<size_t>(p)] : lc.fixed[h];
          pNone -= ph;
          if (!present[h]) pAbsent += ph;
        }
        pNone = std::max(0.0, pNone);
        const double rest = std::max(0.0, 1.0 - seenMass), share = pNone + pAbsent;
        if (share <= 0 || rest <= 0) continue;
        none[static_cast<size_t>(in.clause)] += rest * pNone / share;
        for (size_t h = 0; h < lc.parameters.size(); ++h) {
          const int p = lc.parameters[h];
          if (!present[h] && p >= 0) count[static_cast<size_t>(p)] += rest * value[static_cast<size_t>(p)] / share;
        }
      }
    }
    if (update) {
      for (size_t c = 0; c < clauses.size(); ++c) {
        double total = none[c];
        for (int p : clauses[c].parameters)
          if (p >= 0) total += count[static_cast<size_t>(p)];
        if (total <= 0) continue;  // no example reaches this clause: keep its values
        const double free = std::max(0.0, 1.0 - fixedMass[c]);
        for (int p : clauses[c].parameters)
          if (p >= 0)
            value[static_cast<size_t>(p)] = std::clamp(free * count[static_cast<size_t>(p)] / total, 0.0, free);
      }
    }
    return score;
  };

  backend.prepare(gp);
  double previous = -std::numeric_limits<double>::infinity();
  for (double delta = std::numeric_limits<double>::infinity();
       iteration < options.maxIterations && (delta < 0 || delta > options.minImprovement);) {
    ++iteration;
    const double score = pass(true, iteration - 1);
    delta = score - previous;
    previous = score;
    if (!(delta < 0 || delta > options.minImprovement)) result.converged = true;
  }
  result.iterations = iteration;
  result.values = value;
  result.logLikelihood = pass(false, iteration);
  result.model = program.toProblog(value, modelClauses);
  return result;
}

}  // namespace semap::logic
