// The figures of a run and of several runs compared (gnuplot through sail/common/gnuplot.h).
// The data a figure shows are prepared here (columns found by header name, derived series such
// as the vane-plane rate and moving RMS) and given to gnuplot inline, as datablocks of its
// script: no temporary data file, and the script never depends on the CSV's column order.

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "sail/common/errors.h"
#include "sail/geometry/frames.h"
#include "sail/scenarios/run_output.h"

namespace sail {

const std::vector<double>& CsvTable::column(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end())
    throw sail::IoError(path + ": column '" + name + "' missing from the header");
  return columns[static_cast<size_t>(it - names.begin())];
}

CsvTable readCsvTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw sail::IoError(path + ": cannot open: " + std::strerror(errno));
  CsvTable t;
  t.path = path;
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (t.names.empty()) {
      t.names = cells;
      t.columns.assign(cells.size(), {});
      continue;
    }
    if (cells.size() != t.names.size())
      throw sail::IoError(path + ": line " + std::to_string(lineNo) + " has " +
                          std::to_string(cells.size()) + " values, the header " +
                          std::to_string(t.names.size()));
    for (size_t i = 0; i < cells.size(); ++i) {
      char* end = nullptr;
      const double v = std::strtod(cells[i].c_str(), &end);
      if (end == cells[i].c_str())
        throw sail::IoError(path + ": line " + std::to_string(lineNo) + ", column '" + t.names[i] +
                            "': '" + cells[i] + "' is not a number");
      t.columns[i].push_back(v);
    }
  }
  if (t.names.empty()) throw sail::IoError(path + ": no header row");
  return t;
}

std::vector<bool> findVaneSeamCrossings(const std::vector<double>& a1,
                                        const std::vector<double>& a2) {
  std::vector<bool> seam(a1.size(), false);
  for (size_t i = 1; i < a1.size() && i < a2.size(); ++i) {
    const double raw = std::abs(a1[i] - a1[i - 1]) + std::abs(a2[i] - a2[i - 1]);
    const double f1 = a1[i] > 0 ? a1[i] - 180 : a1[i] + 180;  // the same plane
    const double flipped = std::abs(f1 - a1[i - 1]) + std::abs(-a2[i] - a2[i - 1]);
    seam[i] = flipped < raw;
  }
  return seam;
}

std::vector<double> calcVanePlaneRateDegS(const std::vector<double>& t,
                                          const std::vector<double>& a1,
                                          const std::vector<double>& a2) {
  constexpr double kDeg = 3.14159265358979323846 / 180;
  std::vector<double> r(t.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 1; i < t.size(); ++i) {
    const double dt = t[i] - t[i - 1];
    if (!(dt > 0)) continue;
    const Eigen::Vector3d n = calcVaneNormal_K(a1[i] * kDeg, a2[i] * kDeg);
    const Eigen::Vector3d n0 = calcVaneNormal_K(a1[i - 1] * kDeg, a2[i - 1] * kDeg);
    r[i] = std::acos(std::min(1.0, std::abs(n.dot(n0)))) / kDeg / dt;
  }
  return r;
}

std::vector<double> calcMovingRms(const std::vector<double>& t, const std::vector<double>& v,
                                  double window) {
  const size_t n = std::min(t.size(), v.size());
  std::vector<double> out(n);
  double sum = 0;  // sum of v^2 over [j0, j1)
  size_t j0 = 0, j1 = 0;
  for (size_t i = 0; i < n; ++i) {
    while (j1 < n && t[j1] <= t[i] + 0.5 * window) sum += v[j1] * v[j1], ++j1;
    while (j0 < i && t[j0] < t[i] - 0.5 * window) sum -= v[j0] * v[j0], ++j0;
    out[i] = std::sqrt(std::max(0.0, sum) / static_cast<double>(j1 - j0));
  }
  return out;
}

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "NaN";
  char b[32];
  std::snprintf(b, sizeof b, "%.7g", v);
  return b;
}

std::string short3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

// Datablock $name of the given columns, a blank line (a break in gnuplot's lines) before each
// row i with breakBefore[i].
std::string datablock(const std::string& name, const std::vector<std::vector<double>>& cols,
                      const std::vector<bool>& breakBefore = {}) {
  std::string s = "$" + name + " << EOD\n";
  const size_t n = cols.empty() ? 0 : cols[0].size();
  for (size_t i = 0; i < n; ++i) {
    if (i < breakBefore.size() && breakBefore[i]) s += '\n';
    for (size_t c = 0; c < cols.size(); ++c) s += (c ? " " : "") + num(cols[c][i]);
    s += '\n';
  }
  return s + "EOD\n";
}

