#include "sail/scenarios/run_output.h"

#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "sail/common/child_process.h"
#include "sail/common/errors.h"
#include "sail/common/png_check.h"

namespace fs = std::filesystem;

namespace sail {

CsvSeries::CsvSeries(std::string path, std::vector<std::string> header,
                     const std::vector<std::string>& comments)
    : path_(std::move(path)), header_(std::move(header)) {
  out_.open(path_ + ".partial", std::ios::trunc);
  if (!out_) throw sail::IoError("cannot create " + path_ + ".partial: " + std::strerror(errno));
  for (const auto& c : comments) out_ << "# " << c << '\n';
  for (size_t i = 0; i < header_.size(); ++i) out_ << (i ? "," : "") << header_[i];
  out_ << '\n';
  out_ << std::setprecision(10);
}

CsvSeries::~CsvSeries() {
  try {
    if (broken_)
      discard();
    else
      publish();
  } catch (...) {
  }
}

void CsvSeries::check(const char* what) {
  if (out_) return;
  const int err = errno;
  broken_ = true;
  throw sail::IoError(std::string("cannot ") + what + " " + path_ +
                      ".partial: " + (err ? std::strerror(err) : "I/O error"));
}

void CsvSeries::discard() noexcept {
  if (published_) return;
  published_ = true;
  out_.close();
  std::error_code ec;
  fs::remove(path_ + ".partial", ec);
}

void CsvSeries::append(const std::vector<double>& row) {
  if (row.size() != header_.size())
    throw sail::InputError(path_ + ": row has " + std::to_string(row.size()) +
                           " values, expected " + std::to_string(header_.size()));
  if (broken_ || published_) throw std::logic_error(path_ + ": append after a failure or publish");
  errno = 0;
  for (size_t i = 0; i < row.size(); ++i) out_ << (i ? "," : "") << row[i];
  out_ << '\n';
  if (++rows_ % 200 == 0) out_.flush();
  check("write");
}

void CsvSeries::appendLine(const std::string& line) {
  if (broken_ || published_) throw std::logic_error(path_ + ": append after a failure or publish");
  errno = 0;
  out_ << line << '\n';
  if (++rows_ % 200 == 0) out_.flush();
  check("write");
}

void CsvSeries::flush() {
  if (broken_ || published_) return;
  errno = 0;
  out_.flush();
  check("write");
}

void CsvSeries::publish() {
  if (published_) return;
  if (broken_) throw std::logic_error(path_ + ": publish after a failed write");
  errno = 0;
  out_.flush();
  check("write");
  out_.close();
  check("close");
  published_ = true;
  publishFile(path_ + ".partial", path_);
}

ProgressBar::ProgressBar(std::string label, double total)
    : label_(std::move(label)),
      total_(total),
      start_(std::chrono::steady_clock::now()),
      last_(start_ - std::chrono::seconds(1)),
      tty_(::isatty(2)) {}

void ProgressBar::update(double t) { print(t, false); }

void ProgressBar::finish(double t, const std::string& status) {
  print(t, true);
  std::cerr << "  " << status << '\n';
}

void ProgressBar::print(double t, bool force) {
  const auto now = std::chrono::steady_clock::now();
  const double sinceLast = std::chrono::duration<double>(now - last_).count();
  // SAIL_PROGRESS_PERIOD_S: the parallel runner reads its children's progress from their logs.
  static const double period = [] {
    const char* p = std::getenv("SAIL_PROGRESS_PERIOD_S");
    return p ? std::atof(p) : -1.0;
  }();
  if (!force && sinceLast < (period > 0 ? period : tty_ ? 0.2 : 5.0)) return;
  last_ = now;
  const double wall = std::chrono::duration<double>(now - start_).count();
  const double frac = total_ > 0 ? std::min(1.0, t / total_) : 1.0;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(std::round(frac * kWidth));
  std::ostringstream line;
  line << label_ << " [" << std::string(filled, '#') << std::string(kWidth - filled, '.') << "] "
       << std::setw(3) << static_cast<int>(std::round(100 * frac)) << "%  t = " << std::fixed
       << std::setprecision(total_ < 100 ? 1 : 0) << t << " / " << total_ << " s  "
       << std::setprecision(0) << (wall > 0 ? t / wall : 0.0) << " sim-s/s";
  std::cerr << (tty_ ? "\r" : "") << line.str() << (tty_ ? "" : "\n") << std::flush;
}

namespace {

// The last lines of a child's log (its error messages), at most ~600 characters.
std::string logTail(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  if (text.size() > 600) text = "..." + text.substr(text.size() - 600);
  for (char& c : text)
    if (c == '\n') c = ' ';
  return text;
}

std::string freeSpace(const fs::path& dir) {
  struct statvfs st {};
  if (::statvfs(dir.c_str(), &st) != 0) return "";
  const unsigned long long bytes =
      static_cast<unsigned long long>(st.f_bavail) * static_cast<unsigned long long>(st.f_frsize);
  return "; " + std::to_string(bytes) + " bytes free on its file system" +
         (bytes < (1u << 20) ? " (the disk is full?)" : "");
}

}  // namespace

std::string gnuplotString(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'')
      out += "''";  // gnuplot's escape inside single quotes
    else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F)
      out += ' ';
    else
      out += c;
  }
  return out + "'";
}

