// Trace files, summaries and plots (see trace.hpp).

#include "semap/coordinate/trace.hpp"

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iomanip>
#include <sstream>

#include "semap/core/error.hpp"
#include "semap/core/files.hpp"
#include "semap/core/log.hpp"

namespace semap::coordinate {

namespace {

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string partitionName(const std::vector<std::string>& names, int n) {
  return n >= 0 && n < static_cast<int>(names.size()) ? names[n] : "-";
}

}  // namespace

void writeTableFile(const std::string& path, const std::function<void(std::ostream&)>& write) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << std::setprecision(10);
    write(out);
  });
}

void writeStepCsv(const std::string& path, const world::WorldModel& world, const std::vector<std::string>& partitionNames,
                  const Trace& trace) {
  writeTableFile(path, [&](std::ostream& out) {
    const auto& cols = stepColumns();
    for (size_t c = 0; c < cols.size(); ++c) out << (c ? "," : "") << cols[c];
    out << "\n";
    for (const auto& r : trace.steps)
      for (size_t i = 0; i < world.objects.size(); ++i) {
        const int q = r.truePlacement.at(i);
        out << r.step << ',' << csvField(partitionName(partitionNames, r.partition)) << ',' << csvField(r.action) << ','
            << csvField(r.observation) << ',' << csvField(world.objects[i].name) << ','
            << csvField(q >= 0 ? world.placements[q].name : "-") << ',' << r.beliefTrue.at(i) << ','
            << r.hellinger.at(i) << ',' << csvField(r.commit.at(i).empty() ? "-" : r.commit[i]) << ','
            << (r.holding ? 1 : 0) << "\n";
      }
  });
}

void writeBeliefCsv(const std::string& path, const world::WorldModel& world, const Trace& trace) {
  writeTableFile(path, [&](std::ostream& out) {
    const auto& cols = beliefColumns();
    for (size_t c = 0; c < cols.size(); ++c) out << (c ? "," : "") << cols[c];
    out << "\n";
    for (const auto& r : trace.steps)
      for (size_t i = 0; i < r.belief.size() && i < world.objects.size(); ++i) {
        const auto& domain = world.objects[i].placements;
        for (size_t k = 0; k < r.belief[i].size() && k < domain.size(); ++k)
          out << r.step << ',' << csvField(world.objects[i].name) << ','
              << csvField(world.placements[static_cast<size_t>(domain[k])].name) << ',' << r.belief[i][k] << "\n";
      }
  });
}

void writeDecisionCsv(const std::string& path, const std::vector<std::string>& partitionNames, const Trace& trace) {
  writeTableFile(path, [&](std::ostream& out) {
    const auto& cols = decisionColumns();
    for (size_t c = 0; c < cols.size(); ++c) out << (c ? "," : "") << cols[c];
    out << "\n";
    for (const auto& d : trace.decisions)
      for (size_t n = 0; n < d.values.size(); ++n)
        out << d.step << ',' << csvField(partitionName(partitionNames, static_cast<int>(n))) << ',' << d.values[n]
            << ',' << (static_cast<int>(n) == d.selected ? 1 : 0) << ',' << (n < d.idle.size() && d.idle[n] ? 1 : 0)
            << "\n";
  });
}

TraceSummary summarize(const world::WorldModel& world, size_t numPartitions, const Trace& trace,
                       double recoveryThreshold) {
  TraceSummary s;
  const size_t K = world.objects.size();
  s.meanHellingerPerObject.assign(K, 0.0);
  s.finalHellinger.assign(K, 0.0);
  s.episodesPerPartition.assign(numPartitions, 0);
  s.stepsPerPartition.assign(numPartitions, 0);
  s.cameraAlarms = trace.cameraAlarms;
  s.cameraZ = trace.cameraZ;
  s.cameraRunZ = trace.cameraRunZ;
  s.cameraLooks = trace.cameraLooks;
  s.taskCompleted = trace.taskCompleted;
  s.taskCompletedStep = trace.taskCompletedStep;
  s.graspStep = trace.graspStep;
  s.liftedUpdates = trace.liftedUpdates;
  if (trace.steps.empty()) return s;
  s.steps = trace.steps.back().step;
  for (const auto& r : trace.steps) {
    for (size_t i = 0; i < K; ++i) s.meanHellingerPerObject[i] += r.hellinger[i];
    if (r.partition >= 0 && static_cast<size_t>(r.partition) < numPartitions) ++s.stepsPerPartition[r.partition];
  }
  for (size_t i = 0; i < K; ++i) {
    s.meanHellingerPerObject[i] /= static_cast<double>(trace.steps.size());
    s.meanHellinger += s.meanHellingerPerObject[i] / static_cast<double>(K);
    s.finalHellinger[i] = trace.steps.back().hellinger[i];
  }
  for (const auto& d : trace.decisions)
    if (d.selected >= 0 && static_cast<size_t>(d.selected) < numPartitions) ++s.episodesPerPartition[d.selected];

  // Recovery after each change of an object's true placement.
  for (size_t k = 1; k < trace.steps.size(); ++k)
    for (size_t i = 0; i < K; ++i) {
      if (trace.steps[k].truePlacement[i] == trace.steps[k - 1].truePlacement[i]) continue;
      if (trace.steps[k - 1].holding || trace.steps[k].holding) continue;  // the robot carried it
      Recovery rec;
      rec.step = trace.steps[k].step;
      rec.object = static_cast<int>(i);
      rec.before = trace.steps[k - 1].hellinger[i];
      for (size_t m = k; m < trace.steps.size(); ++m) {
        if (m > k && trace.steps[m].truePlacement[i] != trace.steps[m - 1].truePlacement[i]) break;
        rec.peak = std::max(rec.peak, trace.steps[m].hellinger[i]);
        if (trace.steps[m].hellinger[i] <= recoveryThreshold) {
          rec.stepsToRecover = trace.steps[m].step - rec.step;
          break;  // later rises (decay, other moves' confusion) are not this change's peak
        }
      }
      s.recoveries.push_back(rec);
    }
  return s;
}