struct Panel {
  Panel(std::string t, std::string y, std::vector<std::string> p, bool log = false,
        std::string range = "")
      : title(std::move(t)),
        ylabel(std::move(y)),
        plots(std::move(p)),
        logy(log),
        yrange(std::move(range)) {}
  std::string title, ylabel;
  std::vector<std::string> plots;  // gnuplot plot elements
  bool logy;
  std::string yrange;  // "" = automatic
};

std::string panelScript(const Panel& p) {
  std::string s = std::string(p.logy ? "set logscale y\n" : "unset logscale y\n") + "set title " +
                  gnuplotString(p.title) + "\nset ylabel " + gnuplotString(p.ylabel) + "\n";
  s += p.yrange.empty() ? "set autoscale y\n" : "set yrange [" + p.yrange + "]\n";
  s += "plot ";
  for (size_t i = 0; i < p.plots.size(); ++i) s += (i ? ", " : "") + p.plots[i];
  return s + "\n";
}

// Page set-up: the keys outside the plots at the right, in a margin of the same width in every
// panel (the time axes line up).
std::string figureHeader(int rows, int cols, int w, int h, const std::string& title) {
  std::ostringstream s;
  s << "set terminal pngcairo noenhanced size " << w << "," << h << " font 'Sans,9'\n"
    << "set output outfile\nset grid\nset key outside right top vertical font 'Sans,8' "
       "samplen 2\nset lmargin 10\nset rmargin 17\nset xlabel 'time [s]'\nset multiplot layout "
    << rows << "," << cols << " title " << gnuplotString(title) << " font 'Sans,12'\n";
  return s.str();
}

std::string curve(const std::string& block, int col, const std::string& title,
                  const std::string& style = "lw 1.5", bool positiveOnly = false) {
  const std::string c = std::to_string(col);
  return "$" + block + " using 1:" + (positiveOnly ? "($" + c + ">0?$" + c + ":1/0)" : c) +
         " with lines " + style + " title " + gnuplotString(title);
}

// The columns of the run's data block ($ts) and what they are.
struct RunBlock {
  std::vector<std::vector<double>> cols;
  int add(std::vector<double> c) {
    cols.push_back(std::move(c));
    return static_cast<int>(cols.size());  // gnuplot's 1-based column
  }
};

std::vector<double> scaled(const std::vector<double>& v, double s) {
  std::vector<double> r(v);
  for (double& x : r) x *= s;
  return r;
}

// An elastic x1-x2-x3 panel: components that are round-off beside the largest are not drawn
// (named in the title instead).
Panel xyzPanel(const CsvTable& t, RunBlock& b, const std::string& title, const std::string& base,
               const std::string& unit, const std::string& ylabel) {
  double amp[3], largest = 0;
  for (int i = 0; i < 3; ++i) {
    amp[i] = 0;
    for (double x : t.column(base + std::to_string(i + 1) + "_" + unit))
      amp[i] = std::max(amp[i], std::abs(x));
    largest = std::max(largest, amp[i]);
  }
  Panel p{title, ylabel, {}};
  std::string dropped;
  for (int i = 0; i < 3; ++i) {
    const std::string x = "x" + std::to_string(i + 1);
    if (largest > 0 && amp[i] < 1e-9 * largest) {
      dropped += (dropped.empty() ? "" : ", ") + x;
      continue;
    }
    const int c = b.add(scaled(t.column(base + std::to_string(i + 1) + "_" + unit), 1e3));
    p.plots.push_back(curve("ts", c, x));
  }
  if (!dropped.empty()) p.title += " (" + dropped + ": round-off < 1e-9 of the largest, not drawn)";
  return p;
}

