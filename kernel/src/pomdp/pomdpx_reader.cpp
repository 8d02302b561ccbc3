// POMDPX reader for factored models (see pomdpx.hpp for the supported
// subset). It builds a small element tree (pomdpx_xml.hpp), then fills one
// dense table per CondProb/Func over (parents..., variable) from its entries.

#include "semap/pomdp/pomdpx.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <ostream>
#include <set>
#include <sstream>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"
#include "semap/pomdp/model.hpp"
#include "semap/pomdp/model_file.hpp"
#include "pomdpx_xml.hpp"

namespace semap::pomdp {

namespace {

using xml::Attribute;
using xml::Element;
using xml::isSpace;
using xml::Token;
using xml::XmlParser;

// Limits that make a nonsense size an error instead of gigabytes of allocation.
constexpr long kMaxValues = 1000000;          // values of one variable
constexpr size_t kMaxTableEntries = 20000000;  // entries of one CondProb or Func table
constexpr size_t kWritesPerCell = 8;           // writes the <Entry>s of a table may make, per cell (or 20 000 000)

struct Var {
  std::string name;
  std::vector<std::string> values;
  char kind;        // 's' state (prev), 'n' state (curr), 'o' observation, 'a' action, 'r' reward
  int index = 0;    // factor / observation / action-var index
};

/// Reads all of `w` as a number (strtod's syntax, so "inf" and "1e999" are read, as infinities).
bool parseNumber(const std::string& w, double& x) {
  char* stop = nullptr;
  x = std::strtod(w.c_str(), &stop);
  return !w.empty() && *stop == '\0';
}

std::string numberText(double x) {
  std::ostringstream ss;
  ss.precision(10);
  ss << x;
  return ss.str();
}

class PomdpxReader {
 public:
  PomdpxReader(std::shared_ptr<const SourceBuffer> src, double tolerance)
      : src_(src), xml_(src, sink_), tolerance_(tolerance) {
    sink_.addSource(src);
  }

