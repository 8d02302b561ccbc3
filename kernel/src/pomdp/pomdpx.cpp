// POMDPX writer and reader for factored models (see pomdpx.hpp for the
// supported subset). The reader builds a small element tree, then fills one
// dense table per CondProb/Func over (parents..., variable) from its entries.

#include "semap/pomdp/pomdpx.hpp"
#include "semap/pomdp/model_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <memory>
#include <ostream>
#include <sstream>
#include <unordered_map>

#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"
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
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path + ": cannot open file for writing");
  writePomdpx(model, out);
  out.flush();
  if (!out) throw InputError(path + ": write error");
}

// ---- reader -----------------------------------------------------------------

namespace {

struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::vector<std::unique_ptr<Element>> children;
  std::string text;
  size_t at = 0;       // offset of '<'
  size_t textAt = 0;   // offset of the text content
  const Element* child(const std::string& n) const {
    for (const auto& c : children)
      if (c->name == n) return c.get();
    return nullptr;
  }
};

class XmlParser {
 public:
  XmlParser(std::shared_ptr<const SourceBuffer> src, DiagnosticSink& sink) : src_(std::move(src)), text_(src_->text()), sink_(sink) {}

  std::unique_ptr<Element> parseDocument() {
    if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;  // a UTF-8 byte-order mark
    skipMisc();
    auto root = element();
    skipMisc();
    if (pos_ < text_.size()) fail(pos_, "unexpected text after the root element");
    return root;
  }

  [[noreturn]] void fail(size_t offset, const std::string& message) {
    sink_.error(loc(offset), message);
    sink_.throwIfErrors();
    throw InputError(message);
  }

  SourceLocation loc(size_t offset) const { return src_->locationOf(offset); }

 private:
  void skipSpace() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  void skipMisc() {
    while (true) {
      skipSpace();
      if (text_.compare(pos_, 4, "<!--") == 0) {
        size_t e = text_.find("-->", pos_);
        if (e == std::string::npos) fail(pos_, "comment is not closed");
        pos_ = e + 3;
      } else if (text_.compare(pos_, 2, "<?") == 0) {
        size_t e = text_.find("?>", pos_);
        if (e == std::string::npos) fail(pos_, "declaration is not closed");
        pos_ = e + 2;
      } else {
        return;
      }
    }
  }
  static bool nameChar(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '-' || c == '.';
  }
  std::string decode(const std::string& s) const {
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
      if (s[i] == '&') {
        size_t e = s.find(';', i);
        if (e != std::string::npos) {
          const std::string ent = s.substr(i + 1, e - i - 1);
          const char* rep = ent == "lt" ? "<" : ent == "gt" ? ">" : ent == "amp" ? "&" : ent == "quot" ? "\"" : ent == "apos" ? "'" : nullptr;
          if (rep) {
            out += rep;
            i = e;
            continue;
          }
        }
      }
      out += s[i];
    }
    return out;
  }

  std::unique_ptr<Element> element() {
    if (pos_ >= text_.size() || text_[pos_] != '<') fail(pos_, "expected an element");
    // POMDPX nests a handful of levels; a limit keeps a pathological file
    // from overflowing the stack here (and in the tree's destructor)
    if (depth_ >= kMaxDepth) fail(pos_, "elements nest deeper than " + std::to_string(kMaxDepth) + " levels");
    ++depth_;
    struct Leave {
      int& d;
      ~Leave() { --d; }
    } leave{depth_};
    auto e = std::make_unique<Element>();
    e->at = pos_++;
    size_t n = pos_;
    while (pos_ < text_.size() && nameChar(text_[pos_])) ++pos_;
    e->name = text_.substr(n, pos_ - n);
    if (e->name.empty()) fail(e->at, "malformed tag");
    while (true) {
      skipSpace();
      if (pos_ >= text_.size()) fail(e->at, "tag <" + e->name + "> is not closed");
      if (text_.compare(pos_, 2, "/>") == 0) {
        pos_ += 2;
        return e;
      }
      if (text_[pos_] == '>') {
        ++pos_;
        break;
      }
      size_t an = pos_;
      while (pos_ < text_.size() && nameChar(text_[pos_])) ++pos_;
      std::string attr = text_.substr(an, pos_ - an);
      if (attr.empty()) fail(pos_, "malformed attribute in <" + e->name + ">");
      skipSpace();
      if (pos_ >= text_.size() || text_[pos_] != '=') fail(an, "attribute " + attr + " has no value");
      ++pos_;
      skipSpace();
      if (pos_ >= text_.size() || (text_[pos_] != '"' && text_[pos_] != '\'')) fail(pos_, "attribute value must be quoted");
      const char q = text_[pos_];
      size_t ve = text_.find(q, pos_ + 1);
      if (ve == std::string::npos) fail(pos_, "attribute value is not closed");
      e->attributes[attr] = decode(text_.substr(pos_ + 1, ve - pos_ - 1));
      pos_ = ve + 1;
    }
    // content
    while (true) {
      size_t lt = text_.find('<', pos_);
      if (lt == std::string::npos) fail(e->at, "<" + e->name + "> is not closed");
      if (lt > pos_) {
        if (e->text.empty()) e->textAt = pos_;
        e->text += decode(text_.substr(pos_, lt - pos_));
      }
      pos_ = lt;
      if (text_.compare(pos_, 4, "<!--") == 0) {
        size_t c = text_.find("-->", pos_);
        if (c == std::string::npos) fail(pos_, "comment is not closed");
        pos_ = c + 3;
        continue;
      }
      if (text_.compare(pos_, 2, "</") == 0) {
        size_t n2 = pos_ + 2;
        size_t e2 = text_.find('>', n2);
        if (e2 == std::string::npos) fail(pos_, "closing tag is not closed");
        std::string closing = text_.substr(n2, e2 - n2);
        while (!closing.empty() && std::isspace(static_cast<unsigned char>(closing.back()))) closing.pop_back();
        if (closing != e->name) fail(pos_, "</" + closing + "> closes <" + e->name + ">");
        pos_ = e2 + 1;
        return e;
      }
      e->children.push_back(element());
    }
  }

  std::shared_ptr<const SourceBuffer> src_;
  const std::string& text_;
  DiagnosticSink& sink_;
  size_t pos_ = 0;
  static constexpr int kMaxDepth = 200;
  int depth_ = 0;
};

