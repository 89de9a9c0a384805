#include "sail/common/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <thread>

#include "sail/common/errors.h"

extern char** environ;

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

}  // namespace

std::string signalName(int signal) {
  switch (signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGKILL:
      return "SIGKILL";
    case SIGHUP:
      return "SIGHUP";
    case SIGQUIT:
      return "SIGQUIT";
    case SIGSEGV:
      return "SIGSEGV";
    case SIGABRT:
      return "SIGABRT";
    case SIGBUS:
      return "SIGBUS";
    case SIGPIPE:
      return "SIGPIPE";
    case SIGXFSZ:
      return "SIGXFSZ";
    default:
      return "signal " + std::to_string(signal);
  }
}

std::string findProgram(const std::string& program) {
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

std::string ProcessResult::describe() const {
  std::string s = termSignal ? "killed by " + signalName(termSignal)
                             : "exit status " + std::to_string(exitCode);
  if (timedOut) s += "; stopped past its time limit";
  if (interrupted) s += "; interrupted by " + signalName(interrupted);
  return s;
}

ProcessResult resultOfStatus(int status) {
  ProcessResult res;
  if (WIFEXITED(status)) res.exitCode = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) res.termSignal = WTERMSIG(status);
  return res;
}

namespace {

[[noreturn]] void cannotStart(const std::string& program, const std::string& why) {
  throw IoError("cannot start '" + program + "': " + why);
}

// The descriptors and strings a child needs, all made before fork (the child may only make
// async-signal-safe calls: the parent may have other threads).
struct ChildSetup {
  std::string name;  // for messages
  std::string program;
  std::vector<char*> args, env;
  std::vector<std::string> envStore;
  int inFd = -1, outFd = -1, errFd = -1;  // errFd -1: as outFd
  ~ChildSetup() {
    if (inFd >= 0) ::close(inFd);
    if (outFd >= 0) ::close(outFd);
    if (errFd >= 0) ::close(errFd);
  }
};

int openOrThrow(const std::string& name, const std::string& what, const std::string& path,
                int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC, 0644);
  if (fd < 0)
    cannotStart(name, "cannot open its " + what + " " + path + ": " + std::strerror(errno));
  return fd;
}

// stdin as the bytes of \p text: an anonymous in-memory file (memfd), read from its start.
int textFd(const std::string& name, const std::string& text) {
  const int fd = ::memfd_create("sail-stdin", MFD_CLOEXEC);
  if (fd < 0) cannotStart(name, std::string("memfd_create: ") + std::strerror(errno));
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      cannotStart(name, "writing its input: " + std::string(std::strerror(errno)));
    }
    done += static_cast<size_t>(n);
  }
  ::lseek(fd, 0, SEEK_SET);
  return fd;
}

void openStreams(ChildSetup& c, const ProcessOptions& o) {
  if (o.stdinFromNull)
    c.inFd = openOrThrow(c.name, "input", "/dev/null", O_RDONLY);
  else if (!o.stdinFile.empty())
    c.inFd = openOrThrow(c.name, "input file", o.stdinFile, O_RDONLY);
  else if (o.useStdinText)
    c.inFd = textFd(c.name, o.stdinText);
  int fd = -1;
  if (o.discardOutput)
    fd = openOrThrow(c.name, "output", "/dev/null", O_WRONLY);
  else if (!o.outputFile.empty())
    fd = openOrThrow(c.name, "output file", o.outputFile,
                     O_WRONLY | O_CREAT | (o.appendOutput ? O_APPEND : O_TRUNC));
  if (!o.captureOutput) {
    c.outFd = fd;
    return;
  }
  c.errFd = fd < 0 ? ::fcntl(2, F_DUPFD_CLOEXEC, 0) : fd;  // stderr where it would have gone
  c.outFd = ::memfd_create("sail-output", MFD_CLOEXEC);
  if (c.outFd < 0) cannotStart(c.name, std::string("memfd_create: ") + std::strerror(errno));
}

void buildEnvironment(ChildSetup& c, const std::vector<std::string>& extra) {
  for (char** e = environ; e && *e; ++e) {
    const std::string v = *e;
    bool replaced = false;
    for (const std::string& x : extra)
      replaced = replaced || v.compare(0, x.find('=') + 1, x, 0, x.find('=') + 1) == 0;
    if (!replaced) c.envStore.push_back(v);
  }
  for (const std::string& x : extra) c.envStore.push_back(x);
  for (std::string& v : c.envStore) c.env.push_back(&v[0]);
  c.env.push_back(nullptr);
}

