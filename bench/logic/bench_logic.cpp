// bench_logic: the probabilistic-logic pipeline on ProbLog2's scalable
// benchmark programs (read, ground, compile, evaluate, re-evaluate with new
// probabilities) beside ProbLog2's own times, then generated programs past
// ProbLog2's reach, the variable orders compared, the sampler's speed, and
// the sampler against exact inference on camera evidence (sensor_evidence).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "exact_backend.hpp"
#include "sampling_backend.hpp"
#include "semap/core/diagnostics.hpp"
#include "semap/core/error.hpp"
#include "semap/core/parallel.hpp"
#include "semap/core/seeder.hpp"
#include "semap/logic/engine.hpp"
#include "sensor_evidence.hpp"

namespace fs = std::filesystem;
using semap::inference::ExactBackend;
using semap::inference::SamplingBackend;
using semap::logic::EvidenceItem;
using semap::logic::GroundProgram;
using semap::logic::Literal;
using semap::logic::Query;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// median wall time of `reps` calls of f (seconds)
double timeMedian(int reps, const std::function<void()>& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = Clock::now();
    f();
    t.push_back(since(t0));
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

std::string ms(double seconds) {
  char buf[32];
  if (seconds < 0) return "-";
  if (seconds < 0.01)
    std::snprintf(buf, sizeof buf, "%.3f", seconds * 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.1f", seconds * 1e3);
  return buf;
}

// ProbLog2 2.2.10's in-process seconds on these machines
// (shared/problog/bench/README.md): the faster of its d-DNNF and SDD backends,
// and which one. A negative time means "over the 60 s limit with both".
struct Reference {
  double seconds;
  const char* backend;
};
const std::map<std::string, Reference>& problogTimes() {
  static const std::map<std::string, Reference> t = {
      {"grid_5", {0.26, "sdd"}},        {"grid_6", {1.07, "sdd"}},       {"grid_7", {8.3, "sdd"}},
      {"grid_8", {-60, "both"}},        {"rgraph_12_20", {0.18, "sdd"}}, {"rgraph_15_25", {0.84, "sdd"}},
      {"rgraph_20_32", {2.6, "sdd"}},   {"smokers_8", {0.14, "sdd"}},    {"smokers_10", {0.71, "sdd"}},
      {"smokers_15", {1.17, "sdd"}},    {"alarm_200", {0.11, "sdd"}},    {"hmm_10", {0.56, "ddnnf"}},
      {"hmm_50", {3.2, "ddnnf"}},       {"hmm_100", {11.1, "ddnnf"}},    {"hmm_200", {10.4, "ddnnf+ev.prop."}},
  };
  return t;
}

std::string refText(const std::string& stem) {
  auto it = problogTimes().find(stem);
  if (it == problogTimes().end()) return "-";
  if (it->second.seconds < 0) return ">60000 (" + std::string(it->second.backend) + ")";
  return ms(it->second.seconds) + " (" + it->second.backend + ")";
}

std::string ratioText(double ours, const std::string& stem) {
  auto it = problogTimes().find(stem);
  if (it == problogTimes().end() || ours <= 0) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, it->second.seconds < 0 ? ">%.0fx" : "%.0fx", std::fabs(it->second.seconds) / ours);
  return buf;
}

// expected.tsv: file -> query -> ProbLog2's probability
std::map<std::string, std::map<std::string, double>> readExpected(const fs::path& file) {
  std::map<std::string, std::map<std::string, double>> out;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string f, q, p;
    if (std::getline(ls, f, '\t') && std::getline(ls, q, '\t') && std::getline(ls, p, '\t')) out[f][q] = std::stod(p);
  }
  return out;
}

ExactBackend makeExact(const std::string& order, const std::string& compiler = "auto") {
  ExactBackend b;
  semap::ParamSet ps(b.parameters());
  ps.set("order", order);
  ps.set("compiler", compiler);
  b.configure(ps);
  return b;
}

// New probabilities for every fact (groups rescaled to keep their sums), as
// the coordinator's belief updates do.
std::vector<semap::logic::ProbabilityUpdate> perturbed(const GroundProgram& gp, semap::Rng& rng) {
  std::vector<semap::logic::ProbabilityUpdate> u;
  std::uniform_real_distribution<double> scale(0.8, 1.0);
  for (size_t f = 0; f < gp.facts.size(); ++f) u.push_back({static_cast<int>(f), gp.facts[f].probability * scale(rng)});
  return u;
}