// Panels (c)-(g): one per vane (seam crossings not joined), then the vane-plane rate.
std::string vanePanels(const CsvTable& t, RunBlock& b, const RunFigureOptions& opt) {
  const auto& time = t.column("time_s");
  std::string s;
  std::vector<double> worst(time.size(), std::numeric_limits<double>::quiet_NaN());
  const char* letter[4] = {"c", "d", "e", "f"};
  for (int v = 1; v <= 4; ++v) {
    const auto& a1 = t.column("alpha1_v" + std::to_string(v) + "_deg");
    const auto& a2 = t.column("alpha2_v" + std::to_string(v) + "_deg");
    const std::string name = "v" + std::to_string(v);
    s += datablock(name, {time, a1, a2}, findVaneSeamCrossings(a1, a2));
    const std::vector<double> r = calcVanePlaneRateDegS(time, a1, a2);
    for (size_t i = 0; i < r.size(); ++i)
      if (std::isfinite(r[i])) worst[i] = std::isfinite(worst[i]) ? std::max(worst[i], r[i]) : r[i];
    s += "set ytics 30\n" +
         panelScript({"(" + std::string(letter[v - 1]) + ") vane " + std::to_string(v) +
                          " angles (seam crossings (+-90, a2) -> (-+90, -a2), the same plane, "
                          "not joined)",
                      "[deg]",
                      {curve(name, 2, "alpha1", "lw 1.2 lc rgb '#1f77b4'"),
                       curve(name, 3, "alpha2", "lw 1.2 lc rgb '#e6730f'")},
                      false,
                      "-95:95"}) +
         "set ytics autofreq\n";
  }
  const int c = b.add(worst);
  // Keys (right of the plot): the rate, the limit or that there is none, the summary's peak.
  Panel p{"(g) vane-plane rotation rate per output step (largest vane)",
          "[deg/s]",
          {curve("ts", c, "rate", "lw 1 lc rgb '#404040'", true)},
          true};
  // The limit holds for each angle; the plane, |dn| = sqrt(cos^2 a2 da1^2 + da2^2), turns at
  // most sqrt(2) times as fast.
  const double lim = opt.slewRateLimitDegS;
  if (lim > 0) {
    p.plots.push_back(num(lim) + " with lines dt 2 lw 2 lc rgb '#d62728' title " +
                      gnuplotString("limit " + num(lim) + " deg/s"));
    p.plots.push_back(num(std::sqrt(2.0) * lim) +
                      " with lines dt 3 lw 1.5 lc rgb '#d62728' title " +
                      gnuplotString("x sqrt 2 (plane)"));
    p.title += ", limit per angle";
  } else
    p.plots.push_back("keyentry with lines lc rgb '#ffffff' title 'no slew limit'");
  if (opt.peakVaneRateDegS >= 0) {
    p.plots.push_back("keyentry with lines lc rgb '#ffffff' title " +
                      gnuplotString("peak " + short3(opt.peakVaneRateDegS) + " deg/s"));
    p.title += "; peak: at commands";
  }
  return s + panelScript(p);
}

std::string runScript(const CsvTable& t, const std::string& title, const RunFigureOptions& opt) {
  RunBlock b;
  b.add(t.column("time_s"));
  std::string panels;
  const int err = b.add(t.column("att_error_deg"));
  panels += panelScript({"(a) principal attitude error (log scale)",
                         "[deg]",
                         {curve("ts", err, "error", "lw 1.5 lc rgb '#b2182b'", true)},
                         true});
  Panel euler{"(b) Euler angles x1-x2-x3 (body-fixed)", "[deg]", {}};
  for (int i = 1; i <= 3; ++i)
    euler.plots.push_back(curve("ts", b.add(t.column("euler" + std::to_string(i) + "_deg")),
                                "theta" + std::to_string(i)));
  panels += panelScript(euler);
  panels += vanePanels(t, b, opt);
  Panel omega{"(h) rotational velocity at the centre (B)", "[deg/s]", {}};
  for (int i = 1; i <= 3; ++i)
    omega.plots.push_back(curve("ts", b.add(t.column("omega" + std::to_string(i) + "_deg_s")),
                                "x" + std::to_string(i)));
  panels += panelScript(omega);
  const struct {
    const char *title, *base, *unit, *ylabel;
  } xyz[] = {{"(i) hub velocity (elastic, B)", "hub_vel_e", "m_s", "[mm/s]"},
             {"(j) hub displacement (elastic, B)", "hub_disp_e", "m", "[mm]"},
             {"(k) b1-tip velocity (elastic, B)", "b1_vel_e", "m_s", "[mm/s]"},
             {"(l) b1-tip displacement (elastic, B)", "b1_disp_e", "m", "[mm]"},
             {"(m) s1 (membrane probe) velocity (elastic, B)", "s1_vel_e", "m_s", "[mm/s]"},
             {"(n) s1 (membrane probe) displacement (elastic, B)", "s1_disp_e", "m", "[mm]"}};
  for (const auto& x : xyz)
    panels += panelScript(xyzPanel(t, b, x.title, x.base, x.unit, x.ylabel));
  // A dashed red line on every panel at each marked time (the faults).
  std::string marks;
  for (const double tm : opt.markTimes)
    marks += "set arrow from " + num(tm) + ", graph 0 to " + num(tm) +
             ", graph 1 nohead dashtype 2 linecolor rgb '#d62728' linewidth 1.5\n";
  return figureHeader(7, 2, 1400, 2400, title) + marks + datablock("ts", b.cols) + panels +
         "unset multiplot\n";
}