  FactoredModel read() {
    auto root = xml_.parseDocument();
    if (root->name != "pomdpx") fail(*root, "expected the root element <pomdpx>, found <" + root->name + ">");
    FactoredModel m;
    const Element* discount = root->child("Discount");
    if (!discount) fail(*root, "missing <Discount>");
    {
      const auto w = xml_.tokens(*discount);
      if (w.empty()) failAt(discount->endAt, "the discount must be a number in [0, 1); <Discount> is empty");
      if (w.size() > 1) xml_.fail(w[1], "unexpected '" + w[1].text + "' after the discount");
      if (!parseNumber(w[0].text, m.discount) || !(m.discount >= 0 && m.discount < 1))
        xml_.fail(w[0], "the discount must be a number in [0, 1), not '" + w[0].text + "'");
      discount_ = m.discount;
    }
    const Element* variables = root->child("Variable");
    if (!variables) fail(*root, "missing <Variable>");
    std::vector<const Element*> actionVars;
    for (const auto& v : variables->children) {
      if (v->name == "StateVar") {
        const Attribute& p = attr(*v, "vnamePrev");
        const Attribute& c = attr(*v, "vnameCurr");
        const std::string& pn = p.value;
        const std::string& cn = c.value;
        std::string name = cn;
        if (pn.size() > 2 && cn.size() > 2 && pn.compare(pn.size() - 2, 2, "_0") == 0 &&
            cn.compare(cn.size() - 2, 2, "_1") == 0 && pn.substr(0, pn.size() - 2) == cn.substr(0, cn.size() - 2))
          name = cn.substr(0, cn.size() - 2);
        const int f = m.addStateFactor(name, valuesOf(*v, "s"));
        declare(p, {pn, m.stateFactors[f].values, 's', f});
        declare(c, {cn, m.stateFactors[f].values, 'n', f});
      } else if (v->name == "ObsVar") {
        const Attribute& n = attr(*v, "vname");
        const int k = m.addObservationFactor(n.value, valuesOf(*v, "o"));
        declare(n, {n.value, m.observationFactors[k].values, 'o', k});
      } else if (v->name == "ActionVar") {
        actionVars.push_back(v.get());
      } else if (v->name == "RewardVar") {
        rewardVars_.insert(attr(*v, "vname").value);
      } else {
        fail(*v, "unexpected <" + v->name + "> in <Variable>");
      }
    }
    if (m.stateFactors.empty()) fail(*variables, "no <StateVar>");
    if (m.observationFactors.empty()) fail(*variables, "no <ObsVar>");
    if (actionVars.empty()) fail(*variables, "no <ActionVar>");
    // the domain ActionVar is the one the transition or observation tables use; others must be IR factors
    std::set<std::string> dynamicParents;
    for (const char* section : {"StateTransitionFunction", "ObsFunction"})
      if (const Element* s = root->child(section))
        for (const auto& cp : s->children)
          if (const Element* par = cp->child("Parent"))
            xml_.forEachToken(*par, [&](const Token& w) { dynamicParents.insert(w.text); });
    const Element* domain = nullptr;
    for (const Element* av : actionVars)
      if (dynamicParents.count(attr(*av, "vname").value)) {
        if (domain) fail(*av, "several ActionVars drive the dynamics; only one domain ActionVar is supported");
        domain = av;
      }
    if (!domain) domain = actionVars[0];
    for (const Element* av : actionVars) {
      const Attribute& n = attr(*av, "vname");
      if (av == domain) {
        for (auto& a : valuesOf(*av, "a")) m.addAction(a);
        declare(n, {n.value, m.actionNames, 'a', -1});
      } else {
        std::vector<std::string> vals = valuesOf(*av, "a");
        declare(n, {n.value, vals, 'a', irVars_++});
      }
    }
    // initial belief
    const Element* init = root->child("InitialStateBelief");
    if (!init) fail(*root, "missing <InitialStateBelief>");
    for (const auto& cp : init->children) {
      Table t = table(*cp, true);
      if (t.var.kind != 's') xml_.fail(t.varToken, "the initial belief must be over current-step state variables (_0)");
      if (t.dims.size() != 1)
        xml_.fail(t.dimTokens[0], "a joint initial belief over several variables is not supported");
      const double sum = checkedSum(*cp, t, 0, t.values.size(), [&] { return "the initial belief of " + t.var.name; });
      std::vector<double> b(t.values.begin(), t.values.end());
      for (double& x : b) x /= sum;
      m.initialBelief[static_cast<size_t>(t.var.index)] = b;
    }
    for (size_t f = 0; f < m.stateFactors.size(); ++f)
      if (m.initialBelief[f].empty()) fail(*init, "no initial belief for " + m.stateFactors[f].name);
    // transitions and observations
    for (const char* section : {"StateTransitionFunction", "ObsFunction"}) {
      const bool transition = std::string(section) == "StateTransitionFunction";
      const Element* s = root->child(section);
      if (!s) fail(*root, std::string("missing <") + section + ">");
      for (const auto& cp : s->children) {
        Table t = table(*cp, true);
        if (transition && t.var.kind != 'n')
          xml_.fail(t.varToken, "a transition table must be for a next-step state variable (_1)");
        if (!transition && t.var.kind != 'o') xml_.fail(t.varToken, "an observation table must be for an ObsVar");
        splitByAction(*cp, t, m, transition);
      }
    }
    for (size_t a = 0; a < m.actionNames.size(); ++a) {
      for (size_t f = 0; f < m.stateFactors.size(); ++f)
        if (m.transitions[a][f].empty())
          fail(*root, "no transition table for " + m.stateFactors[f].name + " under action " + m.actionNames[a]);
      for (size_t k = 0; k < m.observationFactors.size(); ++k)
        if (m.observations[a][k].empty())
          fail(*root, "no observation table for " + m.observationFactors[k].name + " under action " + m.actionNames[a]);
    }
    // rewards
    const Element* rf = root->child("RewardFunction");
    if (!rf) fail(*root, "missing <RewardFunction>");
    double biggest = 0;  // the reward of largest magnitude, and the word that gave it
    size_t biggestAt = 0;
    for (const auto& fn : rf->children) {
      Table t = table(*fn, false);
      for (size_t i = 0; i < t.values.size(); ++i)
        if (std::abs(t.values[i]) > biggest) {
          biggest = std::abs(t.values[i]);
          biggestAt = t.setAt[i];
        }
      rewards(t, m);
    }
    // the largest reward of a step as FactoredModel::validate bounds it (each table's largest entry, added
    // up), so that a sum too large for the solvers is reported at the value to rescale, not without a place
    double largest = 0;
    for (const auto& r : m.rewards) {
      double most = 0;
      for (double v : r.values) most = std::max(most, std::abs(v));
      largest += most;
    }
    for (const auto& ir : m.informationRewards) {
      double most = 0;
      for (const auto& row : ir.reward)
        for (double v : row) most = std::max(most, std::abs(v));
      largest += most;
    }
    if (biggestAt > 0)
      if (auto problem = valueRangeProblem(largest, m.discount)) xml_.fail(xml_.tokenAt(biggestAt - 1), *problem);
    return m;
  }

