// Collection: study.csv, study.json (statistics, per grid point, paired comparison), plots.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sail/common/errors.h"
#include "sail/scenarios/run_output.h"
#include "sail/studies/study.h"

namespace fs = std::filesystem;

namespace sail::study {

double percentile(std::vector<double> x, double p) {
  if (x.empty()) return NAN;
  std::sort(x.begin(), x.end());
  const double pos = p / 100.0 * (x.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  if (i + 1 >= x.size()) return x.back();
  return x[i] + (pos - i) * (x[i + 1] - x[i]);
}

Stats computeStats(std::vector<double> x) {
  x.erase(std::remove_if(x.begin(), x.end(), [](double v) { return !std::isfinite(v); }), x.end());
  Stats s;
  s.n = static_cast<int>(x.size());
  if (x.empty()) {
    s.mean = s.std = s.min = s.max = s.p5 = s.p50 = s.p95 = NAN;
    return s;
  }
  std::sort(x.begin(), x.end());
  double sum = 0;
  for (double v : x) sum += v;
  s.mean = sum / s.n;
  double ss = 0;
  for (double v : x) ss += (v - s.mean) * (v - s.mean);
  s.std = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : 0.0;
  s.min = x.front();
  s.max = x.back();
  s.p5 = percentile(x, 5);
  s.p50 = percentile(x, 50);
  s.p95 = percentile(x, 95);
  return s;
}

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s)
    o += c == '"' ? std::string("\"\"") : (c == '\n' ? std::string(" ") : std::string(1, c));
  return o + "\"";
}

nlohmann::json statsJson(const Stats& s) {
  auto j = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"n", s.n},        {"mean", j(s.mean)}, {"std", j(s.std)}, {"min", j(s.min)},
          {"max", j(s.max)}, {"p5", j(s.p5)},     {"p50", j(s.p50)}, {"p95", j(s.p95)}};
}

// Two-sided sign test p-value for k successes out of n (ties excluded by the caller).
double signTestP(int k, int n) {
  if (n == 0) return 1.0;
  const int m = std::min(k, n - k);
  double p = 0;
  for (int i = 0; i <= m; ++i)
    p += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) -
                  n * std::log(2.0));
  return std::min(1.0, 2 * p);
}

std::string groupLabel(const Plan& plan, const PlannedRun& r) {
  std::string s;
  for (size_t i = 0; i < plan.gridKeys.size() && i < r.values.size(); ++i) {
    const std::string v = r.values[i].second.yaml();
    s += (s.empty() ? "" : " ") +
         (plan.gridKeys[i] == "controllers" ? v : plan.gridKeys[i] + "=" + v);
  }
  return s.empty() ? "all" : s;
}

// The shared figure runner (no shell, complete PNGs only: sail/scenarios/run_output.h); a
// failed figure is recorded in \p failures.
void runGnuplot(const std::string& script, const std::string& png,
                std::vector<std::string>& failures) {
  const sail::FigureOutcome o = sail::drawGnuplotFigure(script, png);
  if (o.failed()) failures.push_back(o.message);
}

std::string gpHeader(int rows, int cols, int w, int h, const std::string& title) {
  std::ostringstream s;
  s << "set terminal pngcairo noenhanced size " << w << "," << h << " font 'Sans,9'\n"
    << "set output outfile\nset grid\nset key outside right top vertical font 'Sans,8' samplen 2\n"
    << "set lmargin 10\nset rmargin 18\n"
    << "set multiplot layout " << rows << "," << cols << " title " << sail::gnuplotString(title)
    << " font 'Sans,12'\n";
  return s.str();
}

struct MetricInfo {
  std::string name, label;
  double scale;
  bool logScale;
};

const std::vector<MetricInfo>& plotMetrics() {
  static const std::vector<MetricInfo> m{
      {"final_attitude_error_deg", "final attitude error [deg]", 1.0, false},
      {"settling_time_s", "settling time (error > 1 deg last) [s]", 1.0, false},
      {"b1_tip_velocity_rms_m_s", "residual b1-tip velocity RMS [mm/s]", 1e3, false},
      {"s1_velocity_rms_m_s", "residual s1 velocity RMS [mm/s]", 1e3, false},
      {"mean_vane_rate_deg_s", "mean vane rate [deg/s]", 1.0, false},
      {"peak_vane_rate_deg_s", "peak vane rate [deg/s]", 1.0, false}};
  return m;
}

