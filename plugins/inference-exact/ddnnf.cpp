#include "ddnnf.hpp"

#include <pthread.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <limits>
#include <string>
#include <unordered_map>

#include "semap/core/error.hpp"

namespace semap::inference {

void Cnf::addClause(std::vector<uint32_t> literals) {
  std::sort(literals.begin(), literals.end());
  literals.erase(std::unique(literals.begin(), literals.end()), literals.end());
  for (size_t i = 1; i < literals.size(); ++i)
    if (literals[i] == (literals[i - 1] ^ 1u)) return;  // x and ¬x sort next to each other
  for (uint32_t l : literals)
    if (variableOf(l) >= variables_) throw Error("Cnf::addClause: literal of an undeclared variable");
  if (literals.empty()) empty_ = true;
  lits_.insert(lits_.end(), literals.begin(), literals.end());
  start_.push_back(static_cast<uint32_t>(lits_.size()));
}

// ---- evaluation ----

void Ddnnf::evaluate(const std::vector<double>& weight, std::vector<Scaled>& value) const {
  value.resize(nodes_.size());
  for (size_t i = 0; i <= root_ && i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    Scaled v = Scaled::zero();
    switch (n.kind) {
      case Kind::False:
        break;
      case Kind::True:
        v = Scaled::one();
        break;
      case Kind::Literal:
        v = Scaled::of(weight[n.a]);
        break;
      case Kind::Free:
        v = Scaled::of(weight[2 * n.a] + weight[2 * n.a + 1]);
        break;
      case Kind::And:
        v = Scaled::one();
        for (uint32_t k = n.a; k < n.b && !v.isZero(); ++k) v = product(v, value[kids_[k]]);
        break;
      case Kind::Or:
        for (uint32_t k = n.a; k < n.b; ++k) v = weightedSum(1.0, v, 1.0, value[kids_[k]]);
        break;
    }
    value[i] = v;
  }
}

void Ddnnf::differentiate(const std::vector<Scaled>& value, uint32_t variables, std::vector<Scaled>& derivative) const {
  std::vector<Scaled> d(nodes_.size(), Scaled::zero());
  derivative.assign(2 * static_cast<size_t>(variables), Scaled::zero());
  if (nodes_.empty()) return;
  d[root_] = Scaled::one();
  std::vector<Scaled> prefix;
  for (size_t i = root_ + 1; i-- > 0;) {
    if (d[i].isZero()) continue;
    const Node& n = nodes_[i];
    switch (n.kind) {
      case Kind::False:
      case Kind::True:
        break;
      case Kind::Literal:
        derivative[n.a] = weightedSum(1.0, derivative[n.a], 1.0, d[i]);
        break;
      case Kind::Free:
        for (uint32_t l : {2 * n.a, 2 * n.a + 1}) derivative[l] = weightedSum(1.0, derivative[l], 1.0, d[i]);
        break;
      case Kind::Or:
        for (uint32_t k = n.a; k < n.b; ++k) d[kids_[k]] = weightedSum(1.0, d[kids_[k]], 1.0, d[i]);
        break;
      case Kind::And: {
        // d child_j = d node * prod_{k != j} value(child_k): prefix products
        // forwards, the suffix product carried backwards
        const uint32_t count = n.b - n.a;
        prefix.resize(count);
        Scaled run = Scaled::one();
        for (uint32_t k = 0; k < count; ++k) {
          prefix[k] = run;
          run = product(run, value[kids_[n.a + k]]);
        }
        Scaled suffix = d[i];
        for (uint32_t k = count; k-- > 0;) {
          const uint32_t c = kids_[n.a + k];
          d[c] = weightedSum(1.0, d[c], 1.0, product(prefix[k], suffix));
          suffix = product(suffix, value[c]);
          if (suffix.isZero()) break;  // every earlier child's derivative is 0
        }
        break;
      }
    }
  }
}

double Ddnnf::maximize(const std::vector<double>& logWeight, std::vector<char>& model) const {
  constexpr double kNegInf = -std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return kNegInf;
  std::vector<double> best(root_ + 1, kNegInf);
  std::vector<uint32_t> pick(root_ + 1, kNone);  // Or: the child of the best value
  for (size_t i = 0; i <= root_; ++i) {
    const Node& n = nodes_[i];
    switch (n.kind) {
      case Kind::False:
        break;
      case Kind::True:
        best[i] = 0;
        break;
      case Kind::Literal:
        best[i] = logWeight[n.a];
        break;
      case Kind::Free:
        best[i] = std::max(logWeight[2 * n.a], logWeight[2 * n.a + 1]);
        break;
      case Kind::And: {
        double s = 0;
        for (uint32_t k = n.a; k < n.b && s != kNegInf; ++k) s += best[kids_[k]];
        best[i] = s;
        break;
      }
      case Kind::Or:
        for (uint32_t k = n.a; k < n.b; ++k)
          if (pick[i] == kNone || best[kids_[k]] > best[i]) {
            best[i] = best[kids_[k]];
            pick[i] = kids_[k];
          }
        break;
    }
  }
  if (best[root_] == kNegInf) return kNegInf;
  // the chosen sub-circuit: And children share no variable, so each node
  // with variables is met once
  std::vector<uint32_t> stack{root_};
  while (!stack.empty()) {
    const Node& n = nodes_[stack.back()];
    const uint32_t at = stack.back();
    stack.pop_back();
    switch (n.kind) {
      case Kind::False:
      case Kind::True:
        break;
      case Kind::Literal:
        model[n.a >> 1] = (n.a & 1u) ? 0 : 1;
        break;
      case Kind::Free:
        model[n.a] = logWeight[2 * n.a] >= logWeight[2 * n.a + 1] ? 1 : 0;
        break;
      case Kind::And:
        for (uint32_t k = n.a; k < n.b; ++k) stack.push_back(kids_[k]);
        break;
      case Kind::Or:
        stack.push_back(pick[at]);
        break;
    }
  }
  return best[root_];
}

// ---- compilation ----

class DdnnfBuilder {
 public:
  DdnnfBuilder(const Cnf& cnf, const std::vector<char>& named, const DdnnfLimits& limits)
      : cnf_(cnf),
        named_(named),
        maxNodes_(std::max<size_t>(limits.maxNodes, 16)),
        maxWork_(limits.maxWork),
        cacheBudget_(limits.cacheBytes) {
    const uint32_t nv = cnf.variables();
    if (named_.size() != nv) throw Error("compileDdnnf: `named` needs one entry per variable");

    val_.assign(nv, 0);
    varStamp_.assign(nv, 0);
    varPart_.assign(nv, 0);
    occurrences_.assign(nv, {});
    watches_.assign(2 * static_cast<size_t>(nv), {});
    litNode_.assign(2 * static_cast<size_t>(nv), Ddnnf::kNone);
    freeNode_.assign(nv, Ddnnf::kNone);
    start_.push_back(0);
    for (size_t c = 0; c < cnf.clauses(); ++c) {
      const size_t size = cnf.clauseSize(c);
      if (size < 2) {
        if (size == 1) units_.push_back(*cnf.clauseBegin(c));
        continue;
      }
      const auto id = static_cast<uint32_t>(start_.size() - 1);
      lits_.insert(lits_.end(), cnf.clauseBegin(c), cnf.clauseEnd(c));
      start_.push_back(static_cast<uint32_t>(lits_.size()));
      for (const uint32_t* l = cnf.clauseBegin(c); l != cnf.clauseEnd(c); ++l)
        occurrences_[Cnf::variableOf(*l)].push_back(id);
      watches_[lits_[start_[id]]].push_back(id);
      watches_[lits_[start_[id] + 1]].push_back(id);
    }
    clauseStamp_.assign(start_.size() - 1, 0);
    clauseActive_.assign(start_.size() - 1, 0);
    falseNode_ = add({Ddnnf::Kind::False, 0, 0});
    trueNode_ = add({Ddnnf::Kind::True, 0, 0});
  }