// A figure whose script could not even be made (a file it cannot read). As in
// drawGnuplotFigure, an older figure of that name is removed: it shows other data.
FigureOutcome scriptFailed(const std::string& pngPath, const std::exception& e) {
  FigureOutcome o;
  o.path = pngPath;
  o.status = FigureStatus::Failed;
  std::error_code ec;
  const bool hadOld = std::filesystem::remove(pngPath, ec);
  o.message = "figure " + pngPath + " failed: " + e.what() +
              (hadOld ? "; the older figure of that name was removed" : "");
  return o;
}

std::vector<double> magnitude(const CsvTable& t, const std::string& base, const std::string& unit,
                              double scale) {
  std::vector<double> m(t.rows(), 0.0);
  for (int i = 1; i <= 3; ++i) {
    const auto& c = t.column(base + std::to_string(i) + "_" + unit);
    for (size_t k = 0; k < m.size(); ++k) m[k] += c[k] * c[k];
  }
  for (double& x : m) x = std::sqrt(x) * scale;
  return m;
}

// 1, 2 or 5 times a power of ten, at most \p v (the moving-RMS window).
double niceFloor(double v) {
  if (!(v > 0)) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= v * (1 + 1e-12)) return m * p;
  return p;
}

std::string comparisonScript(const std::vector<CsvTable>& runs,
                             const std::vector<std::string>& labels, const std::string& title) {
  double tEnd = 0;
  for (const CsvTable& t : runs) tEnd = std::max(tEnd, t.column("time_s").back());
  const double window = niceFloor(tEnd / 20);
  std::string s = figureHeader(2, 2, 1400, 950, title);
  for (size_t k = 0; k < runs.size(); ++k) {
    const CsvTable& t = runs[k];
    const auto& time = t.column("time_s");
    s += datablock("r" + std::to_string(k),
                   {time, t.column("att_error_deg"), magnitude(t, "omega", "deg_s", 1.0),
                    calcMovingRms(time, magnitude(t, "b1_vel_e", "m_s", 1e3), window),
                    calcMovingRms(time, magnitude(t, "s1_vel_e", "m_s", 1e3), window)});
  }
  auto overlay = [&](const std::string& ttl, const std::string& ylabel, int col, bool logy) {
    Panel p{ttl, ylabel, {}, logy};
    for (size_t k = 0; k < runs.size(); ++k)
      p.plots.push_back(curve("r" + std::to_string(k), col, labels[k], "lw 2", logy));
    return panelScript(p);
  };
  const std::string w = num(window) + " s window (centred)";
  s += overlay("principal attitude error (log scale)", "[deg]", 2, true);
  s += overlay("angular rate |omega| of the sail body", "[deg/s]", 3, false);
  s += overlay("b1 boom tip: elastic speed, RMS over a moving " + w, "[mm/s]", 4, true);
  s += overlay("s1 membrane probe: elastic speed, RMS over a moving " + w, "[mm/s]", 5, true);
  return s + "unset multiplot\n";
}

}  // namespace

FigureOutcome plotRunFigure(const std::string& csvPath, const std::string& pngPath,
                            const std::string& title, const RunFigureOptions& options) {
  try {
    return drawGnuplotFigure(runScript(readCsvTable(csvPath), title, options), pngPath);
  } catch (const std::exception& e) {
    return scriptFailed(pngPath, e);
  }
}

FigureOutcome plotComparisonFigure(const std::vector<std::string>& csvPaths,
                                   const std::vector<std::string>& labels,
                                   const std::string& pngPath, const std::string& title) {
  try {
    std::vector<CsvTable> runs;
    for (const auto& p : csvPaths) {
      runs.push_back(readCsvTable(p));
      if (runs.back().rows() == 0) throw sail::IoError(p + ": no data rows");
    }
    return drawGnuplotFigure(comparisonScript(runs, labels, title), pngPath);
  } catch (const std::exception& e) {
    return scriptFailed(pngPath, e);
  }
}

}  // namespace sail