struct Row {
  std::string name;
  size_t facts = 0, nodes = 0;
  double read = -1, ground = -1, compile = 0, eval = 0, reeval = 0;
  size_t bddNodes = 0, circuit = 0;
  double answer = NAN, expected = NAN;
  std::string error;
};

// compile + evaluate + re-evaluate with new probabilities
void runExact(const GroundProgram& gp, Row& row, const std::string& order = "auto") {
  row.facts = gp.facts.size();
  row.nodes = gp.nodes.size();
  auto ex = makeExact(order);
  try {
    const auto t0 = Clock::now();
    ex.prepare(gp);
    row.compile = since(t0);
    semap::InferenceResult r;
    row.eval = timeMedian(3, [&] { r = ex.marginals({}); });
    row.answer = r.marginals.empty() ? NAN : r.marginals[0].probability;
    row.bddNodes = ex.stats().bddNodes;
    row.circuit = ex.stats().circuitNodes;
    semap::Rng rng(1);
    row.reeval = timeMedian(5, [&] {
      ex.setProbabilities(perturbed(gp, rng));
      r = ex.marginals({});
    });
  } catch (const semap::Error& e) {
    row.error = e.what();
  }
}

void printHeader(bool withProblog) {
  std::printf("%-14s %6s %7s %9s %9s %10s %10s %9s %10s %10s %13s %-20s %-22s %8s\n", "program", "facts", "nodes",
              "read ms", "ground ms", "compile ms", "BDD nodes", "eval ms", "re-eval ms", "recomp/re", "P(query)",
              withProblog ? "ProbLog2 P" : "", withProblog ? "ProbLog2 ms (backend)" : "", withProblog ? "speed-up" : "");
}

void printRow(const Row& r, bool withProblog) {
  if (!r.error.empty()) {
    std::printf("%-14s %6zu %7zu %9s %9s  error: %s\n", r.name.c_str(), r.facts, r.nodes, ms(r.read).c_str(),
                ms(r.ground).c_str(), r.error.c_str());
    std::fflush(stdout);
    return;
  }
  const double total = std::max(0.0, r.read) + std::max(0.0, r.ground) + r.compile + r.eval;
  char recomp[32], ans[32], exp[40];
  std::snprintf(recomp, sizeof recomp, "%.0fx", r.reeval > 0 ? (r.compile + r.eval) / r.reeval : 0.0);
  std::snprintf(ans, sizeof ans, "%.10f", r.answer);
  if (std::isnan(r.expected))
    std::snprintf(exp, sizeof exp, "-");
  else
    std::snprintf(exp, sizeof exp, "%.10f%s", r.expected, std::fabs(r.expected - r.answer) <= 1e-6 ? " ok" : " DIFF");
  std::printf("%-14s %6zu %7zu %9s %9s %10s %10zu %9s %10s %10s %13s %-20s %-22s %8s\n", r.name.c_str(), r.facts,
              r.nodes, ms(r.read).c_str(), ms(r.ground).c_str(), ms(r.compile).c_str(), r.bddNodes,
              ms(r.eval).c_str(), ms(r.reeval).c_str(), recomp, ans, withProblog ? exp : "",
              withProblog ? refText(r.name).c_str() : "", withProblog ? ratioText(total, r.name).c_str() : "");
  std::fflush(stdout);
}

// ---- generated ground programs (what grounding ProbLog's programs gives) ----

// path(1, N*N) over the directed N x N grid (edges right and down), grounded
// as ProbLog does for path(X,Y) :- edge(X,Y). path(X,Y) :- edge(X,Z), path(Z,Y).
GroundProgram gridProgram(int n, semap::Rng& rng) {
  GroundProgram gp;
  const int cells = n * n;
  std::uniform_real_distribution<double> prob(0.5, 0.9);
  std::map<std::pair<int, int>, Literal> edge;
  for (int a = 1; a <= cells; ++a) {
    const int r = (a - 1) / n, c = (a - 1) % n;
    if (c + 1 < n) edge[{a, a + 1}] = gp.addFact("edge(" + std::to_string(a) + "," + std::to_string(a + 1) + ")", prob(rng));
    if (r + 1 < n) edge[{a, a + n}] = gp.addFact("edge(" + std::to_string(a) + "," + std::to_string(a + n) + ")", prob(rng));
  }
  std::vector<Literal> path(static_cast<size_t>(cells) + 1, GroundProgram::falseLiteral());
  for (int a = cells - 1; a >= 1; --a) {
    std::vector<Literal> alts;
    for (int z : {a + 1, a + n}) {
      auto it = edge.find({a, z});
      if (it == edge.end()) continue;
      if (z == cells) alts.push_back(it->second);
      else alts.push_back(gp.addAnd({it->second, path[static_cast<size_t>(z)]}));
    }
    path[static_cast<size_t>(a)] = gp.addOr(alts, "path(" + std::to_string(a) + "," + std::to_string(cells) + ")");
  }
  gp.queries.push_back(Query{"path(1," + std::to_string(cells) + ")", path[1]});
  return gp;
}