// Reads series.csv: time, attitude error and b1-tip elastic speed.
bool readSeries(const std::string& path, std::vector<double>& t, std::vector<double>& err,
                std::vector<double>& b1) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  std::vector<std::string> hdr;
  int it = -1, ie = -1, ib = -1;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (hdr.empty()) {
      hdr = cells;
      for (size_t i = 0; i < hdr.size(); ++i) {
        if (hdr[i] == "time_s") it = static_cast<int>(i);
        if (hdr[i] == "att_error_deg") ie = static_cast<int>(i);
        if (hdr[i] == "b1_vel_e1_m_s") ib = static_cast<int>(i);
      }
      if (it < 0 || ie < 0 || ib < 0) return false;
      continue;
    }
    if (static_cast<int>(cells.size()) <= std::max({it, ie, ib + 2})) continue;
    t.push_back(std::strtod(cells[it].c_str(), nullptr));
    err.push_back(std::strtod(cells[ie].c_str(), nullptr));
    double s2 = 0;
    for (int k = 0; k < 3; ++k) {
      const double v = std::strtod(cells[ib + k].c_str(), nullptr);
      s2 += v * v;
    }
    b1.push_back(std::sqrt(s2));
  }
  return !t.empty();
}

// What the plots are made from: the runs, their results, one label per grid point.
struct PlotInputs {
  const Plan& plan;
  const std::vector<RunResult>& results;
  const std::vector<bool>& have;
  const fs::path& plotDir;
  std::vector<std::string> labels;
  std::vector<std::string>* failures;  // figures that failed
  bool ok(const PlannedRun& r) const {
    return have[r.index] && results[r.index].status == RunStatus::Completed;
  }
};

// Histograms per metric, one curve per grid point.
void plotHistograms(const PlotInputs& in) {
  const Plan& plan = in.plan;
  const auto& results = in.results;
  const fs::path& plotDir = in.plotDir;
  const auto& labels = in.labels;
  const int G = static_cast<int>(plan.gridPoints);  // <= kMaxRuns (planStudy)
  auto ok = [&](const PlannedRun& r) { return in.ok(r); };
  const auto& ms = plotMetrics();
  const std::string png = (plotDir / "histograms.png").string();
  std::string s = gpHeader(3, 2, 1400, 1300, "Study: metric histograms per grid point");
  for (const auto& m : ms) {
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& r : plan.runs)
      if (ok(r)) {
        const double v = results[r.index].metrics.at(m.name) * m.scale;
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
      }
    if (!std::isfinite(lo)) continue;
    // Every run has the same value: one bar in the middle of a +-5 % axis (not an axis 1e-6
    // wide whose tics all read the same number), and the value in the title.
    const bool constant = hi <= lo;
    const double value = lo;
    if (constant) {
      const double d = lo != 0 ? 0.05 * std::abs(lo) : 1.0;
      lo -= d, hi += d;
    }
    const int nb = 30;
    std::vector<std::vector<int>> counts(G, std::vector<int>(nb, 0));
    for (const auto& r : plan.runs)
      if (ok(r)) {
        const double v = results[r.index].metrics.at(m.name) * m.scale;
        if (!std::isfinite(v)) continue;
        const int b = std::min(nb - 1, static_cast<int>((v - lo) / (hi - lo) * nb));
        ++counts[r.gridPoint][b];
      }
    // An empty bin each side (the steps come down to 0 inside the frame), integer tics.
    std::ostringstream d;
    int most = 1;
    const double bw = (hi - lo) / nb;
    for (int b = -1; b <= nb; ++b) {
      d << num(lo + (b + 0.5) * bw);
      for (int g = 0; g < G; ++g) {
        const int n = b >= 0 && b < nb ? counts[g][b] : 0;
        most = std::max(most, n);
        d << ' ' << n;
      }
      d << '\n';
    }
    const std::string df = (plotDir / "data" / ("hist_" + m.name + ".dat")).string();
    writeFileAtomically(df, d.str());
    s += "set title " +
         sail::gnuplotString(m.label + (constant ? " (every run: " + num(value) + ")" : "")) +
         "\nset xlabel '" + m.label + "'\nset ylabel 'runs'\nset xrange [" + num(lo - 2 * bw) +
         ":" + num(hi + 2 * bw) +
         "]\nset yrange [0:*]\nset offsets 0, 0, graph 0.08, 0\nset ytics " +
         (most <= 5    ? std::string("1")
          : most <= 10 ? std::string("2")
                       : std::string("autofreq")) +
         "\nplot ";
    for (int g = 0; g < G; ++g)
      s += std::string(g ? ", " : "") + sail::gnuplotFileName(df, png) +
           " using 1:" + std::to_string(g + 2) + " with histeps lw 2 title " +
           sail::gnuplotString(labels[g]);
    s += "\n";
  }
  s += "unset multiplot\n";
  runGnuplot(s, png, *in.failures);
}

