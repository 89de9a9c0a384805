#pragma once
/// \file errors.h
/// One exception type per kind of failure, and the number formatting used in error messages.
///
/// - InputError: the user's input is wrong (a file, key, value or option); fix the input.
/// - IoError: reading or writing a file failed (missing, unreadable, disk full, corrupt).
/// - NumericalError: a computation on valid-looking input failed (an eigen-solver did not
///   converge, a physical check on the result failed); the message names the check.
///
/// They derive from the standard types the project used before (std::invalid_argument for bad
/// input, std::runtime_error for the others), so existing catch sites keep working.

#include <stdexcept>
#include <string>

namespace sail {

/// Bad input: a file, key, option or value outside its valid range.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A file could not be read or written (including a file that exists but is damaged).
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A folder that another process holds the lock of (sail::FolderLock): an IoError, which the
/// command-line tools report as a refused invocation (exit 2), not as a failed one.
class FolderInUseError : public IoError {
 public:
  using IoError::IoError;
};

/// A numerical computation or a physical plausibility check on its result failed.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A number as a person reads it in a message: shortest of %.10g style, so 1e-300 prints as
/// "1e-300" (std::to_string prints it as "0.000000"), 150 as "150", inf as "inf", nan as "nan".
std::string formatNumber(double v);

/// An interval of valid values with open or closed ends, printed "(0, inf)" or "[1, 100000]".
struct Range {
  double lo;
  double hi;
  bool lo_open = false;
  bool hi_open = false;
  /// Finite and inside the interval.
  bool contains(double v) const;
  std::string str() const;
};

/// Throws InputError "<source>: key '<key>' = <value> [<unit>]: out of the valid range <r>"
/// unless \p r contains \p v. \p unit may be empty.
void checkRange(const std::string& source, const std::string& key, double v, const Range& r,
                const std::string& unit = "");

}  // namespace sail