// the weather HMM of hmm_T.pl over T steps with random umbrella observations
GroundProgram hmmProgram(int steps, semap::Rng& rng) {
  GroundProgram gp;
  std::vector<Literal> sun(static_cast<size_t>(steps) + 1), rain(static_cast<size_t>(steps) + 1);
  const int g0 = gp.addGroup("weather(_,0)");
  sun[0] = gp.addFact("weather(sun,0)", 0.5, g0);
  rain[0] = gp.addFact("weather(rain,0)", 0.5, g0);
  for (int t = 1; t <= steps; ++t) {
    const auto tt = static_cast<size_t>(t), tp = tt - 1;
    const std::string ts = std::to_string(t);
    const int gs = gp.addGroup("from sun " + ts);
    const Literal ss = gp.addFact("choice(sun,sun," + ts + ")", 0.6, gs);
    const Literal sr = gp.addFact("choice(sun,rain," + ts + ")", 0.4, gs);
    const int gr = gp.addGroup("from rain " + ts);
    const Literal rs = gp.addFact("choice(rain,sun," + ts + ")", 0.2, gr);
    const Literal rr = gp.addFact("choice(rain,rain," + ts + ")", 0.8, gr);
    sun[tt] = gp.addOr({gp.addAnd({sun[tp], ss}), gp.addAnd({rain[tp], rs})}, "weather(sun," + ts + ")");
    rain[tt] = gp.addOr({gp.addAnd({sun[tp], sr}), gp.addAnd({rain[tp], rr})}, "weather(rain," + ts + ")");
    const Literal ur = gp.addFact("u(rain," + ts + ")", 0.9), us = gp.addFact("u(sun," + ts + ")", 0.2);
    const Literal umbrella = gp.addOr({gp.addAnd({rain[tt], ur}), gp.addAnd({sun[tt], us})}, "umbrella(" + ts + ")");
    gp.evidence.push_back(EvidenceItem{umbrella, rng() % 3 == 0});
  }
  gp.queries.push_back(Query{"weather(sun," + std::to_string(steps) + ")", sun[static_cast<size_t>(steps)]});
  return gp;
}

// What the world compiler asks of one object (its detection table): the
// object's location as an annotated disjunction over n placements on a grid
// 1 m apart, 10 to a row, and from every placement a noisy-or detection of
// it from each placement within 3 m. The location selects which detection
// facts matter, so the AD belongs on top of the order.
GroundProgram sensorProgram(int n) {
  std::ostringstream text;
  text.precision(17);
  for (int q = 0; q < n; ++q) text << (q ? "; " : "") << 1.0 / n << "::at(p" << q << ")";
  text << ".\n";
  for (int r = 0; r < n; ++r)
    for (int q = 0; q < n; ++q) {
      const double d = std::hypot(q % 10 - r % 10, q / 10 - r / 10);
      if (d <= 3.0) text << 0.95 * std::exp(-0.8 * d) << "::detected(p" << r << ") :- at(p" << q << ").\n";
    }
  for (int r = 0; r < n; ++r) text << "query(detected(p" << r << ")).\n";
  semap::logic::Program program;
  semap::DiagnosticSink sink;
  if (!program.loadString(text.str(), sink, "sensor")) throw semap::Error(sink.renderToString());
  return program.ground();
}