// Metrics versus each numeric parameter column.
void plotMetricsVersusParameters(const PlotInputs& in) {
  const Plan& plan = in.plan;
  const auto& results = in.results;
  const fs::path& plotDir = in.plotDir;
  const auto& labels = in.labels;
  const int G = static_cast<int>(plan.gridPoints);  // <= kMaxRuns (planStudy)
  auto ok = [&](const PlannedRun& r) { return in.ok(r); };
  std::ostringstream d;
  std::vector<int> numericCols;
  std::vector<std::string> colNames;
  std::vector<std::pair<double, double>> range;  // of each column over the runs
  for (const auto& r : plan.runs) {
    if (!ok(r)) continue;
    d << r.gridPoint;
    std::vector<double> cols;
    for (const auto& [k, v] : r.values) {
      if (v.numbers.empty()) cols.push_back(NAN);
      for (double x : v.numbers) cols.push_back(x);
    }
    for (double x : cols) d << ' ' << (std::isfinite(x) ? num(x) : "NaN");
    if (range.size() < cols.size()) range.resize(cols.size(), {INFINITY, -INFINITY});
    for (size_t i = 0; i < cols.size(); ++i)
      if (std::isfinite(cols[i]))
        range[i] = {std::min(range[i].first, cols[i]), std::max(range[i].second, cols[i])};
    for (const auto& m : plotMetrics())
      d << ' ' << num(results[r.index].metrics.at(m.name) * m.scale);
    d << '\n';
    if (colNames.empty()) {
      for (const auto& [k, v] : r.values) {
        if (v.numbers.empty())
          colNames.push_back("");
        else if (v.numbers.size() == 1)
          colNames.push_back(k);
        else
          for (int i = 0; i < static_cast<int>(v.numbers.size()); ++i)
            colNames.push_back(k + "[" + std::to_string(i) + "]");
      }
    }
  }
  const std::string df = (plotDir / "data" / "scatter.dat").string();
  writeFileAtomically(df, d.str());
  const int nCols = static_cast<int>(colNames.size());
  for (int c = 0; c < nCols; ++c) {
    if (colNames[c].empty() || colNames[c] == "sensors.seed") continue;
    // A parameter every run has the same value of: nothing to plot the metrics against.
    if (c < static_cast<int>(range.size()) && !(range[c].second > range[c].first)) continue;
    std::string safe = colNames[c];
    for (char& ch : safe)
      if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '.') ch = '_';
    const std::string png = (plotDir / ("vs_" + safe + ".png")).string();
    // Margins inside the frame (5 % of the data range each side): no point on an axis.
    std::string s = gpHeader(2, 2, 1400, 1000, "Study: metrics versus " + colNames[c]) +
                    "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n";
    const int pc = c + 2;
    for (int mi : {0, 1, 2, 3}) {
      const auto& m = plotMetrics()[mi];
      const int mc = 2 + nCols + mi;
      s += "set title '" + m.label + "'\nset xlabel " + sail::gnuplotString(colNames[c]) +
           "\nset ylabel ''\nplot ";
      for (int g = 0; g < G; ++g)
        s += std::string(g ? ", " : "") + sail::gnuplotFileName(df, png) + " using " +
             std::to_string(pc) + ":($1==" + std::to_string(g) + " ? $" + std::to_string(mc) +
             " : 1/0) with points pt 7 ps 0.5 title " + sail::gnuplotString(labels[g]);
      s += "\n";
    }
    s += "unset multiplot\n";
    runGnuplot(s, png, *in.failures);
  }
}