std::string gnuplotFileName(const std::string& file, const std::string& pngPath) {
  const fs::path from = fs::absolute(fs::path(pngPath)).lexically_normal().parent_path();
  const fs::path rel = fs::absolute(fs::path(file)).lexically_normal().lexically_relative(from);
  const std::string r = rel.empty() ? fs::absolute(file).string() : rel.string();
  for (char c : r)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F)
      throw sail::InputError("gnuplot: the file name " + file + " contains a control character");
  return gnuplotString(r);
}

FigureOutcome drawGnuplotFigure(const std::string& script, const std::string& pngPath) {
  FigureOutcome o;
  o.path = pngPath;
  const std::string gnuplot = findProgram("gnuplot");
  if (gnuplot.empty()) {
    o.status = FigureStatus::Skipped;
    o.message = "gnuplot is not installed (apt-get install gnuplot-nox)";
    std::cerr << "plots: " << o.message << "; skipping " << pngPath << '\n';
    return o;
  }
  // gnuplot runs in the figure's folder, reads the script from its stdin and sees only names
  // this function made up (the temporary PNG, as the variable outfile) and names relative to
  // that folder (gnuplotFileName): no part of a user's path is ever gnuplot code. It writes a
  // temporary PNG, published by rename only when gnuplot exited 0 and the PNG is complete
  // (sail/common/png_check.h).
  const fs::path png = fs::absolute(fs::path(pngPath));
  const fs::path dir = png.parent_path();
  const std::string leaf = png.filename().string(), pid = std::to_string(::getpid());
  const std::string tmpLeaf = "." + leaf + ".tmp-" + pid, logLeaf = "." + leaf + ".log-" + pid;
  std::error_code ec;
  std::string problem;
  try {
    ProcessOptions options;
    options.workingDirectory = dir.string();
    options.outputFile = (dir / logLeaf).string();
    options.useStdinText = true;  // the script, read by gnuplot from its stdin ("-")
    options.stdinText = script;
    const ProcessResult r =
        runProcess({gnuplot, "-e", "outfile=" + gnuplotString(tmpLeaf), "-"}, options);
    if (!r.succeeded()) {
      const std::string log = logTail((dir / logLeaf).string());
      problem = "gnuplot " + r.describe() + (log.empty() ? "" : ": " + log);
    } else {
      const std::string bad = checkPngFile((dir / tmpLeaf).string());
      if (!bad.empty()) problem = "gnuplot wrote an incomplete PNG (" + bad + ")" + freeSpace(dir);
    }
    if (r.interrupted && problem.empty()) problem = "interrupted by " + signalName(r.interrupted);
  } catch (const std::exception& e) {
    problem = e.what();
  }
  fs::remove(dir / logLeaf, ec);
  if (problem.empty()) {
    try {
      publishFile((dir / tmpLeaf).string(), png.string());
    } catch (const IoError& e) {
      problem = e.what();
    }
  }
  if (problem.empty()) {
    o.status = FigureStatus::Drawn;
    return o;
  }
  fs::remove(dir / tmpLeaf, ec);
  // An older figure of that name shows other data than the files beside it now.
  const bool hadOld = fs::remove(png, ec);
  o.status = FigureStatus::Failed;
  o.message = "figure " + pngPath + " failed: " + problem +
              (hadOld ? "; the older figure of that name was removed" : "");
  return o;
}

namespace {

// Columns are addressed by name through gnuplot's column("name") (header row, `set datafile
// columnheaders`), so the script does not depend on column order.
// \p csv is a gnuplot string (gnuplotFileName).
std::string panel(const std::string& csv, const std::string& title, const std::string& ylabel,
                  const std::vector<std::pair<std::string, std::string>>& series,
                  double yscale = 1.0) {
  std::ostringstream p;
  p << "set title " << gnuplotString(title) << "\nset ylabel " << gnuplotString(ylabel)
    << "\nplot ";
  for (size_t i = 0; i < series.size(); ++i)
    p << (i ? ", " : "") << csv << " using 1:(column('" << series[i].first << "')*" << yscale
      << ") with lines lw 1.5 title '" << series[i].second << "'";
  p << "\n";
  return p.str();
}

std::string header(int rows, int cols, int w, int h, const std::string& title) {
  std::ostringstream s;
  s << "set terminal pngcairo noenhanced size " << w << "," << h << " font 'Sans,9'\n"
    << "set output outfile\nset datafile separator ','\nset datafile commentschars '#'\n"
    << "set datafile columnheaders\nset grid\nset key top right font 'Sans,8'\n"
    << "set xlabel 'time [s]'\nset multiplot layout " << rows << "," << cols << " title "
    << gnuplotString(title) << " font 'Sans,12'\n";
  return s.str();
}

}  // namespace