// ---- 5. the sampler on camera answers (what the coordinator's global update asks) ----
// k answers on detected(O,R,T) (noisy-or of the location AD and a false
// positive), 3 objects over 8 placements, answers drawn from the camera law
// at a true world; 20000 worlds (the backend's default); 5 programs per k.
int sensorEvidenceTable() {
  std::printf("== sensor_evidence: sampling (20000 worlds, %d thread(s)) vs exact, k camera answers on derived "
              "atoms, 5 programs per k ==\n",
              semap::parallel::threads());
  std::printf("max|dp| = largest |p_sampling - p_exact| over the 24 location queries; /SE = the same in reported "
              "standard errors; ESS = effective sample size (accepted worlds for rejection); failed = programs "
              "refused\n");
  std::printf("%4s %-10s %10s %10s %10s %10s %10s %8s %10s\n", "k", "method", "ms", "exact ms", "ESS", "max|dp|",
              "max /SE", "failed", "mean SE");
  for (int k : {1, 6, 12, 36}) {
    std::vector<GroundProgram> programs;
    std::vector<semap::InferenceResult> exacts;
    double te = 0;
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      programs.push_back(semap::testing::sensorEvidenceProgram(k, seed));
      auto ex = makeExact("auto");
      const auto t0 = Clock::now();
      ex.prepare(programs.back());
      exacts.push_back(ex.marginals({}));
      te += since(t0) / 5;
    }
    for (const char* method : {"rejection", "likelihood", "weighting"}) {
      double t = 0, maxDp = 0, maxZ = 0, sumSe = 0, minEss = 1e300;
      int failed = 0, answered = 0;
      std::string firstError;
      for (uint64_t seed = 1; seed <= 5; ++seed) {
        const GroundProgram& gp = programs[seed - 1];
        const semap::InferenceResult& exact = exacts[seed - 1];
        SamplingBackend s;
        semap::ParamSet ps(s.parameters());
        ps.set("samples", int64_t{20000});
        ps.set("max_growth", int64_t{1});  // every method at the same 20 000 worlds: no regrowing below min_ess
        ps.set("method", std::string(method));
        s.configure(ps);
        s.setSeed(seed);
        s.prepare(gp);
        try {
          semap::InferenceResult r;
          t += timeMedian(3, [&] { r = s.marginals({}); });
          for (size_t q = 0; q < gp.queries.size(); ++q) {
            const double dp = std::fabs(r.marginals[q].probability - exact.marginals[q].probability);
            maxDp = std::max(maxDp, dp);
            maxZ = std::max(maxZ, dp / r.marginals[q].standardError);
            sumSe += r.marginals[q].standardError / static_cast<double>(gp.queries.size());
          }
          minEss = std::min(minEss, static_cast<double>(r.samples));
          ++answered;
        } catch (const semap::Error& e) {
          ++failed;
          if (firstError.empty()) firstError = e.what();
        }
      }
      char essText[32] = "-", dpText[32] = "-", zText[32] = "-", seText[32] = "-";
      if (answered) {
        std::snprintf(essText, sizeof essText, "%.0f", minEss);
        std::snprintf(dpText, sizeof dpText, "%.4f", maxDp);
        std::snprintf(zText, sizeof zText, "%.2f", maxZ);
        std::snprintf(seText, sizeof seText, "%.4f", sumSe / answered);
      }
      std::printf("%4d %-10s %10s %10s %10s %10s %10s %6d/5 %10s\n", k, method,
                  answered ? ms(t / answered).c_str() : "-", ms(te).c_str(), essText, dpText, zText, failed,
                  seText);
      if (!firstError.empty() && failed == 5) std::printf("     (%s)\n", firstError.substr(0, 160).c_str());
    }
  }
  return 0;
}

// ---- the knowledge compilers side by side (compiler = obdd, ddnnf, auto) ----

GroundProgram groundText(const std::string& text, const std::string& name) {
  semap::logic::Program program;
  semap::DiagnosticSink sink;
  if (!program.loadString(text, sink, name)) throw semap::InputError(sink.renderToString());
  return program.ground();
}

// two-terminal reachability on the complete digraph K_n, every edge 0.5
std::string completeGraphText(int n) {
  std::ostringstream os;
  for (int i = 1; i <= n; ++i)
    for (int j = 1; j <= n; ++j)
      if (i != j) os << "0.5::edge(" << i << "," << j << ").\n";
  os << "path(X,Y) :- edge(X,Y).\npath(X,Y) :- edge(X,Z), path(Z,Y).\nquery(path(1," << n << ")).\n";
  return os.str();
}