// Limits that make a nonsense size an error instead of gigabytes of allocation.
constexpr long kMaxValues = 1000000;          // values of one variable
constexpr size_t kMaxTableEntries = 20000000;  // entries of one CondProb or Func table

std::vector<std::string> words(const std::string& s) {
  std::istringstream ss(s);
  std::vector<std::string> out;
  std::string w;
  while (ss >> w) out.push_back(w);
  return out;
}

struct Var {
  std::string name;
  std::vector<std::string> values;
  char kind;        // 's' state (prev), 'n' state (curr), 'o' observation, 'a' action, 'r' reward
  int index = 0;    // factor / observation / action-var index
};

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
      char* stop = nullptr;
      std::string t = words(discount->text).empty() ? std::string() : words(discount->text)[0];
      m.discount = std::strtod(t.c_str(), &stop);
      if (t.empty() || *stop != '\0' || !(m.discount >= 0 && m.discount < 1))
        fail(*discount, "the discount must be a number in [0, 1)");
    }
    const Element* variables = root->child("Variable");
    if (!variables) fail(*root, "missing <Variable>");
    std::vector<const Element*> actionVars;
    for (const auto& v : variables->children) {
      if (v->name == "StateVar") {
        const std::string p = attr(*v, "vnamePrev"), c = attr(*v, "vnameCurr");
        std::string name = c;
        if (p.size() > 2 && c.size() > 2 && p.compare(p.size() - 2, 2, "_0") == 0 &&
            c.compare(c.size() - 2, 2, "_1") == 0 && p.substr(0, p.size() - 2) == c.substr(0, c.size() - 2))
          name = c.substr(0, c.size() - 2);
        const int f = m.addStateFactor(name, valuesOf(*v, "s"));
        declare(*v, p, {p, m.stateFactors[f].values, 's', f});
        declare(*v, c, {c, m.stateFactors[f].values, 'n', f});
      } else if (v->name == "ObsVar") {
        const std::string n = attr(*v, "vname");
        const int k = m.addObservationFactor(n, valuesOf(*v, "o"));
        declare(*v, n, {n, m.observationFactors[k].values, 'o', k});
      } else if (v->name == "ActionVar") {
        actionVars.push_back(v.get());
      } else if (v->name == "RewardVar") {
        rewardVars_.insert(attr(*v, "vname"));
      } else {
        fail(*v, "unexpected <" + v->name + "> in <Variable>");
      }
    }
    if (actionVars.empty()) fail(*variables, "no <ActionVar>");
    // the domain ActionVar is the one the transition or observation tables use; others must be IR factors
    std::vector<std::string> dynamicParents;
    for (const char* section : {"StateTransitionFunction", "ObsFunction"})
      if (const Element* s = root->child(section))
        for (const auto& cp : s->children)
          if (const Element* par = cp->child("Parent"))
            for (const auto& w : words(par->text)) dynamicParents.push_back(w);
    const Element* domain = nullptr;
    for (const Element* av : actionVars)
      if (std::find(dynamicParents.begin(), dynamicParents.end(), attr(*av, "vname")) != dynamicParents.end()) {
        if (domain) fail(*av, "several ActionVars drive the dynamics; only one domain ActionVar is supported");
        domain = av;
      }
    if (!domain) domain = actionVars[0];
    for (const Element* av : actionVars) {
      const std::string n = attr(*av, "vname");
      if (av == domain) {
        for (auto& a : valuesOf(*av, "a")) m.addAction(a);
        declare(*av, n, {n, m.actionNames, 'a', -1});
      } else {
        std::vector<std::string> vals = valuesOf(*av, "a");
        declare(*av, n, {n, vals, 'a', static_cast<int>(irVars_.size())});
        irVars_.push_back(n);
        irElements_.push_back(av);
      }
    }
    // initial belief
    const Element* init = root->child("InitialStateBelief");
    if (!init) fail(*root, "missing <InitialStateBelief>");
    for (const auto& cp : init->children) {
      Table t = table(*cp, m, true);
      if (t.var.kind != 's') fail(*cp, "the initial belief must be over current-step state variables (_0)");
      if (t.dims.size() != 1) fail(*cp, "a joint initial belief over several variables is not supported");
      std::vector<double> b(t.values.begin(), t.values.end());
      normalise(*cp, b, 0, b.size(), "the initial belief of " + t.var.name);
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
        Table t = table(*cp, m, true);
        if (transition && t.var.kind != 'n') fail(*cp, "a transition table must be for a next-step state variable (_1)");
        if (!transition && t.var.kind != 'o') fail(*cp, "an observation table must be for an ObsVar");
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
    for (const auto& fn : rf->children) {
      Table t = table(*fn, m, false);
      rewards(*fn, t, m);
    }
    return m;
  }

 private:
  struct Table {
    Var var;
    std::vector<Var> dims;  // parents then (for CondProb) the variable
    std::vector<double> values;
  };

  [[noreturn]] void fail(const Element& e, const std::string& message) { xml_.fail(e.at, message); }

  std::string attr(const Element& e, const std::string& name) {
    auto it = e.attributes.find(name);
    if (it == e.attributes.end()) fail(e, "<" + e.name + "> lacks the attribute " + name);
    return it->second;
  }

  std::vector<std::string> valuesOf(const Element& v, const std::string& prefix) {
    if (const Element* en = v.child("ValueEnum")) {
      auto w = words(en->text);
      if (w.empty()) fail(*en, "<ValueEnum> is empty");
      std::vector<std::string> sorted = w;
      std::sort(sorted.begin(), sorted.end());
      auto twice = std::adjacent_find(sorted.begin(), sorted.end());
      if (twice != sorted.end())
        fail(*en, "the value '" + *twice + "' is named twice in <ValueEnum> (names must differ, as in .pomdp)");
      return w;
    }
    if (const Element* nv = v.child("NumValues")) {
      auto w = words(nv->text);
      long n = w.size() == 1 ? std::strtol(w[0].c_str(), nullptr, 10) : 0;
      if (n <= 0) fail(*nv, "<NumValues> must be a positive integer");
      if (n > kMaxValues)
        fail(*nv, "<NumValues> " + w[0] + " is more than the reader supports (" + std::to_string(kMaxValues) + ")");
      std::vector<std::string> out;
      for (long i = 0; i < n; ++i) out.push_back(prefix + std::to_string(i));
      return out;
    }
    fail(v, "<" + v.name + "> needs <ValueEnum> or <NumValues>");
  }

  void declare(const Element& e, const std::string& name, Var v) {
    if (!vars_.emplace(name, std::move(v)).second) fail(e, "variable " + name + " is declared twice");
  }

  const Var& lookup(const Element& e, const std::string& name) {
    auto it = vars_.find(name);
    if (it == vars_.end()) {
      std::vector<std::string> names;
      for (const auto& [n, v] : vars_) names.push_back(n);
      sink_.error(xml_.loc(e.textAt ? e.textAt : e.at), "unknown variable '" + name + "'", didYouMean(name, names));
      sink_.throwIfErrors();
    }
    return it->second;
  }

  /// Fills the dense table of a CondProb (prob) or Func over (parents..., var).
  Table table(const Element& cp, const FactoredModel& m, bool prob) {
    if (cp.name != (prob ? "CondProb" : "Func")) fail(cp, std::string("expected <") + (prob ? "CondProb" : "Func") + ">, found <" + cp.name + ">");
    const Element* var = cp.child("Var");
    const Element* parent = cp.child("Parent");
    const Element* param = cp.child("Parameter");
    if (!var || !parent || !param) fail(cp, "<" + cp.name + "> needs <Var>, <Parent> and <Parameter>");
    auto vw = words(var->text);
    if (vw.size() != 1) fail(*var, "<Var> must name one variable");
    Table t;
    if (prob) {
      t.var = lookup(*var, vw[0]);
    } else {
      if (!rewardVars_.count(vw[0])) fail(*var, "'" + vw[0] + "' is not a declared RewardVar");
      t.var = {vw[0], {}, 'r', 0};
    }
    for (const auto& p : words(parent->text))
      if (p != "null") t.dims.push_back(lookup(*parent, p));
    if (prob) t.dims.push_back(t.var);
    size_t total = 1;
    for (const auto& d : t.dims) {
      total *= d.values.size();  // no overflow: each factor is at most kMaxValues
      if (total > kMaxTableEntries)
        fail(*param, "the table of " + vw[0] + " has more than " + std::to_string(kMaxTableEntries) +
                         " entries, more than the reader supports");
    }
    t.values.assign(total, 0.0);
    if (param->attributes.count("type") && param->attributes.at("type") != "TBL")
      fail(*param, "only <Parameter type=\"TBL\"> is supported");
    for (const auto& entry : param->children) {
      if (entry->name != "Entry") fail(*entry, "expected <Entry>, found <" + entry->name + ">");
      const Element* inst = entry->child("Instance");
      const Element* tab = entry->child(prob ? "ProbTable" : "ValueTable");
      if (!inst || !tab) fail(*entry, std::string("<Entry> needs <Instance> and <") + (prob ? "ProbTable" : "ValueTable") + ">");
      auto iw = words(inst->text);
      if (iw.size() != t.dims.size())
        fail(*inst, "<Instance> has " + std::to_string(iw.size()) + " items for " + std::to_string(t.dims.size()) + " variables");
      std::vector<int> fixed(iw.size());  // value, -1 = '*', -2 = '-'
      std::vector<size_t> dashDims;
      for (size_t i = 0; i < iw.size(); ++i) {
        if (iw[i] == "*") fixed[i] = -1;
        else if (iw[i] == "-") {
          fixed[i] = -2;
          dashDims.push_back(i);
        } else {
          const auto& vals = t.dims[i].values;
          auto it = std::find(vals.begin(), vals.end(), iw[i]);
          if (it == vals.end()) {
            sink_.error(xml_.loc(inst->textAt), "'" + iw[i] + "' is not a value of " + t.dims[i].name, didYouMean(iw[i], vals));
            sink_.throwIfErrors();
          }
          fixed[i] = static_cast<int>(it - vals.begin());
        }
      }
      auto tw = words(tab->text);
      size_t dashCount = 1;
      for (size_t d : dashDims) dashCount *= t.dims[d].values.size();
      enum { Numbers, Identity, Uniform } mode = Numbers;
      std::vector<double> numbers;
      if (tw.size() == 1 && tw[0] == "identity") {
        mode = Identity;
        if (dashDims.size() != 2 || t.dims[dashDims[0]].values.size() != t.dims[dashDims[1]].values.size())
          fail(*tab, "'identity' needs two '-' variables of the same size");
      } else if (tw.size() == 1 && tw[0] == "uniform") {
        mode = Uniform;
        if (!prob) fail(*tab, "'uniform' is only for probability tables");
      } else {
        for (const auto& w : tw) {
          char* stop = nullptr;
          double x = std::strtod(w.c_str(), &stop);
          if (*stop != '\0' || !std::isfinite(x)) fail(*tab, "'" + w + "' is not a number");
          if (prob && (x < 0 || x > 1 + tolerance_)) fail(*tab, "probability " + w + " is not in [0, 1]");
          numbers.push_back(x);
        }
        if (numbers.size() != dashCount && !(numbers.size() == 1 && dashDims.empty()))
          fail(*tab, "expected " + std::to_string(dashCount) + " numbers for the '-' variables, found " + std::to_string(numbers.size()));
      }
      // enumerate every cell the instance matches
      std::vector<int> cur(t.dims.size(), 0);
      for (size_t i = 0; i < cur.size(); ++i) cur[i] = fixed[i] >= 0 ? fixed[i] : 0;
      while (true) {
        size_t idx = 0, dashIdx = 0;
        for (size_t i = 0; i < cur.size(); ++i) {
          idx = idx * t.dims[i].values.size() + static_cast<size_t>(cur[i]);
          if (fixed[i] == -2) dashIdx = dashIdx * t.dims[i].values.size() + static_cast<size_t>(cur[i]);
        }
        double v;
        if (mode == Identity) v = cur[dashDims[0]] == cur[dashDims[1]] ? 1.0 : 0.0;
        else if (mode == Uniform) v = 1.0 / static_cast<double>(t.var.values.size());
        else v = numbers.size() == 1 && dashDims.empty() ? numbers[0] : numbers[dashIdx];
        t.values[idx] = v;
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

  void normalise(const Element& e, std::vector<double>& v, size_t begin, size_t n, const std::string& what) {
    double sum = 0;
    for (size_t i = begin; i < begin + n; ++i) sum += v[i];
    if (std::abs(sum - 1) > tolerance_) {
      std::ostringstream ss;
      ss.precision(10);
      ss << sum;
      fail(e, what + " sums to " + ss.str() + ", not 1");
    }
    for (size_t i = begin; i < begin + n; ++i) v[i] /= sum;
  }

  void splitByAction(const Element& cp, const Table& t, FactoredModel& m, bool transition) {
    const size_t nd = t.dims.size() - 1;  // parents
    int actionDim = -1;
    std::vector<int> stateParents;
    std::vector<size_t> stateDims;
    for (size_t i = 0; i < nd; ++i) {
      const Var& d = t.dims[i];
      if (d.kind == 'a') {
        if (d.index >= 0) fail(cp, "information-reward ActionVar " + d.name + " cannot drive the dynamics");
        actionDim = static_cast<int>(i);
      } else if ((transition && d.kind == 's') || (!transition && d.kind == 'n')) {
        stateParents.push_back(d.index);
        stateDims.push_back(i);
      } else {
        fail(cp, "parent " + d.name + " is not supported here (" +
                     std::string(transition ? "transitions depend on the action and _0 state variables"
                                            : "observations depend on the action and _1 state variables") + ")");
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
        for (size_t v = 0; v < n; ++v) ct.probabilities[r * n + v] = t.values[base + v];
        normalise(cp, ct.probabilities, r * n, n,
                  "P(" + t.var.name + " | ...) under action " + m.actionNames[a] + " at parent row " + std::to_string(r));
      }
      if (transition) m.transitions[a][static_cast<size_t>(t.var.index)] = std::move(ct);
      else m.observations[a][static_cast<size_t>(t.var.index)] = std::move(ct);
    }
  }

  void rewards(const Element& fn, const Table& t, FactoredModel& m) {
    int actionDim = -1, irDim = -1;
    std::vector<int> stateParents;
    std::vector<size_t> stateDims;
    for (size_t i = 0; i < t.dims.size(); ++i) {
      const Var& d = t.dims[i];
      if (d.kind == 'a' && d.index < 0) actionDim = static_cast<int>(i);
      else if (d.kind == 'a') irDim = static_cast<int>(i);
      else if (d.kind == 's') {
        stateParents.push_back(d.index);
        stateDims.push_back(i);
      } else fail(fn, "reward parent " + d.name + " is not supported (rewards depend on actions and _0 state variables)");
    }
    auto cellIndex = [&](const std::vector<size_t>& cur) {
      size_t idx = 0;
      for (size_t i = 0; i < t.dims.size(); ++i) idx = idx * t.dims[i].values.size() + cur[i];
      return idx;
    };
    if (irDim >= 0) {
      if (actionDim >= 0 || stateParents.size() != 1)
        fail(fn, "an information-reward Func must depend on its ActionVar and exactly one state variable");
      const Var& ir = t.dims[static_cast<size_t>(irDim)];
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
          row[v] = t.values[cellIndex(cur)];
        }
        if (ir.values[c] == "null") {
          for (double x : row)
            if (x != 0) fail(fn, "the null choice of " + ir.name + " must earn 0");
          continue;
        }
        spec.choiceNames.push_back(ir.values[c]);
        spec.reward.push_back(std::move(row));
      }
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
  std::unordered_map<std::string, Var> vars_;
  std::set<std::string> rewardVars_;
  std::vector<std::string> irVars_;
  std::vector<const Element*> irElements_;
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