 private:
  struct Table {
    Var var;
    Token varToken;                // the word of <Var>
    std::vector<Var> dims;         // parents then (for CondProb) the variable
    std::vector<Token> dimTokens;  // where each was named: the words of <Parent>, then of <Var>
    std::vector<double> values;
    std::vector<size_t> setAt;  // per cell: 1 + offset of the word that last set it; 0 = never set
  };

  [[noreturn]] void fail(const Element& e, const std::string& message) { xml_.fail(e.at, message); }
  [[noreturn]] void failAt(size_t offset, const std::string& message) { xml_.fail(offset, message); }

  const Attribute& attr(const Element& e, const std::string& name) {
    auto it = e.attributes.find(name);
    if (it == e.attributes.end()) fail(e, "<" + e.name + "> lacks the attribute " + name);
    return it->second;
  }

  std::vector<std::string> valuesOf(const Element& v, const std::string& prefix) {
    if (const Element* en = v.child("ValueEnum")) {
      std::vector<std::string> out;
      std::unordered_set<std::string> seen;
      xml_.forEachToken(*en, [&](const Token& w) {
        if (!seen.insert(w.text).second)
          xml_.fail(w, "the value '" + w.text + "' is named twice in <ValueEnum> (names must differ, as in .pomdp)");
        out.push_back(w.text);
      });
      if (out.empty()) failAt(en->endAt, "<ValueEnum> is empty");
      return out;
    }
    if (const Element* nv = v.child("NumValues")) {
      const auto w = xml_.tokens(*nv);
      if (w.empty()) failAt(nv->endAt, "<NumValues> must be a positive integer; it is empty");
      if (w.size() > 1) xml_.fail(w[1], "unexpected '" + w[1].text + "' after the count of <NumValues>");
      long n = 0;
      const char* e = w[0].text.data() + w[0].text.size();
      const char* b = w[0].text.data() + (w[0].text[0] == '+' ? 1 : 0);  // from_chars takes no '+'; strtol did
      const auto [stop, ec] = std::from_chars(b, e, n);
      if (ec == std::errc::result_out_of_range || (ec == std::errc() && stop == e && n > kMaxValues))
        xml_.fail(w[0], "<NumValues> " + w[0].text + " is more than the reader supports (" +
                            std::to_string(kMaxValues) + ")");
      if (ec != std::errc() || stop != e || n <= 0)
        xml_.fail(w[0], "<NumValues> must be a positive integer, not '" + w[0].text + "'");
      std::vector<std::string> out;
      for (long i = 0; i < n; ++i) out.push_back(prefix + std::to_string(i));
      return out;
    }
    fail(v, "<" + v.name + "> needs <ValueEnum> or <NumValues>");
  }

  void declare(const Attribute& where, Var v) {
    const std::string name = v.name;
    if (!vars_.emplace(name, std::move(v)).second) failAt(where.at, "variable " + name + " is declared twice");
  }

  const Var& lookup(const Token& w) {
    auto it = vars_.find(w.text);
    if (it == vars_.end()) {
      std::vector<std::string> names;
      for (const auto& [n, v] : vars_) names.push_back(n);
      xml_.fail(w, "unknown variable '" + w.text + "'", didYouMean(w.text, names));
    }
    return it->second;
  }

