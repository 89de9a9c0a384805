#pragma once
/// \file gnuplot.h
/// Figures drawn by gnuplot as a child process (no shell, sail/common/child_process.h): the
/// script on gnuplot's stdin, names of data files relative to the figure's folder, and a PNG
/// published only when it is complete (sail/common/png_check.h). Used by the run figures
/// (sail/scenarios/run_output.h), the study plots, fem_compare's MAC plot and sail_transfer.

#include <string>

namespace sail {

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

}  // namespace sail
