#pragma once
/// \file run_output.h
/// Output plumbing of scenario runs: files that readers only ever see complete, a CSV time
/// series, a console progress bar and gnuplot figures.

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "sail/common/files.h"  // writeFileAtomically, used with these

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

/// What became of a figure.
enum class FigureStatus {
  Drawn,    ///< complete PNG published at its path
  Skipped,  ///< gnuplot is not installed (not a failure: a note on stderr)
  Failed,   ///< gnuplot failed or wrote an incomplete PNG: nothing published under its name
};

struct FigureOutcome {
  FigureStatus status = FigureStatus::Failed;
  std::string path;     ///< the figure's PNG path
  std::string message;  ///< why it was skipped or failed ("figure <path> failed: <reason>")
  bool failed() const { return status == FigureStatus::Failed; }
};

/// \p text as a gnuplot single-quoted string: quotes doubled, control characters as spaces.
std::string gnuplotString(const std::string& text);

/// \p file as seen from the folder of \p pngPath (where drawGnuplotFigure runs gnuplot), as a
/// gnuplot string: relative to that folder, so the user's part of the paths (shared by both)
/// never enters the script. Throws sail::InputError if it holds a control character.
std::string gnuplotFileName(const std::string& file, const std::string& pngPath);

/// Runs gnuplot (no shell, in the folder of \p pngPath) on \p script, given on its stdin,
/// which must `set output outfile`, and publishes the PNG at \p pngPath by rename only when
/// gnuplot exited 0 and the PNG is complete (signature, every chunk's CRC, IEND last:
/// sail/common/png_check.h). On a failure nothing is published, an older file at \p pngPath
/// is removed (it would show other data than the files beside it) and the reason is returned
/// for the caller to report. Never throws.
FigureOutcome drawGnuplotFigure(const std::string& script, const std::string& pngPath);

/// The paper-style figure (panels a-j, like the paper's Figs. 4-6) of one run from its
/// timeseries.csv into \p pngPath (drawGnuplotFigure), with a dashed vertical line at each of
/// \p markTimes [s] (the faults' times). Never throws.
FigureOutcome plotRunFigure(const std::string& csvPath, const std::string& pngPath,
                            const std::string& title, const std::vector<double>& markTimes = {});

/// One figure overlaying several runs (attitude error, rates, b1-tip and s1 velocity).
FigureOutcome plotComparisonFigure(const std::vector<std::string>& csvPaths,
                                   const std::vector<std::string>& labels,
                                   const std::string& pngPath, const std::string& title);

}  // namespace sail
