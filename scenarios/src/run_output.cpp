#include "sail/scenarios/run_output.h"

#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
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

}  // namespace sail
