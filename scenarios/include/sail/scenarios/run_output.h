#pragma once
/// \file run_output.h
/// Output plumbing of scenario runs: files that readers only ever see complete, a CSV time
/// series, a console progress bar and gnuplot figures.

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "sail/common/files.h"    // writeFileAtomically, used with these
#include "sail/common/gnuplot.h"  // drawGnuplotFigure, FigureOutcome (moved there; still seen here)

namespace sail {

/// A CSV file written row by row to "<path>.partial" and flushed regularly; publish() renames
/// it to \p path, so a reader never sees a half-written file, and a run that fails or is
/// interrupted still publishes the rows written so far (publish() is called on every exit).
class CsvSeries {
 public:
  /// \p header: column names; \p comments: lines written first, each prefixed with "# ".
  CsvSeries(std::string path, std::vector<std::string> header,
            const std::vector<std::string>& comments = {});
  ~CsvSeries();
  CsvSeries(const CsvSeries&) = delete;
  CsvSeries& operator=(const CsvSeries&) = delete;

  /// Appends one row; throws sail::InputError if the size differs from the header's and
  /// sail::IoError naming the file and the system's reason (e.g. "No space left on
  /// device") if a write fails; the file is then broken() and never published.
  void append(const std::vector<double>& row);
  /// Appends one data row as text, verbatim (a resumed run copying the rows written before
  /// its checkpoint, so that they are the same bytes). Throws like append().
  void appendLine(const std::string& line);
  /// Writes the buffered rows to the file (e.g. before a checkpoint that counts them); throws
  /// like append().
  void flush();
  int rows() const { return rows_; }
  int columns() const { return static_cast<int>(header_.size()); }
  const std::string& path() const { return path_; }
  /// Flushes, closes and renames; idempotent. Throws sail::IoError "cannot write <path>:
  /// <system reason>" if the data did not reach the file (then the file is broken()).
  void publish();
  /// Removes the ".partial" file (after a failure: a torn last row is never published).
  void discard() noexcept;
  /// True after a failed write: publish() is refused, the destructor discards.
  bool broken() const { return broken_; }

 private:
  std::string path_;
  std::vector<std::string> header_;
  std::ofstream out_;
  int rows_ = 0;
  bool published_ = false;
  bool broken_ = false;
  void check(const char* what);
};

/// Single-line progress bar on stderr: simulated time, percentage and speed (simulated
/// seconds per wall second). Prints at most every 0.2 s; a final line on finish().
class ProgressBar {
 public:
  ProgressBar(std::string label, double total);
  void update(double t);
  void finish(double t, const std::string& status);

 private:
  void print(double t, bool force);
  std::string label_;
  double total_;
  std::chrono::steady_clock::time_point start_, last_;
  bool tty_;
};

/// What the per-run figure draws beside the time series.
struct RunFigureOptions {
  double slewRateLimitDegS = 0;   ///< allocation.slew_rate_limit_deg_s, drawn when > 0 (0: none)
  double peakVaneRateDegS = -1;   ///< the summary's peak between commands (< 0: not given)
  std::vector<double> markTimes;  ///< [s] dashed vertical lines in every panel (fault times)
};

/// The per-run figure of one run from its timeseries.csv (columns read by header name) into
/// \p pngPath (drawGnuplotFigure), 7 x 2 panels: attitude error (log axis), Euler angles, one
/// panel per vane (both angles; seam crossings not joined), the vane-plane rotation rate
/// against the slew limit, rotational velocity, and the elastic velocity and displacement of
/// hub, b1 tip and s1; components that are round-off (< 1e-9 of the panel's largest) are
/// named in the title and not drawn; keys right of the plots. Never throws.
FigureOutcome plotRunFigure(const std::string& csvPath, const std::string& pngPath,
                            const std::string& title, const RunFigureOptions& options = {});

/// One figure overlaying several runs: attitude error (log axis), angular rate |omega|, and the
/// b1-tip and s1 elastic speeds as RMS over a centred moving window (1/20 of the run, e.g.
/// 500 s of 10 000 s), so that the controllers' damping can be told apart. Never throws.
FigureOutcome plotComparisonFigure(const std::vector<std::string>& csvPaths,
                                   const std::vector<std::string>& labels,
                                   const std::string& pngPath, const std::string& title);

/// A CSV file's columns by header name (lines starting with '#' and empty lines skipped).
struct CsvTable {
  std::string path;
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  /// The column \p name; sail::IoError naming the file and the column if it is missing.
  const std::vector<double>& column(const std::string& name) const;
  size_t rows() const { return columns.empty() ? 0 : columns[0].size(); }
};

/// Reads \p path (sail::IoError naming it and the line if it cannot be read or parsed).
CsvTable readCsvTable(const std::string& path);

/// seam[i] is true when sample i of a vane's angles (alpha1, alpha2) [deg] lies across the
/// angle box's seam from sample i-1: the same plane as (alpha1 -+ 180, -alpha2) is nearer to
/// the previous sample than the raw angles (double-sided vane, docs/scenarios.md).
std::vector<bool> findVaneSeamCrossings(const std::vector<double>& alpha1Deg,
                                        const std::vector<double>& alpha2Deg);

/// Rotation rate of a vane's plane between successive samples, acos(|n_i . n_i-1|)/dt
/// [deg/s] (the summary's definition, sampled at the rows); NaN at i = 0.
std::vector<double> calcVanePlaneRateDegS(const std::vector<double>& timeS,
                                          const std::vector<double>& alpha1Deg,
                                          const std::vector<double>& alpha2Deg);

/// RMS of \p v over the samples with |t_j - t_i| <= window/2 (centred, shorter at the ends).
std::vector<double> calcMovingRms(const std::vector<double>& t, const std::vector<double>& v,
                                  double window);

}  // namespace sail
