#include "sail/common/gnuplot.h"

#include <sys/statvfs.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>

#include "sail/common/child_process.h"
#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "sail/common/png_check.h"

namespace fs = std::filesystem;

namespace sail {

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

}  // namespace sail