// 1, 2 or 5 times a power of ten, at most \p v: the moving-RMS window of a run's speed.
double niceWindow(double v) {
  if (!(v > 0)) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= v * (1 + 1e-12)) return m * p;
  return p;
}

// The envelope data of grid point g (time, error 5/50/95 %, b1 speed RMS 5/50/95 %, runs):
// the b1-tip speed of each run as RMS over a moving window of 1/20 of the run (\p window, the
// last one used), so that the band is the runs' spread, not the oscillation's.
std::string envelopeData(const PlotInputs& in, int g, double& window) {
  std::map<long long, std::pair<std::vector<double>, std::vector<double>>> at;
  for (const auto& r : in.plan.runs) {
    if (r.gridPoint != g || !in.ok(r)) continue;
    std::vector<double> t, e, b;
    if (!readSeries(r.dir + "/series.csv", t, e, b)) continue;
    window = niceWindow(t.back() / 20);
    const std::vector<double> rms = sail::calcMovingRms(t, b, window);
    for (size_t i = 0; i < t.size(); ++i) {
      auto& slot = at[std::llround(t[i] * 1000)];
      slot.first.push_back(e[i]);
      slot.second.push_back(rms[i] * 1e3);
    }
  }
  std::ostringstream d;
  for (const auto& [tk, v] : at)
    d << num(tk / 1000.0) << ' ' << num(percentile(v.first, 5)) << ' '
      << num(percentile(v.first, 50)) << ' ' << num(percentile(v.first, 95)) << ' '
      << num(percentile(v.second, 5)) << ' ' << num(percentile(v.second, 50)) << ' '
      << num(percentile(v.second, 95)) << ' ' << v.first.size() << '\n';
  return d.str();
}

// Envelopes over time: the median of each grid point and its 5-95 % range where it has >= 5
// runs (column 8). Each grid point in its own colour; with one grid point the range is a
// filled band, with several its edges are thin dashed lines of that colour (translucent bands
// of several grid points blend into one grey band where they overlap).
void plotEnvelopes(const PlotInputs& in) {
  const int G = static_cast<int>(in.plan.gridPoints);  // <= kMaxRuns (planStudy)
  std::vector<std::string> files(G);
  double window = 0;
  for (int g = 0; g < G; ++g) {
    files[g] = (in.plotDir / "data" / ("envelope_" + std::to_string(g) + ".dat")).string();
    writeFileAtomically(files[g], envelopeData(in, g, window));
  }
  const std::string png = (in.plotDir / "envelope.png").string();
  static const char* kColors[] = {"#9400d3", "#009e73", "#56b4e9", "#e69f00",
                                  "#d55e00", "#0072b2", "#cc79a7", "#555555"};
  auto panel = [&](const std::string& title, const std::string& ylabel, int c0, bool logy) {
    std::string p = std::string(logy ? "set logscale y\n" : "unset logscale y\n") + "set title " +
                    sail::gnuplotString(title) + "\nset xlabel 'time [s]'\nset ylabel '" + ylabel +
                    "'\nset style fill transparent solid 0.2 noborder\nplot ";
    for (int g = 0; g < G; ++g) {
      const std::string f = sail::gnuplotFileName(files[g], png);
      const std::string lc = std::string(" lc rgb '") + kColors[g % 8] + "'";
      auto col = [&](int c) { return "($8>=5?$" + std::to_string(c) + ":1/0)"; };
      p += std::string(g ? ", " : "") + f + " using 1:" + std::to_string(c0 + 1) +
           " with lines lw 2" + lc + " title " + sail::gnuplotString(in.labels[g] + " (median)");
      if (G == 1)
        p += ", " + f + " using 1:" + col(c0) + ":" + col(c0 + 2) + " with filledcurves" + lc +
             " title '5-95 %'";
      else
        for (int c : {c0, c0 + 2})
          p += ", " + f + " using 1:" + col(c) + " with lines lw 0.8 dt 2" + lc + " notitle";
    }
    return p + "\n";
  };
  std::string s = gpHeader(1, 2, 1400, 550,
                           "Study: median across the runs of each grid point (lines), 5-95 % "
                           "range (dashed, or band) where it has >= 5 runs");
  s += panel("principal attitude error", "[deg]", 2, false);
  s += panel("b1-tip elastic speed, RMS over a moving " + num(window) + " s window", "[mm/s]", 5,
             true);
  s += "unset multiplot\n";
  runGnuplot(s, png, *in.failures);
}