namespace {

// A figure whose script could not even be made (a file name gnuplot cannot be given).
FigureOutcome scriptFailed(const std::string& pngPath, const std::exception& e) {
  FigureOutcome o;
  o.path = pngPath;
  o.status = FigureStatus::Failed;
  o.message = "figure " + pngPath + " failed: " + e.what();
  return o;
}

FigureOutcome drawRunFigure(const std::string& csvPath, const std::string& pngPath,
                            const std::string& title, const std::vector<double>& markTimes) {
  const std::string c = gnuplotFileName(csvPath, pngPath);
  std::string s = header(5, 2, 1400, 1800, title);
  // A dashed red line on every panel at each marked time (the faults).
  for (const double t : markTimes) {
    std::ostringstream m;
    m.precision(17);
    m << "set arrow from " << t << ", graph 0 to " << t
      << ", graph 1 nohead dashtype 2 linecolor rgb '#d62728' linewidth 1.5\n";
    s += m.str();
  }
  auto vaneSeries = [](const std::string& a) {
    std::vector<std::pair<std::string, std::string>> v;
    for (int i = 1; i <= 4; ++i)
      v.push_back({a + "_v" + std::to_string(i) + "_deg", "vane " + std::to_string(i)});
    return v;
  };
  auto xyz = [](const std::string& base, const std::string& unit) {
    std::vector<std::pair<std::string, std::string>> v;
    for (int i = 1; i <= 3; ++i)
      v.push_back({base + std::to_string(i) + "_" + unit, "x" + std::to_string(i)});
    return v;
  };
  s += panel(c, "(a) first vane angle alpha1", "alpha1 [deg]", vaneSeries("alpha1"));
  s += panel(c, "(b) second vane angle alpha2", "alpha2 [deg]", vaneSeries("alpha2"));
  s += panel(c, "(c) hub translational velocity (elastic, B)", "[mm/s]", xyz("hub_vel_e", "m_s"),
             1e3);
  s += panel(c, "(d) hub translational displacement (elastic, B)", "[mm]", xyz("hub_disp_e", "m"),
             1e3);
  s += panel(c, "(e) rotational velocity at the centre (B)", "[deg/s]", xyz("omega", "deg_s"));
  s += panel(c, "(f) Euler angles x1-x2-x3", "[deg]",
             {{"euler1_deg", "theta1"}, {"euler2_deg", "theta2"}, {"euler3_deg", "theta3"}});
  s += panel(c, "(g) b1-tip translational velocity (elastic, B)", "[mm/s]", xyz("b1_vel_e", "m_s"),
             1e3);
  s += panel(c, "(h) b1-tip translational displacement (elastic, B)", "[mm]", xyz("b1_disp_e", "m"),
             1e3);
  s +=
      panel(c, "(i) s1 translational velocity (elastic, B)", "[mm/s]", xyz("s1_vel_e", "m_s"), 1e3);
  s += panel(c, "(j) s1 translational displacement (elastic, B)", "[mm]", xyz("s1_disp_e", "m"),
             1e3);
  s += "unset multiplot\n";
  return drawGnuplotFigure(s, pngPath);
}

FigureOutcome drawComparisonFigure(const std::vector<std::string>& csvPaths,
                                   const std::vector<std::string>& labels,
                                   const std::string& pngPath, const std::string& title) {
  std::string s = header(2, 2, 1400, 900, title);
  auto overlay = [&](const std::string& ttl, const std::string& ylabel, const std::string& col,
                     double scale, bool logy) {
    std::ostringstream p;
    p << (logy ? "set logscale y\n" : "unset logscale y\n");
    p << "set title " << gnuplotString(ttl) << "\nset ylabel " << gnuplotString(ylabel)
      << "\nplot ";
    for (size_t i = 0; i < csvPaths.size(); ++i)
      p << (i ? ", " : "") << gnuplotFileName(csvPaths[i], pngPath) << " using 1:(abs(column('"
        << col << "'))*" << scale << ") with lines lw 1.5 title " << gnuplotString(labels[i]);
    p << "\n";
    return p.str();
  };
  s += overlay("principal attitude error", "[deg]", "att_error_deg", 1.0, false);
  s += overlay("|rotational velocity| x1", "[deg/s]", "omega1_deg_s", 1.0, false);
  s += overlay("|b1-tip elastic velocity| x3", "[mm/s]", "b1_vel_e3_m_s", 1e3, true);
  s += overlay("|s1 elastic velocity| x3", "[mm/s]", "s1_vel_e3_m_s", 1e3, true);
  s += "unset multiplot\n";
  return drawGnuplotFigure(s, pngPath);
}

}  // namespace

FigureOutcome plotRunFigure(const std::string& csvPath, const std::string& pngPath,
                            const std::string& title, const std::vector<double>& markTimes) {
  try {
    return drawRunFigure(csvPath, pngPath, title, markTimes);
  } catch (const std::exception& e) {
    return scriptFailed(pngPath, e);
  }
}

FigureOutcome plotComparisonFigure(const std::vector<std::string>& csvPaths,
                                   const std::vector<std::string>& labels,
                                   const std::string& pngPath, const std::string& title) {
  try {
    return drawComparisonFigure(csvPaths, labels, pngPath, title);
  } catch (const std::exception& e) {
    return scriptFailed(pngPath, e);
  }
}

}  // namespace sail
