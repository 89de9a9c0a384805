#pragma once
/// \file errors.h
/// One exception type per kind of failure, and the number formatting used in error messages.
///
/// - InputError: the user's input is wrong (a file, key, value or option); fix the input.
/// - IoError: reading or writing a file failed (missing, unreadable, disk full, corrupt).
/// - NumericalError: a computation on valid-looking input failed (an eigen-solver did not
///   converge, a physical check on the result failed); the message names the check.
/// - CallbackError: code the project calls back (a Python controller) raised.
///
/// - UsageError: a command line is wrong (an InputError; the tools exit 2 for it, as for every
///   InputError).
///
/// They derive from the standard types the project used before (std::invalid_argument for bad
/// input, std::runtime_error for the others), so existing catch sites keep working. Every
/// exception the project throws is one of these, except std::logic_error for a broken
/// precondition of the calling code (a bug, never bad input) and the std::out_of_range of an
/// index outside a container (as std::vector::at).
///
/// Every reader reports a wrong entry of its input in one format (InputChecker):
///   "<file>: key '<key>' = <value> [<unit>]: <why, naming the valid range or values>"
/// ("dataset" or "attribute" instead of "key" for HDF5 files; no "= <value>" when the entry is
/// missing or of the wrong kind; no "[<unit>]" for a number without unit).

#include <stdexcept>
#include <string>
#include <utility>

namespace sail {

/// Bad input: a file, key, option or value outside its valid range.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A command line that is wrong: an unknown option, a missing or bad value.
class UsageError : public InputError {
 public:
  using InputError::InputError;
};

/// A file could not be read or written (including a file that exists but is damaged), or the
/// system refused a resource a tool needs (a process, an off-screen OpenGL context).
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

/// Code the project calls back failed (a Python controller raised): the message says where; the
/// run that called it stops as failed with that reason.
class CallbackError : public std::runtime_error {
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

/// The one check helper of every reader: names the file (\p source) and the kind of entry
/// ("key" in YAML and JSON files, "dataset" or "attribute" in HDF5 files) in each message.
/// A reader class derives from it (or holds one) and calls fail().
class InputChecker {
 public:
  explicit InputChecker(std::string source, std::string entry = "key")
      : source_(std::move(source)), entry_(std::move(entry)) {}

  const std::string& source() const { return source_; }

  /// Throws InputError "<source>: <entry> '<name>': <why>" (a missing entry, a wrong kind of
  /// node, an inconsistency between entries).
  [[noreturn]] void fail(const std::string& name, const std::string& why) const;
  /// Throws InputError "<source>: <entry> '<name>' = <value> [<unit>]: <why>" (a wrong value;
  /// \p why names the valid range or values). \p unit may be empty.
  [[noreturn]] void fail(const std::string& name, const std::string& value, const std::string& unit,
                         const std::string& why) const;
  /// fail(name, formatNumber(v), unit, "out of the valid range " + r.str()) unless r contains v.
  void checkRange(const std::string& name, double v, const Range& r,
                  const std::string& unit = "") const;

 private:
  std::string source_;
  std::string entry_;
};

/// The text of InputChecker's messages: "<source>: <entry> '<name>' = <value> [<unit>]: <why>",
/// without " = <value>" when \p value is empty and without " [<unit>]" when \p unit is empty.
std::string inputMessage(const std::string& source, const std::string& entry,
                         const std::string& name, const std::string& value, const std::string& unit,
                         const std::string& why);

}  // namespace sail