  static std::string namesOf(const std::vector<Var>& dims) {
    std::string s;
    for (const auto& d : dims) s += (s.empty() ? "" : " ") + d.name;
    return s;
  }

  /// Fills the dense table of a CondProb (prob) or Func over (parents..., var).
  Table table(const Element& cp, bool prob) {
    if (cp.name != (prob ? "CondProb" : "Func")) fail(cp, std::string("expected <") + (prob ? "CondProb" : "Func") + ">, found <" + cp.name + ">");
    const Element* var = cp.child("Var");
    const Element* parent = cp.child("Parent");
    const Element* param = cp.child("Parameter");
    if (!var || !parent || !param) fail(cp, "<" + cp.name + "> needs <Var>, <Parent> and <Parameter>");
    const auto vw = xml_.tokens(*var);
    if (vw.empty()) failAt(var->endAt, "<Var> must name one variable; it is empty");
    if (vw.size() > 1) xml_.fail(vw[1], "<Var> must name one variable; '" + vw[1].text + "' is a second one");
    Table t;
    t.varToken = vw[0];
    if (prob) {
      t.var = lookup(vw[0]);
    } else {
      if (!rewardVars_.count(vw[0].text)) xml_.fail(vw[0], "'" + vw[0].text + "' is not a declared RewardVar");
      t.var = {vw[0].text, {}, 'r', 0};
    }
    std::unordered_set<std::string> named;
    for (const auto& p : xml_.tokens(*parent)) {
      if (p.text == "null") continue;
      if (!named.insert(p.text).second) xml_.fail(p, "the parent " + p.text + " is named twice in <Parent>");
      t.dims.push_back(lookup(p));
      t.dimTokens.push_back(p);
    }
    if (prob) {
      t.dims.push_back(t.var);
      t.dimTokens.push_back(vw[0]);
    }
    size_t total = 1;
    for (const auto& d : t.dims) {
      total *= d.values.size();  // no overflow: each factor is at most kMaxValues
      if (total > kMaxTableEntries)
        fail(*param, "the table of " + vw[0].text + " has more than " + std::to_string(kMaxTableEntries) +
                         " entries, more than the reader supports");
    }
    t.values.assign(total, 0.0);
    t.setAt.assign(total, 0);
    if (auto type = param->attributes.find("type"); type != param->attributes.end() && type->second.value != "TBL")
      failAt(type->second.at, "only <Parameter type=\"TBL\"> is supported, not '" + type->second.value + "'");
    std::vector<double> numbers;
    std::vector<size_t> numberAt;
    const size_t writeBudget = std::max(kMaxTableEntries, kWritesPerCell * total);
    size_t written = 0;
    for (const auto& entry : param->children) {
      if (entry->name != "Entry") fail(*entry, "expected <Entry>, found <" + entry->name + ">");
      const Element* inst = entry->child("Instance");
      const Element* tab = entry->child(prob ? "ProbTable" : "ValueTable");
      if (!inst || !tab) fail(*entry, std::string("<Entry> needs <Instance> and <") + (prob ? "ProbTable" : "ValueTable") + ">");
      const auto iw = xml_.tokens(*inst);
      if (iw.size() != t.dims.size()) {
        const std::string message = "<Instance> has " + std::to_string(iw.size()) + " items for " +
                                    std::to_string(t.dims.size()) + " variables (" + namesOf(t.dims) + ")";
        if (iw.size() > t.dims.size()) xml_.fail(iw[t.dims.size()], message);
        failAt(inst->endAt, message);
      }
      std::vector<int> fixed(iw.size());  // value, -1 = '*', -2 = '-'
      std::vector<size_t> dashDims;
      for (size_t i = 0; i < iw.size(); ++i) {
        if (iw[i].text == "*")
          fixed[i] = -1;
        else if (iw[i].text == "-") {
          fixed[i] = -2;
          dashDims.push_back(i);
        } else {
          const auto& vals = t.dims[i].values;
          auto it = std::find(vals.begin(), vals.end(), iw[i].text);
          if (it == vals.end())
            xml_.fail(iw[i], "'" + iw[i].text + "' is not a value of " + t.dims[i].name, didYouMean(iw[i].text, vals));
          fixed[i] = static_cast<int>(it - vals.begin());
        }
      }
      size_t dashCount = 1;
      for (size_t d : dashDims) dashCount *= t.dims[d].values.size();
      enum { Numbers, Identity, Uniform } mode = Numbers;
      numbers.clear();
      numberAt.clear();
      size_t keywordAt = 0;  // of 'identity' or 'uniform'
      const auto tw = xml_.tokens(*tab);
      if (tw.size() == 1 && tw[0].text == "identity") {
        mode = Identity;
        keywordAt = tw[0].at;
        if (dashDims.size() != 2 || t.dims[dashDims[0]].values.size() != t.dims[dashDims[1]].values.size())
          xml_.fail(tw[0], "'identity' needs two '-' variables of the same size");
      } else if (tw.size() == 1 && tw[0].text == "uniform") {
        mode = Uniform;
        keywordAt = tw[0].at;
        if (!prob) xml_.fail(tw[0], "'uniform' is only for probability tables");
      } else {
        for (const auto& w : tw) {
          double x = 0;
          if (!parseNumber(w.text, x)) xml_.fail(w, "'" + w.text + "' is not a number");
          if (!std::isfinite(x)) xml_.fail(w, "'" + w.text + "' is not a finite number");
          if (prob && (x < 0 || x > 1 + tolerance_)) xml_.fail(w, "probability " + w.text + " is not in [0, 1]");
          if (!prob)  // as the model's validation would, but here at the number
            if (auto problem = valueRangeProblem(std::abs(x), discount_)) xml_.fail(w, *problem);
          numbers.push_back(x);
          numberAt.push_back(w.at);
        }
        if (numbers.size() != dashCount) {
          std::string dashes;
          for (size_t d : dashDims) dashes += (dashes.empty() ? "" : " ") + t.dims[d].name;
          const std::string message = "expected " + std::to_string(dashCount) + " numbers for the '-' variables" +
                                      (dashes.empty() ? std::string() : " (" + dashes + ")") + ", found " +
                                      std::to_string(numbers.size());
          if (numbers.size() > dashCount) xml_.fail(tw[dashCount], message);
          failAt(tab->endAt, message);
        }
      }
      // each entry writes every cell it matches: a budget keeps a short file of
      // many entries over a big table from taking minutes
      size_t matched = 1;
      for (size_t i = 0; i < fixed.size(); ++i)
        if (fixed[i] < 0) matched *= t.dims[i].values.size();
      written += matched;
      if (written > writeBudget)
        fail(*entry, "the <Entry>s of the table of " + vw[0].text + " write more than " + std::to_string(writeBudget) +
                         " cells in all, more than the reader supports");
      // enumerate every cell the instance matches
      std::vector<int> cur(t.dims.size(), 0);
      for (size_t i = 0; i < cur.size(); ++i) cur[i] = fixed[i] >= 0 ? fixed[i] : 0;
      while (true) {
        size_t idx = 0, dashIdx = 0;
        for (size_t i = 0; i < cur.size(); ++i) {
          idx = idx * t.dims[i].values.size() + static_cast<size_t>(cur[i]);
          if (fixed[i] == -2) dashIdx = dashIdx * t.dims[i].values.size() + static_cast<size_t>(cur[i]);
        }
        if (mode == Identity)
          t.values[idx] = cur[dashDims[0]] == cur[dashDims[1]] ? 1.0 : 0.0;
        else if (mode == Uniform)
          t.values[idx] = 1.0 / static_cast<double>(t.var.values.size());
        else
          t.values[idx] = numbers[dashIdx];
        t.setAt[idx] = 1 + (mode == Numbers ? numberAt[dashIdx] : keywordAt);
        // advance over the non-fixed dimensions, last fastest
        size_t i = cur.size();
        while (i-- > 0) {
          if (fixed[i] >= 0) continue;
          if (++cur[i] < static_cast<int>(t.dims[i].values.size())) break;
          cur[i] = 0;
        }
        if (i == static_cast<size_t>(-1)) break;
      }
    }
    return t;
  }