  Ddnnf run(const std::vector<uint32_t>& scope, DdnnfStats* stats) {
    for (uint32_t v : scope)
      if (v >= cnf_.variables()) throw Error("compileDdnnf: a variable of the scope is not in the formula");
    uint32_t root = falseNode_;
    bool ok = !cnf_.hasEmptyClause();
    for (uint32_t u : units_) ok = ok && assign(u);
    ok = ok && propagate();
    if (ok) {
      std::vector<uint32_t> kids;
      for (uint32_t l : trail_)
        if (named_[l >> 1]) kids.push_back(literalNode(l));
      std::vector<uint32_t> vars = scope, longClauses;
      std::sort(vars.begin(), vars.end());
      vars.erase(std::unique(vars.begin(), vars.end()), vars.end());
      for (uint32_t c = 0; c + 1 < start_.size(); ++c)
        if (start_[c + 1] - start_[c] > 2) longClauses.push_back(c);
      root = solveResidual(vars, longClauses, kids);
    }
    out_.root_ = root;
    stats_.cacheBytes = cacheBytes_;
    stats_.work = work_;
    if (stats) *stats = stats_;
    return std::move(out_);
  }

 private:
  struct Component {
    std::vector<uint32_t> vars;         ///< sorted
    std::vector<uint32_t> longClauses;  ///< active clauses of 3 or more literals, sorted
    uint32_t branch = 0;                ///< its variable in the most active clauses
  };
  // a component's key: its sorted variables, then its sorted long clauses,
  // each list as LEB128 varints of the gaps (the first gap counted from -1,
  // so no gap is 0), the two lists split by a 0 byte: about one byte a
  // number instead of four
  static void appendGaps(const std::vector<uint32_t>& sorted, std::string& key) {
    uint64_t last = 0;
    for (uint32_t x : sorted) {
      uint64_t gap = uint64_t{x} + 1 - last;
      last = uint64_t{x} + 1;
      while (gap >= 0x80) {
        key.push_back(static_cast<char>((gap & 0x7F) | 0x80));
        gap >>= 7;
      }
      key.push_back(static_cast<char>(gap));
    }
  }