// The study's figures; returns those that failed ("figure <png> failed: <reason>").
std::vector<std::string> makePlots(const Plan& plan, const std::vector<RunResult>& results,
                                   const std::vector<bool>& have, const fs::path& plotDir) {
  fs::create_directories(plotDir / "data");
  std::vector<std::string> failures;
  PlotInputs in{plan,
                results,
                have,
                plotDir,
                std::vector<std::string>(static_cast<size_t>(plan.gridPoints)),
                &failures};
  for (const auto& r : plan.runs) in.labels[r.gridPoint] = groupLabel(plan, r);
  plotHistograms(in);
  plotMetricsVersusParameters(in);
  plotEnvelopes(in);
  return failures;
}

// The study's runs with the results read so far (have[i]: run i has a result).
struct Collected {
  const Plan& plan;
  std::vector<RunResult>& results;  // not const: metric look-ups below insert missing ones as 0
  const std::vector<bool>& have;
  const std::vector<std::string>& unreadable;  // non-empty: result.json unreadable (why)
};

// The unit of a varied key's column, from its name: the scenario keys carry it as a suffix
// (docs/scenarios.md), the sail description's keys are SI by their leaf name
// (fem_export/sails/*.yaml). "" when it is not known or has none.
std::string columnUnit(std::string key) {
  if (const auto b = key.find('['); b != std::string::npos) key.erase(b);  // "key[0]"
  static const std::vector<std::pair<std::string, std::string>> scenarioKeys{
      {"gains.k", "N m"},       {"gains.k_prime", "N m s/rad"},
      {"gains.k_v", "N s/m"},   {"dynamics.initial_modal_rate", "kg^1/2 m/s"},
      {"sun.direction_I", "-"}, {"allocation.w1", "-"},
      {"allocation.w2", "-"},   {"simulation.accuracy", "-"}};
  for (const auto& [k, u] : scenarioKeys)
    if (key == k) return u;
  const std::string leaf = key.substr(key.rfind('.') + 1);
  auto ends = [&](const std::string& s) {
    return leaf.size() > s.size() && leaf.compare(leaf.size() - s.size(), s.size(), s) == 0;
  };
  if (key.rfind("sail.", 0) != 0) {
    for (const auto& [suffix, u] :
         std::vector<std::pair<std::string, std::string>>{{"_deg_s", "deg/s"},
                                                          {"_m_s", "m/s"},
                                                          {"_deg", "deg"},
                                                          {"_hz", "Hz"},
                                                          {"_Pa", "Pa"},
                                                          {"_s", "s"}})
      if (ends(suffix)) return u;
    return "";
  }
  static const std::vector<std::pair<std::string, std::string>> sailLeaves{
      {"side", "m"},
      {"area", "m^2"},
      {"second_moment", "m^4"},
      {"torsion_constant", "m^4"},
      {"youngs_modulus", "Pa"},
      {"poisson_ratio", "-"},
      {"density", "kg/m^3"},
      {"thickness", "m"},
      {"centroid_von_mises", "Pa"},
      {"mass", "kg"},
      {"inertia", "kg m^2"},
      {"leg", "m"},
      {"pressure", "N/m^2"},
      {"elements", "-"},
      {"divisions", "-"}};
  for (const auto& [l, u] : sailLeaves)
    if (leaf == l) return u;
  return "";
}