  /// The sum of t.values[begin, begin + n), a distribution; not within the
  /// tolerance of 1 is an error at the word that last set one of its cells.
  template <class Describe>
  double checkedSum(const Element& cp, const Table& t, size_t begin, size_t n, const Describe& what) {
    double sum = 0;
    size_t last = 0;
    for (size_t i = begin; i < begin + n; ++i) {
      sum += t.values[i];
      last = std::max(last, t.setAt[i]);
    }
    if (!(std::abs(sum - 1) <= tolerance_)) {
      const Element* param = cp.child("Parameter");
      if (last == 0) failAt(param ? param->at : cp.at, what() + " is given by no <Entry> (it sums to 0, not 1)");
      xml_.fail(xml_.tokenAt(last - 1), what() + " sums to " + numberText(sum) + ", not 1");
    }
    return sum;
  }

  void splitByAction(const Element& cp, const Table& t, FactoredModel& m, bool transition) {
    const size_t nd = t.dims.size() - 1;  // parents
    int actionDim = -1;
    std::vector<int> stateParents;
    std::vector<size_t> stateDims;
    for (size_t i = 0; i < nd; ++i) {
      const Var& d = t.dims[i];
      if (d.kind == 'a') {
        if (d.index >= 0)
          xml_.fail(t.dimTokens[i], "information-reward ActionVar " + d.name + " cannot drive the dynamics");
        actionDim = static_cast<int>(i);
      } else if ((transition && d.kind == 's') || (!transition && d.kind == 'n')) {
        stateParents.push_back(d.index);
        stateDims.push_back(i);
      } else {
        xml_.fail(t.dimTokens[i],
                  "parent " + d.name + " is not supported here (" +
                      std::string(transition ? "transitions depend on the action and _0 state variables"
                                             : "observations depend on the action and _1 state variables") +
                      ")");
      }
    }
    const size_t n = t.var.values.size();
    size_t rows = 1;
    for (size_t d : stateDims) rows *= t.dims[d].values.size();
    for (size_t a = 0; a < m.actionNames.size(); ++a) {
      ConditionalTable ct;
      ct.parents = stateParents;
      ct.probabilities.assign(rows * n, 0.0);
      std::vector<size_t> cur(nd, 0);
      if (actionDim >= 0) cur[static_cast<size_t>(actionDim)] = a;
      for (size_t r = 0; r < rows; ++r) {
        size_t idx = r;
        for (size_t i = stateDims.size(); i-- > 0;) {
          cur[stateDims[i]] = idx % t.dims[stateDims[i]].values.size();
          idx /= t.dims[stateDims[i]].values.size();
        }
        size_t base = 0;
        for (size_t i = 0; i < nd; ++i) base = base * t.dims[i].values.size() + cur[i];
        base *= n;
        const double sum = checkedSum(cp, t, base, n, [&] {
          std::string given;
          for (size_t i = 0; i < nd; ++i) given += (i ? ", " : "") + t.dims[i].name + "=" + t.dims[i].values[cur[i]];
          return "P(" + t.var.name + (nd ? " | " + given : std::string()) + ")";
        });
        for (size_t v = 0; v < n; ++v) ct.probabilities[r * n + v] = t.values[base + v] / sum;
      }
      if (transition) m.transitions[a][static_cast<size_t>(t.var.index)] = std::move(ct);
      else m.observations[a][static_cast<size_t>(t.var.index)] = std::move(ct);
    }
  }