  bool isTrue(uint32_t l) const { return val_[l >> 1] == ((l & 1u) ? 2 : 1); }
  bool isFalse(uint32_t l) const { return val_[l >> 1] == ((l & 1u) ? 1 : 2); }

  bool assign(uint32_t l) {
    if (isTrue(l)) return true;
    if (isFalse(l)) return false;
    val_[l >> 1] = (l & 1u) ? 2 : 1;
    trail_.push_back(l);
    return true;
  }

  void undo(size_t mark) {
    while (trail_.size() > mark) {
      val_[trail_.back() >> 1] = 0;
      trail_.pop_back();
    }
    head_ = mark;
  }

  // two watched literals: positions 0 and 1 of each clause
  bool propagate() {
    while (head_ < trail_.size()) {
      const uint32_t falsified = trail_[head_++] ^ 1u;
      std::vector<uint32_t>& ws = watches_[falsified];
      work_ += ws.size();
      size_t keep = 0;
      for (size_t i = 0; i < ws.size(); ++i) {
        const uint32_t c = ws[i];
        uint32_t* cl = lits_.data() + start_[c];
        const uint32_t size = start_[c + 1] - start_[c];
        if (cl[0] == falsified) std::swap(cl[0], cl[1]);
        if (isTrue(cl[0])) {
          ws[keep++] = c;
          continue;
        }
        bool moved = false;
        for (uint32_t k = 2; k < size; ++k)
          if (!isFalse(cl[k])) {
            std::swap(cl[1], cl[k]);
            watches_[cl[1]].push_back(c);
            moved = true;
            break;
          }
        if (moved) continue;
        ws[keep++] = c;
        if (isFalse(cl[0])) {
          for (size_t j = i + 1; j < ws.size(); ++j) ws[keep++] = ws[j];
          ws.resize(keep);
          head_ = trail_.size();
          return false;
        }
        assign(cl[0]);
      }
      ws.resize(keep);
    }
    return true;
  }

  bool satisfied(uint32_t c) const {
    for (uint32_t k = start_[c]; k < start_[c + 1]; ++k)
      if (isTrue(lits_[k])) return true;
    return false;
  }

  void nextStamp() {
    if (++stamp_ == 0) {
      std::fill(varStamp_.begin(), varStamp_.end(), 0);
      std::fill(clauseStamp_.begin(), clauseStamp_.end(), 0);
      stamp_ = 1;
    }
  }

