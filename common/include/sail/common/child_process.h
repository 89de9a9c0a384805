#pragma once
/// \file child_process.h
/// Child processes without a shell (ffmpeg, gnuplot, sail_render): the arguments are passed as
/// data, never parsed, so any path works (spaces, quotes, `%`, `$`, newlines). The child dies
/// with this process (PR_SET_PDEATHSIG), and SIGINT/SIGTERM that reach this process while it
/// waits are passed on to the child instead of killing this process, so that the caller can
/// remove what the child left half-written before it reports the interruption.

#include <sys/types.h>

#include <csignal>
#include <stdexcept>
#include <string>
#include <vector>

namespace sail {

/// Thrown when SIGINT or SIGTERM asked the work to stop (what() says which and what was
/// stopped). A std::runtime_error, so callers that catch those report it like other failures.
class InterruptedError : public std::runtime_error {
 public:
  InterruptedError(int signal, const std::string& what)
      : std::runtime_error(what), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

/// "SIGINT", "SIGTERM", "SIGKILL", ... or "signal N".
std::string signalName(int signal);

/// The full path of \p program found in the PATH directories (executable regular file), or ""
/// when it is not there. A \p program with a '/' is returned as given if it is executable.
std::string findOnPath(const std::string& program);

/// While alive, SIGINT and SIGTERM do not end the process: the first one received is kept
/// (caught()). The previous handlers are restored when it ends, and a previous handler that
/// is a function is then called with the caught signal (a run's interrupt request still sees
/// a Ctrl-C that came while gnuplot drew a figure); a default action is not taken. Not for
/// use from several threads at once.
class SignalCatcher {
 public:
  SignalCatcher();
  ~SignalCatcher();
  SignalCatcher(const SignalCatcher&) = delete;
  SignalCatcher& operator=(const SignalCatcher&) = delete;
  /// The first SIGINT/SIGTERM received since construction (0: none).
  int caught() const;
  /// A signal caught from now on (or already caught) is also sent to \p child, from the
  /// handler itself, so none is lost between a check and a blocking wait. Until destruction.
  void forwardTo(pid_t child);

 private:
  struct sigaction oldInt_ {}, oldTerm_ {};
  int firstForward_ = 0;
};

/// How a child is run.
struct ChildOptions {
  std::string workingDirectory;  ///< the child's working directory; "" = this process's
  std::string outputFile;        ///< stdout and stderr of the child (truncated); "" = ours
  bool discardOutput = false;    ///< stdout and stderr to /dev/null (outputFile ignored)
  int deathSignal = SIGTERM;     ///< sent to the child when this process dies (0: none)
};

/// How a child ended.
struct ChildResult {
  int exitCode = -1;    ///< exit status when it exited, else -1
  int termSignal = 0;   ///< the signal that ended it, else 0
  int interrupted = 0;  ///< SIGINT/SIGTERM that reached this process while waiting (passed on)
  bool succeeded() const { return exitCode == 0 && termSignal == 0 && interrupted == 0; }
  /// "exit status 1", "killed by SIGKILL", plus "; interrupted by SIGINT".
  std::string describe() const;
};

/// Runs \p argv (argv[0] is looked up on the PATH when it has no '/') and waits for it. While
/// it waits, SIGINT/SIGTERM are caught and sent on to the child (see the file comment); the
/// result says so. Throws IoError "cannot start '<program>': <reason>" when the program cannot
/// be executed (not found, not executable, the working directory or output file cannot be
/// opened). Call it from the thread that stays alive for the child's life (PR_SET_PDEATHSIG
/// fires when the creating thread ends).
ChildResult runChild(const std::vector<std::string>& argv, const ChildOptions& options = {});

}  // namespace sail