  void rewards(const Table& t, FactoredModel& m) {
    int actionDim = -1, irDim = -1;
    std::vector<int> stateParents;
    std::vector<size_t> stateDims;
    for (size_t i = 0; i < t.dims.size(); ++i) {
      const Var& d = t.dims[i];
      if (d.kind == 'a' && d.index < 0) actionDim = static_cast<int>(i);
      else if (d.kind == 'a') {
        if (irDim >= 0) xml_.fail(t.dimTokens[i], "a reward Func may depend on one information-reward ActionVar only");
        irDim = static_cast<int>(i);
      } else if (d.kind == 's') {
        stateParents.push_back(d.index);
        stateDims.push_back(i);
      } else {
        xml_.fail(t.dimTokens[i],
                  "reward parent " + d.name + " is not supported (rewards depend on actions and _0 state variables)");
      }
    }
    auto cellIndex = [&](const std::vector<size_t>& cur) {
      size_t idx = 0;
      for (size_t i = 0; i < t.dims.size(); ++i) idx = idx * t.dims[i].values.size() + cur[i];
      return idx;
    };
    if (irDim >= 0) {
      if (actionDim >= 0 || stateParents.size() != 1)
        xml_.fail(t.dimTokens[static_cast<size_t>(irDim)],
                  "an information-reward Func must depend on its ActionVar and exactly one state variable");
      const Var& ir = t.dims[static_cast<size_t>(irDim)];
      // two Funcs over one IR ActionVar would add up under one choice, not be two factors
      if (!irWithReward_.insert(ir.name).second)
        xml_.fail(t.dimTokens[static_cast<size_t>(irDim)],
                  "information-reward ActionVar " + ir.name + " already has a reward Func; it may have one");
      InformationRewardSpec spec;
      spec.name = ir.name;
      spec.stateFactor = stateParents[0];
      const size_t nv = t.dims[stateDims[0]].values.size();
      std::vector<size_t> cur(t.dims.size(), 0);
      for (size_t c = 0; c < ir.values.size(); ++c) {
        cur[static_cast<size_t>(irDim)] = c;
        std::vector<double> row(nv);
        for (size_t v = 0; v < nv; ++v) {
          cur[stateDims[0]] = v;
          const size_t cell = cellIndex(cur);
          row[v] = t.values[cell];
          if (ir.values[c] == "null" && row[v] != 0)
            xml_.fail(xml_.tokenAt(t.setAt[cell] - 1), "the null choice of " + ir.name + " must earn 0");
        }
        if (ir.values[c] == "null") continue;
        spec.choiceNames.push_back(ir.values[c]);
        spec.reward.push_back(std::move(row));
      }
      if (spec.choiceNames.empty())
        xml_.fail(t.dimTokens[static_cast<size_t>(irDim)],
                  "information-reward ActionVar " + ir.name + " has no choice besides null");
      m.informationRewards.push_back(std::move(spec));
      return;
    }
    size_t rows = 1;
    for (size_t d : stateDims) rows *= t.dims[d].values.size();
    const size_t actions = actionDim >= 0 ? m.actionNames.size() : 1;
    for (size_t a = 0; a < actions; ++a) {
      RewardTable rt;
      rt.action = actionDim >= 0 ? static_cast<int>(a) : -1;
      rt.parents = stateParents;
      rt.values.assign(rows, 0.0);
      std::vector<size_t> cur(t.dims.size(), 0);
      if (actionDim >= 0) cur[static_cast<size_t>(actionDim)] = a;
      bool any = false;
      for (size_t r = 0; r < rows; ++r) {
        size_t idx = r;
        for (size_t i = stateDims.size(); i-- > 0;) {
          cur[stateDims[i]] = idx % t.dims[stateDims[i]].values.size();
          idx /= t.dims[stateDims[i]].values.size();
        }
        rt.values[r] = t.values[cellIndex(cur)];
        any = any || rt.values[r] != 0;
      }
      if (any) m.rewards.push_back(std::move(rt));
    }
  }

  std::shared_ptr<const SourceBuffer> src_;
  DiagnosticSink sink_;
  XmlParser xml_;
  double tolerance_;
  double discount_ = 0;
  std::unordered_map<std::string, Var> vars_;
  std::set<std::string> rewardVars_;
  std::set<std::string> irWithReward_;  // IR ActionVars that have their reward Func
  int irVars_ = 0;                      // information-reward ActionVars declared so far
};

}  // namespace

FactoredModel parsePomdpx(const std::string& text, const std::string& sourceName, double tolerance) {
  PomdpxReader reader(std::make_shared<SourceBuffer>(sourceName, text), tolerance);
  FactoredModel m = reader.read();
  m.name = modelNameFromPath(sourceName);
  m.validate(1e-6);
  return m;
}

FactoredModel readPomdpxFile(const std::string& path, double tolerance) {
  PomdpxReader reader(SourceBuffer::fromFile(path), tolerance);
  FactoredModel m = reader.read();
  m.name = modelNameFromPath(path);
  m.validate(1e-6);
  return m;
}

}  // namespace semap::pomdp