// The only fork of the project. In the child: default SIGINT/SIGTERM, the death signal, the
// streams and the folder, then exec (or \p body); a failure before exec goes back to the
// parent through a close-on-exec pipe and is thrown there.
pid_t spawn(const ChildSetup& c, const ProcessOptions& o, int (*body)(void*), void* data) {
  struct Failure {
    int stage;  // 1: chdir, 2: exec
    int err;
  };
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0)
    cannotStart(c.name, std::string("pipe: ") + std::strerror(errno));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(report[0]);
    ::close(report[1]);
    cannotStart(c.name, std::string("fork: ") + std::strerror(err));
  }
  if (pid == 0) {
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    ::sigaction(SIGINT, &dfl, nullptr);
    ::sigaction(SIGTERM, &dfl, nullptr);
    if (o.deathSignal > 0) {
      ::prctl(PR_SET_PDEATHSIG, o.deathSignal);
      if (::getppid() != parent) ::_exit(128 + o.deathSignal);  // the parent is gone
    }
    if (c.inFd >= 0) ::dup2(c.inFd, 0);
    if (c.outFd >= 0) ::dup2(c.outFd, 1);
    if (c.errFd >= 0 || c.outFd >= 0) ::dup2(c.errFd >= 0 ? c.errFd : c.outFd, 2);
    Failure f{0, 0};
    if (!o.workingDirectory.empty() && ::chdir(o.workingDirectory.c_str()) != 0) {
      f = {1, errno};
    } else if (body) {
      ::close(report[1]);
      const int code = body(data);
      std::fflush(nullptr);
      ::_exit(code);
    } else {
      ::execve(c.program.c_str(), c.args.data(), c.env.data());
      f = {2, errno};
    }
    ssize_t w = ::write(report[1], &f, sizeof f);
    (void)w;
    ::_exit(127);
  }
  ::close(report[1]);
  Failure f{0, 0};
  ssize_t got;
  do {
    got = ::read(report[0], &f, sizeof f);
  } while (got < 0 && errno == EINTR);
  ::close(report[0]);
  if (got == static_cast<ssize_t>(sizeof f) && f.stage != 0) {
    while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
    }
    cannotStart(c.program.empty() ? c.name : c.program,
                (f.stage == 1 ? "cannot enter the working directory " + o.workingDirectory + ": "
                              : std::string()) +
                    std::strerror(f.err));
  }
  return pid;
}

void prepare(ChildSetup& c, const std::vector<std::string>& argv, const ProcessOptions& o) {
  if (argv.empty() || argv[0].empty()) throw InputError("startProcess: no program given");
  c.name = argv[0];
  c.program = findProgram(argv[0]);
  if (c.program.empty())
    cannotStart(argv[0], argv[0].find('/') != std::string::npos ? "not an executable file"
                                                                : "not found on the PATH");
  // Absolute: the child enters its working directory before exec.
  if (c.program.front() != '/') {
    char cwd[4096];
    if (::getcwd(cwd, sizeof cwd)) c.program = std::string(cwd) + "/" + c.program;
  }
  for (const std::string& a : argv) c.args.push_back(const_cast<char*>(a.c_str()));
  c.args.push_back(nullptr);
  buildEnvironment(c, o.environment);
  openStreams(c, o);
}

}  // namespace

pid_t startProcess(const std::vector<std::string>& argv, const ProcessOptions& options) {
  ChildSetup c;
  prepare(c, argv, options);
  return spawn(c, options, nullptr, nullptr);
}

pid_t startWorker(int (*body)(void*), void* data, const ProcessOptions& options) {
  ChildSetup c;
  c.name = "worker process";
  openStreams(c, options);
  return spawn(c, options, body, data);
}

namespace {

// Waits for \p pid; past \p timeout seconds (0: none) SIGTERM, then SIGKILL 2 s later.
int waitFor(pid_t pid, double timeout, bool& timedOut, const std::string& name) {
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  int status = 0;
  double termAt = -1;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, timeout > 0 ? WNOHANG : 0);
    if (r == pid) return status;
    if (r < 0 && errno != EINTR)
      throw IoError("waiting for '" + name + "': " + std::strerror(errno));
    if (timeout > 0 && r == 0) {
      const double t = elapsed();
      if (t > timeout && termAt < 0) ::kill(pid, SIGTERM), termAt = t, timedOut = true;
      if (termAt >= 0 && t > termAt + 2) ::kill(pid, SIGKILL);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
}

std::string readAll(int fd) {
  std::string out;
  ::lseek(fd, 0, SEEK_SET);
  char buf[4096];
  ssize_t n;
  while ((n = ::read(fd, buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR))
    if (n > 0) out.append(buf, static_cast<size_t>(n));
  return out;
}

}  // namespace

ProcessResult runProcess(const std::vector<std::string>& argv, const ProcessOptions& options) {
  ChildSetup c;
  prepare(c, argv, options);
  SignalCatcher catcher;  // before fork: a signal from now on is seen by the wait below
  const pid_t pid = spawn(c, options, nullptr, nullptr);
  catcher.forwardTo(pid);
  bool timedOut = false;
  const int status = waitFor(pid, options.timeoutSeconds, timedOut, argv[0]);
  ProcessResult res = resultOfStatus(status);
  res.timedOut = timedOut;
  res.interrupted = catcher.caught();
  if (options.captureOutput) res.output = readAll(c.outFd);
  return res;
}

}  // namespace sail
