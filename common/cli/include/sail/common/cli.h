#pragma once
/// \file cli.h
/// The command line of every sailsim executable, on CLI11 (Debian libcli11-dev, header-only).
/// A Tool is a CLI::App with the project's conventions (docs/command_line.md):
///
/// - `--help` / `-h` print the options and exit 0; `--version` prints
///   "<tool> <sail::versionString()>" and exits 0;
/// - a usage error (unknown option, missing or bad value, a required option left out, a
///   UsageError thrown by the tool after parsing) prints "<tool>: error: <message>", the usage
///   line and "run '<tool> --help' for all options" on stderr and exits 2;
/// - an option's value is the next argument, whatever it looks like (`--kv -1` reaches the
///   range check instead of being taken for an option); `--opt=value` works as well;
/// - a deprecated spelling still works as its replacement, with a one-line note on stderr.

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "sail/common/choices.h"
#include "sail/common/errors.h"

namespace sail::cli {

/// The exit code of a usage error.
inline constexpr int kUsageExit = 2;

/// A command-line mistake found after parsing (options that contradict each other, a value
/// that needs the input to be checked): Tool::run reports it like a parse error, exit 2.
using UsageError = sail::UsageError;

/// One executable's command line.
class Tool {
 public:
  /// \p name: the executable; \p usage: the synopsis printed after "usage: " (lines after the
  /// first are indented by the caller); \p description: what the tool does, printed by --help
  /// after the usage.
  Tool(std::string name, std::string usage, std::string description = "");

  CLI::App& app() { return app_; }
  const std::string& name() const { return name_; }

  /// \p oldSpelling (e.g. "--ccx-keep") keeps working as \p newSpelling, with a note on stderr.
  void deprecate(const std::string& oldSpelling, const std::string& newSpelling);

  /// Parses the command line. Returns std::nullopt when the tool goes on, else the exit code
  /// (0 after --help or --version, kUsageExit after a usage error, the message printed).
  std::optional<int> parse(int argc, char** argv);

  /// Prints \p message as a usage error (see the file comment); returns kUsageExit.
  int usageError(const std::string& message) const;

  /// parse(), then \p body; a UsageError thrown by \p body is reported by usageError(). Other
  /// exceptions pass through (each tool has its own exit codes for failed work).
  int run(int argc, char** argv, const std::function<int()>& body);

  /// The command line as given, words joined by spaces (for provenance records).
  const std::string& commandLine() const { return commandLine_; }

 private:
  std::vector<std::string> prepare(const std::vector<std::string>& args) const;
  const CLI::Option* findOption(const std::string& name) const;

  std::string name_, usage_;
  CLI::App app_;
  std::map<std::string, std::string> deprecated_;  // old spelling -> new spelling
  std::string commandLine_;
};

/// A CLI11 check: the value is a number inside \p r (finite). The message is
/// "'<value>': expected <expected>", \p expected defaulting to "a number in <r>".
CLI::Validator numberIn(const Range& r, const std::string& expected = "");

/// A CLI11 check: the value is an integer inside \p r ("'<value>': expected an integer in <r>").
CLI::Validator integerIn(const Range& r);

/// An option whose value is one of the names of \p table (sail/common/choices.h), stored as
/// the enum in \p target; another name is a usage error "'x' is not one of a, b, c; did you
/// mean 'b'?". \p table must outlive the parse (the tables are function-local statics).
template <class E>
CLI::Option* addChoice(CLI::App& app, const std::string& name, E& target,
                       const ChoiceTable<E>& table, const std::string& help) {
  const ChoiceTable<E>* t = &table;
  return app.add_option_function<std::string>(
      name,
      [&target, t, name](const std::string& v) {
        if (const std::optional<E> e = t->find(v))
          target = *e;
        else
          throw CLI::ValidationError(name, notOneOf(v, t->names()));
      },
      help);
}

/// A CLI11 check: the value is one of \p choices ("'<value>': expected a, b or c").
CLI::Validator oneOf(const std::vector<std::string>& choices);

}  // namespace sail::cli