// study.csv: one row per run with its values, status and metrics. The header names each
// varied key with its unit ("sail.pretension.centroid_von_mises [Pa]"); the metrics carry
// theirs in the name, in SI units (b1_tip_velocity_rms_m_s is in m/s; the tables of
// monte_carlo_report.py print mm/s).
std::string studyCsv(const Collected& c) {
  const Plan& plan = c.plan;
  std::ostringstream csv;
  csv << "index,sample,grid_point,seed";
  for (const auto& col : plan.columns) {
    const std::string unit = columnUnit(col);
    csv << ',' << csvField(unit.empty() ? col : col + " [" + unit + "]");
  }
  csv << ",status,reason";
  for (const auto& m : metricNames()) csv << ',' << m;
  csv << ",wall_time_s\n";
  for (size_t i = 0; i < plan.runs.size(); ++i) {
    const PlannedRun& r = plan.runs[i];
    csv << r.index << ',' << r.sample << ',' << r.gridPoint << ',' << r.seed;
    for (const auto& [k, v] : r.values) {
      if (v.numbers.empty()) csv << ',' << csvField(v.text);
      for (double x : v.numbers) csv << ',' << num(x);
    }
    const RunResult& res = c.results[i];
    const bool have = c.have[i];
    const std::string& bad = c.unreadable[i];
    csv << ','
        << (have          ? toString(res.status)
            : bad.empty() ? "missing"
                          : "unreadable")
        << ',' << csvField(have ? res.reason : bad);
    for (const auto& m : metricNames()) {
      const auto it = res.metrics.find(m);
      csv << ',' << (have && it != res.metrics.end() ? num(it->second) : "");
    }
    csv << ',' << (have ? num(res.wallTime) : "") << '\n';
  }
  return csv.str();
}

// Statistics of every metric over the completed runs among idx, and of the wall time over all
// finished ones.
nlohmann::json metricStats(const Collected& c, const std::vector<int>& idx) {
  nlohmann::json j;
  for (const auto& m : metricNames()) {
    std::vector<double> x;
    for (int i : idx)
      if (c.have[i] && c.results[i].status == RunStatus::Completed)
        x.push_back(c.results[i].metrics[m]);
    j[m] = statsJson(computeStats(x));
  }
  std::vector<double> w;
  for (int i : idx)
    if (c.have[i]) w.push_back(c.results[i].wallTime);
  j["wall_time_s"] = statsJson(computeStats(w));
  return j;
}

// Run counts by status among idx.
void addCounts(const Collected& c, const std::vector<int>& idx, nlohmann::json& j) {
  int done = 0, f = 0, miss = 0, bad = 0;
  for (int i : idx) {
    if (!c.have[i])
      (c.unreadable[i].empty() ? miss : bad)++;
    else if (c.results[i].status == RunStatus::Completed)
      ++done;
    else
      ++f;
  }
  j["runs"] = static_cast<int>(idx.size());
  j["completed"] = done;
  j["failed"] = f;
  j["unreadable"] = bad;
  j["missing"] = miss;
}

// Per grid point: its label, values, counts and statistics.
nlohmann::json gridPointJson(const Collected& c, int g) {
  const Plan& plan = c.plan;
  std::vector<int> idx;
  for (size_t i = 0; i < plan.runs.size(); ++i)
    if (plan.runs[i].gridPoint == g) idx.push_back(static_cast<int>(i));
  nlohmann::json gj;
  gj["grid_point"] = g;
  gj["label"] = groupLabel(plan, plan.runs[idx.front()]);
  for (size_t k = 0; k < plan.gridKeys.size(); ++k)
    gj["values"][plan.gridKeys[k]] = plan.runs[idx.front()].values[k].second.yaml();
  addCounts(c, idx, gj);
  gj["metrics"] = metricStats(c, idx);
  return gj;
}

// Paired comparison on the same samples (same seeds when the study is paired): grid point g
// against grid point 0.
nlohmann::json pairedJson(const Collected& c, int g) {
  const Plan& plan = c.plan;
  auto& results = c.results;
  nlohmann::json pj;
  pj["reference"] = groupLabel(plan, plan.runs[0]);
  pj["other"] = groupLabel(plan, plan.runs[static_cast<size_t>(g) * plan.samples]);
  for (const auto& m : metricNames()) {
    if (m == "sim_time_s") continue;
    std::vector<double> diff, ratio;
    int less = 0, greater = 0;
    for (int s = 0; s < plan.samples; ++s) {
      const int a = s, b = static_cast<int>(g * plan.samples + s);
      if (!c.have[a] || !c.have[b] || results[a].status != RunStatus::Completed ||
          results[b].status != RunStatus::Completed)
        continue;
      const double x = results[a].metrics[m], y = results[b].metrics[m];
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      diff.push_back(y - x);
      if (x != 0) ratio.push_back(y / x);
      if (y < x) ++less;
      if (y > x) ++greater;
    }
    nlohmann::json mj;
    mj["pairs"] = static_cast<int>(diff.size());
    mj["difference_other_minus_reference"] = statsJson(computeStats(diff));
    mj["ratio_other_over_reference"] = statsJson(computeStats(ratio));
    mj["fraction_other_smaller"] =
        diff.empty() ? nlohmann::json(nullptr) : nlohmann::json(double(less) / diff.size());
    mj["sign_test_p_two_sided"] = signTestP(less, less + greater);
    pj["metrics"][m] = mj;
  }
  return pj;
}