  // the residual formula over `vars` (those unassigned; sorted) as
  // components, and the variables in no active clause. `longClauses` (sorted)
  // holds every active clause of three or more literals: the parts' lists
  // are read off it and `vars` in order, so they come out sorted
  void split(const std::vector<uint32_t>& vars, const std::vector<uint32_t>& longClauses, std::vector<Component>& out,
             std::vector<uint32_t>& free) {
    nextStamp();
    const size_t first = out.size();
    std::vector<uint32_t> stack;
    for (uint32_t v : vars) {
      if (val_[v] != 0 || varStamp_[v] == stamp_) continue;
      varStamp_[v] = stamp_;
      const auto index = static_cast<uint32_t>(out.size() - first);
      size_t bestScore = 0, count = 0;
      uint32_t branch = v;
      stack.push_back(v);
      while (!stack.empty()) {
        const uint32_t u = stack.back();
        stack.pop_back();
        varPart_[u] = index;
        ++count;
        size_t score = 0;
        work_ += occurrences_[u].size();
        for (uint32_t c : occurrences_[u]) {
          if (clauseStamp_[c] != stamp_) {
            clauseStamp_[c] = stamp_;
            clauseActive_[c] = satisfied(c) ? 0 : 1;
            if (clauseActive_[c])
              for (uint32_t k = start_[c]; k < start_[c + 1]; ++k) {
                const uint32_t w = lits_[k] >> 1;
                if (val_[w] == 0 && varStamp_[w] != stamp_) {
                  varStamp_[w] = stamp_;
                  stack.push_back(w);
                }
              }
          }
          score += clauseActive_[c];
        }
        if (score > bestScore || (score == bestScore && u < branch)) {
          bestScore = score;
          branch = u;
        }
      }
      if (bestScore == 0) {  // v alone, in no active clause
        varPart_[v] = Ddnnf::kNone;
        free.push_back(v);
        continue;
      }
      Component comp;
      comp.branch = branch;
      comp.vars.reserve(count);
      out.push_back(std::move(comp));
    }
    if (out.size() == first) return;
    for (uint32_t v : vars)
      if (val_[v] == 0 && varPart_[v] != Ddnnf::kNone) out[first + varPart_[v]].vars.push_back(v);
    for (uint32_t c : longClauses) {
      if (clauseStamp_[c] != stamp_ || !clauseActive_[c]) continue;
      for (uint32_t k = start_[c]; k < start_[c + 1]; ++k)
        if (val_[lits_[k] >> 1] == 0) {
          out[first + varPart_[lits_[k] >> 1]].longClauses.push_back(c);
          break;
        }
    }
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
              [](const Component& a, const Component& b) { return a.vars.size() < b.vars.size(); });
  }

  // AND of `kids` (the literals a branch set) with the residual of `vars`
  uint32_t solveResidual(const std::vector<uint32_t>& vars, const std::vector<uint32_t>& longClauses,
                         std::vector<uint32_t>& kids) {
    std::vector<Component> parts;
    std::vector<uint32_t> free;
    split(vars, longClauses, parts, free);
    for (uint32_t f : free)
      if (named_[f]) kids.push_back(freeNode(f));
    for (Component& part : parts) {
      const uint32_t n = compile(part);
      if (n == falseNode_) return falseNode_;
      kids.push_back(n);
    }
    return makeAnd(kids);
  }

  uint32_t compile(const Component& comp) {
    std::string key;
    key.reserve(comp.vars.size() + comp.longClauses.size() + 1);
    appendGaps(comp.vars, key);
    key.push_back('\0');
    appendGaps(comp.longClauses, key);
    if (auto it = cache_.find(key); it != cache_.end()) {
      ++stats_.cacheHits;
      return it->second;
    }
    ++stats_.components;
    if (work_ > maxWork_)
      throw ModelError("exact inference: the d-DNNF search passed its work budget (" + std::to_string(maxWork_) +
                       " clause visits)");
    uint32_t branch[2];
    for (int side = 0; side < 2; ++side) {
      ++stats_.decisions;
      const size_t mark = trail_.size();
      if (!assign(Cnf::literal(comp.branch, side == 1)) || !propagate()) {
        ++stats_.conflicts;
        undo(mark);
        branch[side] = falseNode_;
        continue;
      }
      std::vector<uint32_t> kids;
      kids.reserve(trail_.size() - mark + 2);
      for (size_t t = mark; t < trail_.size(); ++t)
        if (named_[trail_[t] >> 1]) kids.push_back(literalNode(trail_[t]));
      branch[side] = solveResidual(comp.vars, comp.longClauses, kids);
      undo(mark);
    }
    uint32_t result;
    if (branch[0] == falseNode_)
      result = branch[1];
    else if (branch[1] == falseNode_)
      result = branch[0];
    else {
      const auto first = static_cast<uint32_t>(out_.kids_.size());
      out_.kids_.push_back(branch[0]);
      out_.kids_.push_back(branch[1]);
      result = add({Ddnnf::Kind::Or, first, first + 2});
    }
    cacheBytes_ += key.size() + 64;
    if (cacheBytes_ > cacheBudget_) {
      cache_.clear();
      cacheBytes_ = 0;
    }
    cache_.emplace(std::move(key), result);
    return result;
  }

  uint32_t makeAnd(std::vector<uint32_t>& kids) {
    size_t keep = 0;
    for (uint32_t k : kids) {
      if (k == falseNode_) return falseNode_;
      if (k != trueNode_) kids[keep++] = k;
    }
    kids.resize(keep);
    if (kids.empty()) return trueNode_;
    if (kids.size() == 1) return kids[0];
    const auto first = static_cast<uint32_t>(out_.kids_.size());
    out_.kids_.insert(out_.kids_.end(), kids.begin(), kids.end());
    return add({Ddnnf::Kind::And, first, static_cast<uint32_t>(out_.kids_.size())});
  }

