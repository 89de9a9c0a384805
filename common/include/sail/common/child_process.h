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
/// The project's one way to find a program.
std::string findProgram(const std::string& program);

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
  struct sigaction oldInt_ {
  }, oldTerm_{};
  int firstForward_ = 0;
};

/// How a child is run. The defaults: stdin, stdout and stderr are this process's.
struct ProcessOptions {
  std::string workingDirectory;  ///< the child's working directory; "" = this process's
  std::string stdinFile;         ///< stdin read from this file; "" = see stdinText
  std::string stdinText;         ///< stdin holds these bytes (if useStdinText); e.g. a script
  bool useStdinText = false;
  bool stdinFromNull = false;  ///< stdin is /dev/null (stdinFile and stdinText ignored)
  std::string outputFile;      ///< stdout and stderr of the child go here; "" = ours
  bool appendOutput = false;   ///< outputFile appended to instead of truncated
  bool discardOutput = false;  ///< stdout and stderr to /dev/null (outputFile ignored)
  /// runProcess only: stdout in ProcessResult::output; stderr goes where outputFile or
  /// discardOutput say (default: ours).
  bool captureOutput = false;
  /// "NAME=value" set in the child's environment (added to or replacing this process's).
  std::vector<std::string> environment;
  int deathSignal = SIGTERM;  ///< sent to the child when this process dies (0: none)
  /// runProcess only: past this many seconds the child gets SIGTERM, and SIGKILL 2 s later
  /// (ProcessResult::timedOut); 0 = no limit.
  double timeoutSeconds = 0;
};

/// How a child ended.
struct ProcessResult {
  int exitCode = -1;      ///< exit status when it exited, else -1
  int termSignal = 0;     ///< the signal that ended it, else 0
  int interrupted = 0;    ///< SIGINT/SIGTERM that reached this process while waiting (passed on)
  bool timedOut = false;  ///< stopped because it ran past ProcessOptions::timeoutSeconds
  std::string output;     ///< what it wrote, with ProcessOptions::captureOutput
  bool succeeded() const {
    return exitCode == 0 && termSignal == 0 && interrupted == 0 && !timedOut;
  }
  /// "exit status 1", "killed by SIGKILL", plus "; interrupted by SIGINT" / "; time limit".
  std::string describe() const;
};

/// The one place the project starts a process. Starts \p argv (argv[0] is looked up with
/// findProgram when it has no '/'; no shell: the arguments are passed as data) and returns
/// its pid without waiting; the caller waits (waitpid). In the child SIGINT/SIGTERM have
/// their default action and PR_SET_PDEATHSIG is set (options.deathSignal). Throws IoError
/// "cannot start '<program>': <reason>" when the program cannot be executed (not found,
/// not executable, the working directory, stdin or output file cannot be opened).
/// fork + execve rather than posix_spawn: posix_spawn runs no code in the child, so it cannot
/// set PR_SET_PDEATHSIG, and a child that outlives a killed parent is the fault this avoids.
pid_t startProcess(const std::vector<std::string>& argv, const ProcessOptions& options = {});

/// A worker process that runs \p body (its return value is the exit status) instead of a
/// program: for work that needs a process of its own (an OpenGL context per process). The
/// same child set-up as startProcess (signals, death signal, output file).
pid_t startWorker(int (*body)(void*), void* data, const ProcessOptions& options = {});

/// Runs \p argv (startProcess) and waits for it. While it waits, SIGINT/SIGTERM are caught
/// and sent on to the child (see the file comment); the result says so. Call it from the
/// thread that stays alive for the child's life (PR_SET_PDEATHSIG fires when the creating
/// thread ends).
ProcessResult runProcess(const std::vector<std::string>& argv, const ProcessOptions& options = {});

/// The ProcessResult of a waitpid() status.
ProcessResult resultOfStatus(int status);

}  // namespace sail