// study.json: counts, statistics, failures, per grid point and paired comparisons.
nlohmann::json studyJson(const Collected& c) {
  const Plan& plan = c.plan;
  const size_t n = plan.runs.size();
  nlohmann::json sj;
  sj["study_dir"] = plan.studyDir;
  sj["fingerprint"] = plan.fingerprint;
  sj["grid_points"] = plan.gridPoints;
  sj["samples_per_grid_point"] = plan.samples;
  std::vector<int> all(n);
  for (size_t i = 0; i < n; ++i) all[i] = static_cast<int>(i);
  addCounts(c, all, sj);
  sj["metrics"] = metricStats(c, all);
  for (size_t i = 0; i < n; ++i)
    if (c.have[i] && c.results[i].status != RunStatus::Completed)
      sj["failures"].push_back({{"index", i}, {"reason", c.results[i].reason}});
  for (size_t i = 0; i < n; ++i)
    if (!c.unreadable[i].empty())
      sj["unreadable_results"].push_back({{"index", i}, {"reason", c.unreadable[i]}});
  if (plan.gridPoints > 1) {
    for (int g = 0; g < plan.gridPoints; ++g) sj["grid"].push_back(gridPointJson(c, g));
    if (plan.samples > 1)
      for (int g = 1; g < plan.gridPoints; ++g) sj["paired"].push_back(pairedJson(c, g));
  }
  return sj;
}

}  // namespace

int collect(const std::string& studyDir, bool plots, CollectTimes* times, int* unreadableCount) {
  const auto t0 = std::chrono::steady_clock::now();
  const Plan plan = readPlan(studyDir);
  const size_t n = plan.runs.size();
  std::vector<RunResult> results(n);
  std::vector<bool> have(n, false);
  std::vector<std::string> unreadable(n);
  int count = 0, bad = 0;
  for (size_t i = 0; i < n; ++i) {
    switch (readResultFile(plan.runs[i].dir, plan.runs[i].index, results[i], &unreadable[i])) {
      case ResultState::Ok:
        have[i] = true, ++count;
        break;
      case ResultState::Unreadable:
        ++bad;
        std::cerr << "collect: run " << plan.runs[i].index
                  << ": unreadable result: " << unreadable[i]
                  << "; the run is listed as 'unreadable' (a rerun of the study runs it again)\n";
        break;
      case ResultState::Missing:
        break;
    }
  }
  if (unreadableCount) *unreadableCount = bad;
  const auto t1 = std::chrono::steady_clock::now();

  const Collected c{plan, results, have, unreadable};
  writeFileAtomically(plan.studyDir + "/study.csv", studyCsv(c));
  writeFileAtomically(plan.studyDir + "/study.json", studyJson(c).dump(2) + "\n");
  const auto t2 = std::chrono::steady_clock::now();
  std::vector<std::string> failedFigures;
  if (plots && count > 0)
    failedFigures = makePlots(plan, results, have, fs::path(plan.studyDir) / "plots");
  const auto t3 = std::chrono::steady_clock::now();
  if (times) {
    times->read = std::chrono::duration<double>(t1 - t0).count();
    times->write = std::chrono::duration<double>(t2 - t1).count();
    times->plots = std::chrono::duration<double>(t3 - t2).count();
  }
  if (!failedFigures.empty()) {  // study.csv and study.json are written; the figures are not
    std::string what;
    for (const std::string& f : failedFigures) what += (what.empty() ? "" : "; ") + f;
    throw sail::IoError(what);
  }
  return count;
}

}  // namespace sail::study