  uint32_t literalNode(uint32_t l) {
    if (litNode_[l] == Ddnnf::kNone) litNode_[l] = add({Ddnnf::Kind::Literal, l, 0});
    return litNode_[l];
  }
  uint32_t freeNode(uint32_t v) {
    if (freeNode_[v] == Ddnnf::kNone) freeNode_[v] = add({Ddnnf::Kind::Free, v, 0});
    return freeNode_[v];
  }

  uint32_t add(Ddnnf::Node n) {
    if (out_.nodes_.size() >= maxNodes_)
      throw ModelError("exact inference: the d-DNNF would pass max_nodes = " + std::to_string(maxNodes_) + " nodes");
    out_.nodes_.push_back(n);
    return static_cast<uint32_t>(out_.nodes_.size() - 1);
  }

  const Cnf& cnf_;
  const std::vector<char>& named_;

  size_t maxNodes_;
  size_t maxWork_;
  size_t work_ = 0;
  size_t cacheBudget_;
  size_t cacheBytes_ = 0;
  std::vector<uint32_t> lits_, start_;  ///< the clauses of two or more literals, watched at 0 and 1
  std::vector<uint32_t> units_;
  std::vector<std::vector<uint32_t>> watches_;      ///< per literal
  std::vector<std::vector<uint32_t>> occurrences_;  ///< per variable
  std::vector<uint8_t> val_;                        ///< per variable: 0 free, 1 true, 2 false
  std::vector<uint32_t> trail_;
  size_t head_ = 0;
  std::vector<uint32_t> varStamp_, clauseStamp_;
  std::vector<uint32_t> varPart_;  ///< split(): the part each variable fell in
  std::vector<uint8_t> clauseActive_;
  uint32_t stamp_ = 0;
  Ddnnf out_;
  std::vector<uint32_t> litNode_, freeNode_;
  uint32_t falseNode_ = 0, trueNode_ = 0;
  std::unordered_map<std::string, uint32_t> cache_;
  DdnnfStats stats_;
};

namespace {
// Runs `job` on a thread with a stack of `bytes` (the search recurses once
// per decision), or, when no such thread can be made (an address-space
// limit), on this one if `small` says the search is shallow enough for it;
// otherwise a ModelError, never a stack overflow.
template <class F>
void onLargeStack(size_t bytes, bool small, F& job) {
  struct Context {
    F* job;
    std::exception_ptr error;
  } context{&job, nullptr};
  pthread_attr_t attr;
  pthread_t thread;
  bool started = false;
  if (pthread_attr_init(&attr) == 0) {
    if (pthread_attr_setstacksize(&attr, bytes) == 0)
      started = pthread_create(
                    &thread, &attr,
                    [](void* p) -> void* {
                      auto* c = static_cast<Context*>(p);
                      try {
                        (*c->job)();
                      } catch (...) {
                        c->error = std::current_exception();
                      }
                      return nullptr;
                    },
                    &context) == 0;
    pthread_attr_destroy(&attr);
  }
  if (!started) {
    if (!small)
      throw ModelError("exact inference: no thread with a " + std::to_string(bytes >> 20) +
                       " MB stack for the d-DNNF search (an address-space limit?); use compiler = obdd");
    job();
    return;
  }
  pthread_join(thread, nullptr);
  if (context.error) std::rethrow_exception(context.error);
}
}  // namespace

Ddnnf compileDdnnf(const Cnf& cnf, const std::vector<uint32_t>& scope, const std::vector<char>& named,
                   const DdnnfLimits& limits, DdnnfStats* stats) {
  Ddnnf result;
  auto job = [&] {
    DdnnfBuilder builder(cnf, named, limits);
    result = builder.run(scope, stats);
  };
  // the search's deepest stack, measured: 605 KB on a 2 000-step HMM (34 004
  // variables), 83 KB on hmm_200 (3 404), 26 KB on K8: under 25 bytes a
  // variable; this allows ten times that
  const size_t stack = std::min<size_t>(size_t{1} << 30, (size_t{8} << 20) + size_t{256} * cnf.variables());
  // without its own thread the search runs on the caller's stack (a TBB
  // worker's is 4 MB): only small formulas may
  onLargeStack(stack, cnf.variables() <= 4096, job);
  return result;
}

}  // namespace semap::inference
