#include "sail/common/child_process.h"

#include "sail/common/errors.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace sail {
namespace {

volatile std::sig_atomic_t gCaught = 0;
int gDepth = 0;  // nested SignalCatchers (the outermost resets gCaught)
constexpr int kMaxForward = 512;
volatile pid_t gForward[kMaxForward];  // children told of a caught signal by the handler
volatile std::sig_atomic_t gForwardCount = 0;

extern "C" void onCaughtSignal(int sig) {
  if (gCaught == 0) gCaught = sig;
  for (int i = 0; i < gForwardCount; ++i)
    if (gForward[i] > 0) ::kill(gForward[i], sig);  // async-signal-safe
}

bool isExecutableFile(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

// What failed in the child before exec, sent to the parent through a close-on-exec pipe.
struct ChildFailure {
  int stage;  // 1: chdir, 2: exec
  int err;
};

}  // namespace

std::string signalName(int signal) {
  switch (signal) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGKILL: return "SIGKILL";
    case SIGHUP: return "SIGHUP";
    case SIGQUIT: return "SIGQUIT";
    case SIGSEGV: return "SIGSEGV";
    case SIGABRT: return "SIGABRT";
    case SIGBUS: return "SIGBUS";
    case SIGPIPE: return "SIGPIPE";
    case SIGXFSZ: return "SIGXFSZ";
    default: return "signal " + std::to_string(signal);
  }
}

std::string findOnPath(const std::string& program) {
  if (program.empty()) return "";
  if (program.find('/') != std::string::npos) return isExecutableFile(program) ? program : "";
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + program;
    if (isExecutableFile(candidate)) return candidate;
  }
  return "";
}

SignalCatcher::SignalCatcher() {
  if (gDepth++ == 0) gCaught = 0;
  firstForward_ = gForwardCount;
  struct sigaction sa {};
  sa.sa_handler = onCaughtSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking wait returns EINTR and sees the signal
  ::sigaction(SIGINT, &sa, &oldInt_);
  ::sigaction(SIGTERM, &sa, &oldTerm_);
}

SignalCatcher::~SignalCatcher() {
  // This scope's children are gone (waited for): no handler may signal their pids again.
  gForwardCount = firstForward_;
  for (int i = firstForward_; i < kMaxForward; ++i) gForward[i] = 0;
  ::sigaction(SIGINT, &oldInt_, nullptr);
  ::sigaction(SIGTERM, &oldTerm_, nullptr);
  // A handler the program had (a run's interrupt request) learns of the signal too: a Ctrl-C
  // while a figure is drawn still stops the run. The default action is not taken: the caller
  // reports the interruption itself (InterruptedError).
  if (const int sig = gCaught) {
    const struct sigaction& old = sig == SIGINT ? oldInt_ : oldTerm_;
    if (old.sa_flags & SA_SIGINFO) {
      if (old.sa_sigaction) old.sa_sigaction(sig, nullptr, nullptr);
    } else if (old.sa_handler != SIG_DFL && old.sa_handler != SIG_IGN && old.sa_handler) {
      old.sa_handler(sig);
    }
  }
  --gDepth;
}

int SignalCatcher::caught() const { return gCaught; }

void SignalCatcher::forwardTo(pid_t child) {
  if (gForwardCount < kMaxForward) {
    gForward[gForwardCount] = child;
    gForwardCount = gForwardCount + 1;
  }
  // Caught before the handler knew the child: tell it now (twice is harmless).
  if (gCaught) ::kill(child, gCaught);
}

std::string ChildResult::describe() const {
  std::string s = termSignal ? "killed by " + signalName(termSignal)
                             : "exit status " + std::to_string(exitCode);
  if (interrupted) s += "; interrupted by " + signalName(interrupted);
  return s;
}

ChildResult runChild(const std::vector<std::string>& argv, const ChildOptions& options) {
  if (argv.empty() || argv[0].empty()) throw InputError("runChild: no program given");
  const std::string program = findOnPath(argv[0]);
  if (program.empty())
    throw IoError("cannot start '" + argv[0] + "': " +
                  (argv[0].find('/') != std::string::npos ? "not an executable file"
                                                          : "not found on the PATH"));
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  int outFd = -1;
  if (options.discardOutput || !options.outputFile.empty()) {
    const std::string out = options.discardOutput ? "/dev/null" : options.outputFile;
    outFd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (outFd < 0)
      throw IoError("cannot start '" + argv[0] + "': cannot open its output file " + out + ": " +
                    std::strerror(errno));
  }
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) {
    const int err = errno;
    if (outFd >= 0) ::close(outFd);
    throw IoError("cannot start '" + argv[0] + "': pipe: " + std::strerror(err));
  }
  SignalCatcher catcher;  // before fork: a signal from now on is seen by the wait below
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(report[0]);
    ::close(report[1]);
    if (outFd >= 0) ::close(outFd);
    throw IoError("cannot start '" + argv[0] + "': fork: " + std::strerror(err));
  }
  if (pid == 0) {
    // Only async-signal-safe calls until exec (the parent may have other threads).
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    ::sigaction(SIGINT, &dfl, nullptr);
    ::sigaction(SIGTERM, &dfl, nullptr);
    if (options.deathSignal > 0) {
      ::prctl(PR_SET_PDEATHSIG, options.deathSignal);
      if (::getppid() != parent) ::_exit(128 + options.deathSignal);  // the parent is gone
    }
    ChildFailure f{0, 0};
    if (outFd >= 0) {
      ::dup2(outFd, 1);
      ::dup2(outFd, 2);
    }
    if (!options.workingDirectory.empty() && ::chdir(options.workingDirectory.c_str()) != 0) {
      f = {1, errno};
    } else {
      ::execv(program.c_str(), args.data());
      f = {2, errno};
    }
    ssize_t w = ::write(report[1], &f, sizeof f);
    (void)w;
    ::_exit(127);
  }
  ::close(report[1]);
  if (outFd >= 0) ::close(outFd);
  catcher.forwardTo(pid);
  ChildFailure f{0, 0};
  ssize_t got;
  do {
    got = ::read(report[0], &f, sizeof f);
  } while (got < 0 && errno == EINTR);
  ::close(report[0]);
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, 0);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) {
      const int err = errno;
      throw IoError("waiting for '" + argv[0] + "': " + std::strerror(err));
    }
  }
  if (got == static_cast<ssize_t>(sizeof f) && f.stage != 0)
    throw IoError("cannot start '" + program + "': " +
                  (f.stage == 1 ? "cannot enter the working directory " + options.workingDirectory + ": "
                                : std::string()) +
                  std::strerror(f.err));
  ChildResult res;
  if (WIFEXITED(status)) res.exitCode = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) res.termSignal = WTERMSIG(status);
  res.interrupted = catcher.caught();
  return res;
}

}  // namespace sail