bool gnuplotAvailable() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

bool drawPlots(const std::string& folder, const std::vector<PlotSpec>& plots) {
  if (plots.empty()) return true;
  if (!gnuplotAvailable()) {
    log::warn("gnuplot not found: no plots drawn in {} (install gnuplot-nox)", folder);
    return false;
  }
  // paths in the script are the folder's own, and gnuplot runs in it: the
  // folder can be moved and re-plotted (cd FOLDER && gnuplot plots.gp)
  const std::string scriptPath = folder + "/plots.gp";
  writeFileAtomically(scriptPath, [&](std::ostream& gp) {
    gp << "# generated by semap: the plots of this run (in this folder: gnuplot plots.gp)\n";
    gp << "set key outside right\nset grid\n";
    for (const auto& p : plots) {
      for (const char* format : {"png", "svg"}) {
        if (std::string(format) == "png")
          gp << "set terminal pngcairo size 900,480 enhanced font ',10'\n";
        else
          gp << "set terminal svg size 900,480 enhanced dynamic font 'sans,10'\n";
        gp << "set output '" << p.stem << "." << format << "'\n";
        gp << "set title \"" << p.title << "\" noenhanced\n";
        // the x label is a name (a parameter's: 'move_cost' is no subscript; audit S
        // found "move" with "c" below), the y label may be markup (V_n(b^n))
        gp << "set xlabel '" << p.xlabel << "' noenhanced\nset ylabel '" << p.ylabel << "'\n";
        // x spans the data, not the next tic (a 260-step run drawn to 300); error
        // bars at the ends get a margin instead of sitting on the frame
        gp << "set autoscale xfix\n"
           << (p.errorBars ? "set offsets graph 0.05, graph 0.05, 0, 0\n" : "set offsets 0, 0, 0, 0\n");
        if (p.ymax > p.ymin)
          gp << "set yrange [" << p.ymin << ":" << p.ymax << "]\n";
        else
          gp << "set autoscale y\n";
        gp << "plot ";
        for (size_t k = 0; k < p.series.size(); ++k) {
          if (k) gp << ", \\\n     ";
          gp << "'" << p.data << "' ";
          if (p.errorBars)
            gp << "using 1:" << 2 + 2 * k << ":" << 3 + 2 * k << " with yerrorlines";
          else
            gp << "using 1:" << 2 + k << (p.points ? " with linespoints pt 7 ps 0.5" : " with lines lw 2");
          gp << " title '" << p.series[k] << "' noenhanced";
        }
        gp << "\nunset output\n";
      }
    }
  });
  const std::string command = "cd '" + folder + "' && gnuplot plots.gp >plots.log 2>&1";
  if (std::system(command.c_str()) != 0) {
    log::warn("gnuplot failed on {} (see {}/plots.log)", scriptPath, folder);
    return false;
  }
  return true;
}

std::vector<PlotSpec> tracePlots(const std::string& folder, const world::WorldModel& world,
                                 const std::vector<std::string>& partitionNames, const Trace& trace,
                                 const std::string& label) {
  writeTableFile(folder + "/hellinger.dat", [&](std::ostream& out) {
    out << "# step";
    for (const auto& o : world.objects) out << ' ' << o.name;
    out << "\n";
    for (const auto& r : trace.steps) {
      out << r.step;
      for (double h : r.hellinger) out << ' ' << h;
      out << "\n";
    }
  });
  writeTableFile(folder + "/values.dat", [&](std::ostream& out) {
    out << "# decision_step";
    for (const auto& n : partitionNames) out << ' ' << n;
    out << "\n";
    for (const auto& d : trace.decisions) {
      out << d.step;
      for (double v : d.values) out << ' ' << v;
      out << "\n";
    }
  });
  std::vector<std::string> objects;
  for (const auto& o : world.objects) objects.push_back(o.name);
  std::vector<PlotSpec> plots;
  std::string a = label, b = label;
  const auto slash = label.find('/');
  if (slash != std::string::npos) {
    a = label.substr(0, slash);
    b = label.substr(slash + 1);
  }
  plots.push_back({"hellinger", a + ": Hellinger distance to the true placement (" + world.name + ")", "step",
                   "Hellinger distance", "hellinger.dat", objects, false, false, 0, 1});
  plots.push_back({"values", b + ": value of each partition's policy at decision steps", "step", "V_n(b^n)",
                   "values.dat", partitionNames, true, false, 0, 0});
  return plots;
}

}  // namespace semap::coordinate