// a noisy-or diagnosis network (QMR-like): d rare diseases, d findings with
// three causes and a leak each, every finding observed, every disease queried
std::string noisyOrText(int d, uint64_t seed) {
  semap::Rng rng = semap::Seeder(seed).stream("noisy-or", static_cast<uint64_t>(d));
  std::ostringstream os;
  for (int i = 0; i < d; ++i) os << 0.005 + static_cast<double>(rng() % 25) / 1000 << "::disease(" << i << ").\n";
  for (int f = 0; f < d; ++f) {
    os << "0.01::leak(" << f << ").\nfinding(" << f << ") :- leak(" << f << ").\n";
    for (int k = 0; k < 3; ++k) {
      const auto i = static_cast<int>(rng() % static_cast<uint64_t>(d));
      os << 0.1 + static_cast<double>(rng() % 700) / 1000 << "::cause(" << i << "," << f << "," << k << ").\n";
      os << "finding(" << f << ") :- disease(" << i << "), cause(" << i << "," << f << "," << k << ").\n";
    }
    os << "evidence(finding(" << f << ")," << (rng() % 10 < 3 ? "true" : "false") << ").\n";
  }
  for (int i = 0; i < d; ++i) os << "query(disease(" << i << ")).\n";
  return os.str();
}

void compilerTable(bool quick) {
  std::printf("\n== Knowledge compilers: compile + evaluate ms / circuit nodes (OBDD order auto; limit 4M nodes) ==\n");
  std::printf(
      "auto = the OBDD's race, the d-DNNF joining each round once every order failed it; "
      "max|dP| = largest difference of a query's probability between the compilers\n");
  std::printf("%-14s %7s %24s %30s %24s %10s\n", "program", "nodes", "obdd", "ddnnf (nodes, edges)", "auto (kept)",
              "max|dP|");
  const std::string dir = std::string(SEMAP_SHARED_DIR) + "/problog/bench/";
  auto fileText = [&](const std::string& name) {
    std::ifstream in(dir + name + ".pl");
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
  };
  std::vector<std::pair<std::string, std::string>> cases = {
      {"smokers_15", fileText("smokers_15")}, {"rgraph_15_25", fileText("rgraph_15_25")},
      {"grid_7", fileText("grid_7")},         {"hmm_200", fileText("hmm_200")},
      {"K7", completeGraphText(7)},           {"noisy-or 20", noisyOrText(20, 1)},
      {"noisy-or 40", noisyOrText(40, 1)},    {"noisy-or 60", noisyOrText(60, 1)},
  };
  if (!quick) cases.insert(cases.begin() + 5, {"K8", completeGraphText(8)});
  for (const auto& [name, text] : cases) {
    GroundProgram gp;
    try {
      gp = groundText(text, name);
    } catch (const semap::Error& e) {
      std::printf("%-14s error: %s\n", name.c_str(), e.what());
      continue;
    }
    std::printf("%-14s %7zu", name.c_str(), gp.nodes.size());
    std::vector<std::vector<double>> answers;
    for (const char* compiler : {"obdd", "ddnnf", "auto"}) {
      auto ex = makeExact("auto", compiler);
      semap::ParamSet ps(ex.parameters());
      ps.set("compiler", std::string(compiler));
      ps.set("max_nodes", int64_t{4000000});
      ex.configure(ps);
      char buf[96];
      try {
        const auto t0 = Clock::now();
        ex.prepare(gp);
        const semap::InferenceResult r = ex.marginals({});
        const double t = since(t0);
        std::vector<double> p;
        for (const auto& m : r.marginals) p.push_back(m.probability);
        answers.push_back(p);
        const auto& st = ex.stats();
        if (std::string(compiler) == "ddnnf")
          std::snprintf(buf, sizeof buf, "%s / %zu, %zu", ms(t).c_str(), st.circuitNodes, st.circuitEdges);
        else if (std::string(compiler) == "auto")
          std::snprintf(buf, sizeof buf, "%s (%s)", ms(t).c_str(), st.compiler);
        else
          std::snprintf(buf, sizeof buf, "%s / %zu", ms(t).c_str(), st.circuitNodes);
      } catch (const semap::ModelError&) {
        std::snprintf(buf, sizeof buf, "> 4M nodes");
      }
      std::printf(" %*s", std::string(compiler) == "ddnnf" ? 30 : 24, buf);
    }
    double worst = 0;
    for (size_t a = 1; a < answers.size(); ++a)
      for (size_t q = 0; q < answers[0].size(); ++q) worst = std::max(worst, std::fabs(answers[a][q] - answers[0][q]));
    std::printf(" %10.1e\n", worst);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_logic: ProbLog programs through the engine and the exact/sampling backends"};
  std::string dir = std::string(SEMAP_SHARED_DIR) + "/problog/bench";
  bool quick = false;
  std::string only;
  int maxGrid = 14, maxHmm = 20000;
  app.add_option("--dir", dir, "folder of ProbLog2's benchmark programs and expected.tsv");
  app.add_flag("--quick", quick, "small sizes only");
  app.add_option("--only", only, "regular expression: only the ProbLog programs whose name matches");
  app.add_option("--max-grid", maxGrid, "largest generated grid side");
  app.add_option("--max-hmm", maxHmm, "longest generated HMM");
  bool sensorOnly = false, compilersOnly = false;
  app.add_flag("--sensor-evidence", sensorOnly, "only the sensor_evidence table (sampling vs exact on camera answers)");
  app.add_flag("--compilers", compilersOnly, "only the knowledge compilers' table (OBDD, d-DNNF, auto)");
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  if (quick) {
    maxGrid = std::min(maxGrid, 9);
    maxHmm = std::min(maxHmm, 1000);
  }

  if (sensorOnly) return sensorEvidenceTable();
  if (compilersOnly) {
    compilerTable(quick);
    return 0;
  }

  // ---- 1. ProbLog2's benchmark programs through reader, grounder and exact backend ----
  std::printf("== ProbLog2's benchmark programs (%s): exact backend (compiler auto, order auto) ==\n", dir.c_str());
  std::printf("ProbLog2 ms = its in-process time from bench/README.md (faster backend); speed-up = that / our "
              "read+ground+compile+eval\n");
  const auto expected = readExpected(fs::path(dir) / "expected.tsv");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".pl") files.push_back(e.path());
  auto familyKey = [](const fs::path& p) {
    // family, then the numbers in the name numerically
    std::string s = p.stem().string();
    std::string fam = s.substr(0, s.find('_'));
    std::vector<int> nums;
    std::regex num("[0-9]+");
    for (auto it = std::sregex_iterator(s.begin(), s.end(), num); it != std::sregex_iterator(); ++it)
      nums.push_back(std::stoi(it->str()));
    return std::make_pair(fam, nums);
  };
  std::sort(files.begin(), files.end(), [&](const fs::path& a, const fs::path& b) { return familyKey(a) < familyKey(b); });
  printHeader(true);
  for (const auto& file : files) {
    if (!only.empty() && !std::regex_search(file.stem().string(), std::regex(only))) continue;
    Row row;
    row.name = file.stem().string();
    try {
      semap::logic::Program program;
      semap::DiagnosticSink sink;
      auto t0 = Clock::now();
      const bool ok = program.loadFile(file.string(), sink);
      row.read = since(t0);
      if (!ok) {
        std::ostringstream os;
        sink.render(os);
        row.error = "read: " + os.str();
        printRow(row, true);
        continue;
      }
      t0 = Clock::now();
      const GroundProgram gp = program.ground();
      row.ground = since(t0);
      runExact(gp, row);
      auto ef = expected.find(file.filename().string());
      if (ef != expected.end() && !gp.queries.empty()) {
        auto eq = ef->second.find(gp.queries[0].name);
        if (eq != ef->second.end()) row.expected = eq->second;
      }
    } catch (const semap::Error& e) {
      row.error = e.what();
    }
    printRow(row, true);
  }

  // ---- 2. generated programs past ProbLog2's reach ----
  std::printf("\n== Generated ground programs (no read/ground): grid reachability and weather HMMs ==\n");
  std::printf("recomp/re = (compile + eval) / re-eval after changing every fact's probability\n");
  printHeader(false);
  for (int n = 4; n <= maxGrid; n += (n < 10 ? 1 : 2)) {
    semap::Rng rng = semap::Seeder(1).stream("grid", static_cast<uint64_t>(n));
    Row row;
    row.name = "grid_" + std::to_string(n) + "g";
    const auto t0 = Clock::now();
    const GroundProgram gp = gridProgram(n, rng);
    row.ground = since(t0);
    runExact(gp, row);
    printRow(row, false);
  }
  for (int t : {10, 100, 1000, 5000, 20000}) {
    if (t > maxHmm) break;
    semap::Rng rng = semap::Seeder(1).stream("hmm", static_cast<uint64_t>(t));
    Row row;
    row.name = "hmm_" + std::to_string(t) + "g";
    const auto t0 = Clock::now();
    const GroundProgram gp = hmmProgram(t, rng);
    row.ground = since(t0);
    runExact(gp, row);
    printRow(row, false);
  }

  // ---- 3. variable orders ----
  std::printf("\n== Variable orders: compile ms / BDD nodes swept (limit 1M nodes) ==\n");
  std::printf("%-12s %22s %22s %22s %22s %22s\n", "program", "topdown", "force", "dfs", "index", "groups");
  std::vector<std::pair<std::string, GroundProgram>> orderCases;
  for (int n : {5, 6, 7, 8, 9}) {
    if (n > maxGrid) break;
    semap::Rng rng = semap::Seeder(1).stream("grid", static_cast<uint64_t>(n));
    orderCases.emplace_back("grid_" + std::to_string(n) + "g", gridProgram(n, rng));
  }
  for (int t : {200, 1000}) {
    semap::Rng rng = semap::Seeder(1).stream("hmm", static_cast<uint64_t>(t));
    orderCases.emplace_back("hmm_" + std::to_string(t) + "g", hmmProgram(t, rng));
  }
  for (int n : {16, 24, 32, 40}) orderCases.emplace_back("sensor_" + std::to_string(n), sensorProgram(n));
  for (const auto& [name, gp] : orderCases) {
    std::printf("%-12s", name.c_str());
    for (const char* order : {"topdown", "force", "dfs", "index", "groups"}) {
      Row row;
      auto ex = makeExact(order, "obdd");
      semap::ParamSet ps(ex.parameters());
      ps.set("order", std::string(order));
      ps.set("compiler", std::string("obdd"));
      ps.set("max_nodes", int64_t{1000000});
      ex.configure(ps);
      try {
        const auto t0 = Clock::now();
        ex.prepare(gp);
        const double c = since(t0);
        ex.marginals({});
        char buf[64];
        std::snprintf(buf, sizeof buf, "%s / %zu", ms(c).c_str(), ex.stats().circuitNodes);
        std::printf(" %22s", buf);
      } catch (const semap::Error&) {
        std::printf(" %22s", "> 1M nodes");
      }
    }
    std::printf("\n");
  }

  // ---- 4. knowledge compilers ----
  compilerTable(quick);

  // ---- 5. sampling ----
  std::printf("\n== Sampling backend: 200000 worlds, %d thread(s) ==\n", semap::parallel::threads());
  std::printf("%-12s %-11s %10s %12s %12s %12s %10s\n", "program", "method", "ms", "worlds/s", "accepted", "P", "exact P");
  std::vector<std::pair<std::string, GroundProgram>> sampleCases;
  {
    semap::Rng rng = semap::Seeder(1).stream("grid", 8);
    sampleCases.emplace_back("grid_8g", gridProgram(8, rng));
    semap::Rng rng2 = semap::Seeder(1).stream("hmm", 10);
    sampleCases.emplace_back("hmm_10g", hmmProgram(10, rng2));
  }
  for (const auto& [name, gp] : sampleCases) {
    auto ex = makeExact("auto");
    ex.prepare(gp);
    const double exact = ex.marginals({}).marginals[0].probability;
    for (const char* method : {"likelihood", "rejection"}) {
      SamplingBackend s;
      semap::ParamSet ps(s.parameters());
      ps.set("samples", int64_t{200000});
      ps.set("method", std::string(method));
      s.configure(ps);
      s.setSeed(1);
      s.prepare(gp);
      try {
        semap::InferenceResult r;
        const double t = timeMedian(3, [&] { r = s.marginals({}); });
        std::printf("%-12s %-11s %10s %12.3g %12zu %6.4f±%.4f %10.4f\n", name.c_str(), method, ms(t).c_str(),
                    200000 / t, r.samples, r.marginals[0].probability, r.marginals[0].standardError, exact);
      } catch (const semap::Error& e) {
        std::printf("%-12s %-11s %s\n", name.c_str(), method, e.what());
      }
    }
  }
  std::printf("\n");
  return sensorEvidenceTable();
}
