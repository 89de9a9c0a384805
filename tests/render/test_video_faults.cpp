// Videos that say they are good when they are not (issue 27 items 14, 15): assembleMp4 encodes
// to a temporary name and publishes by rename only when ffmpeg exited 0 and wrote an MP4, so a
// failed or interrupted encode keeps the older video byte for byte and leaves no temporary; a
// '%', spaces and quotes in the folder names are never read as an input pattern. The failing
// ffmpeg is a small stand-in script put first on the PATH (what it does is then exactly known:
// exit 1, exit 0 without output, or write half a file and wait to be stopped); the folder-name
// case uses the real ffmpeg (skipped without it). Each test has its own scratch folder.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "sail/common/child_process.h"
#include "sail/common/png_check.h"
#include "sail/render/frame_reporter.h"
#include "sail/render/image.h"
#include "scratch_dir.h"

namespace {

namespace fs = std::filesystem;

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeFrames(const fs::path& dir, int n) {
  fs::create_directories(dir);
  for (int i = 0; i < n; ++i) {
    sail::Image im(64, 48, static_cast<std::uint8_t>(40 * i), 80, 160);
    sail::writePng(im, (dir / sail::makeFrameName(i)).string());
  }
}

// Names in \p dir that look like temporaries ("*.tmp-*").
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos)
      v.push_back(e.path().string());
  return v;
}

// PATH = \p dir first, with an executable "ffmpeg" there running \p body (sh), for the life of
// the object.
class FakeFfmpeg {
 public:
  FakeFfmpeg(const fs::path& dir, const std::string& body) {
    fs::create_directories(dir);
    const fs::path exe = dir / "ffmpeg";
    std::ofstream(exe) << "#!/bin/sh\n" << body << "\n";
    fs::permissions(exe, fs::perms::owner_all);
    old_ = std::getenv("PATH") ? std::getenv("PATH") : "";
    ::setenv("PATH", (dir.string() + ":" + old_).c_str(), 1);
  }
  ~FakeFfmpeg() { ::setenv("PATH", old_.c_str(), 1); }

 private:
  std::string old_;
};

// The last argument of the stand-in is the output ("file:<path>").
const char* kOutputOfLastArgument = "for a; do out=$a; done; out=${out#file:}";

TEST(VideoFaults, PercentSpacesAndQuotesInFolderNamesAreNoPattern) {
  if (sail::findProgram("ffmpeg").empty()) GTEST_SKIP() << "ffmpeg is not installed";
  const fs::path dir = sail::test::scratchDir() / "out 100% \"q\" 'x' %d $(y)" / "frames";
  writeFrames(dir, 6);
  const fs::path mp4 = dir / "run.mp4";
  ASSERT_TRUE(sail::assembleMp4(dir.string(), mp4.string(), 10));
  const std::string v = bytes(mp4);
  ASSERT_GT(v.size(), 500u);
  EXPECT_EQ(v.substr(4, 4), "ftyp");
  EXPECT_TRUE(temporaries(sail::test::scratchDir()).empty());
  // The video beside the frames or elsewhere, both with the odd names.
  const fs::path other = sail::test::scratchDir() / "50% done" / "v.mp4";
  fs::create_directories(other.parent_path());
  ASSERT_TRUE(sail::assembleMp4(dir.string(), other.string(), 10));
  EXPECT_EQ(bytes(other).substr(4, 4), "ftyp");
}

TEST(VideoFaults, FailedEncodeKeepsTheOlderVideoAndLeavesNoTemporary) {
  const fs::path dir = sail::test::scratchDir() / "frames";
  writeFrames(dir, 3);
  const fs::path mp4 = dir / "run.mp4";
  const std::string old = "an older, good video";
  std::ofstream(mp4) << old;
  {
    // Writes half a file, then fails.
    FakeFfmpeg fake(
        sail::test::scratchDir() / "bin1",
        std::string(kOutputOfLastArgument) + "; printf 'half a video' > \"$out\"; exit 1");
    try {
      sail::assembleMp4(dir.string(), mp4.string(), 10);
      ADD_FAILURE() << "a failed ffmpeg was not reported";
    } catch (const sail::InterruptedError&) {
      ADD_FAILURE() << "not an interruption";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("exit status 1"), std::string::npos) << what;
      EXPECT_NE(what.find(mp4.string()), std::string::npos) << what;
      EXPECT_NE(what.find("older video there is left as it was"), std::string::npos) << what;
    }
  }
  EXPECT_EQ(bytes(mp4), old);
  EXPECT_TRUE(temporaries(dir).empty());
  // Exit 0 with an empty file or none at all: not a video either.
  const std::pair<std::string, std::string> zeroExits[] = {
      {std::string(kOutputOfLastArgument) + "; : > \"$out\"; exit 0", "0 bytes"},
      {"exit 0", "ffmpeg wrote no file"}};
  int k = 0;
  for (const auto& [body, reason] : zeroExits) {
    SCOPED_TRACE(reason);
    FakeFfmpeg fake(sail::test::scratchDir() / ("bin_zero" + std::to_string(k++)), body);
    try {
      sail::assembleMp4(dir.string(), mp4.string(), 10);
      ADD_FAILURE() << "an empty output was published";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(bytes(mp4), old);
  EXPECT_TRUE(temporaries(dir).empty());
}

// SIGINT to the process that encodes (Ctrl-C): passed on to ffmpeg, the temporary removed, the
// older video untouched, and the caller gets InterruptedError (not a success, not a crash).
TEST(VideoFaults, InterruptedEncodeKeepsTheOlderVideo) {
  const fs::path dir = sail::test::scratchDir() / "frames";
  writeFrames(dir, 3);
  const fs::path mp4 = dir / "run.mp4", started = sail::test::scratchDir() / "ffmpeg_started";
  const std::string old = "an older, good video";
  std::ofstream(mp4) << old;
  FakeFfmpeg fake(sail::test::scratchDir() / "bin", std::string(kOutputOfLastArgument) +
                                                        "; printf 'half' > \"$out\"; : > '" +
                                                        started.string() + "'; exec sleep 600");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    int code = 10;
    try {
      sail::assembleMp4(dir.string(), mp4.string(), 10);
      code = 11;  // succeeded
    } catch (const sail::InterruptedError& e) {
      code = e.signal() == SIGINT ? 12 : 13;
    } catch (...) {
      code = 14;
    }
    ::_exit(code);
  }
  while (!fs::exists(started)) ::usleep(2000);  // ffmpeg has written half a file
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "the encoding process was killed by the signal";
  EXPECT_EQ(WEXITSTATUS(status), 12)
      << "10/11/13/14: no exception, success, other signal, other error";
  EXPECT_EQ(bytes(mp4), old);
  EXPECT_TRUE(temporaries(dir).empty());
}

TEST(ChildProcess, ArgumentsArePassedAsDataAndFailuresNamed) {
  const fs::path d = sail::test::scratchDir();
  const fs::path out = d / "out.txt";
  sail::ProcessOptions o;
  o.outputFile = out.string();
  o.workingDirectory = (d / "a dir 'with' %s").string();
  fs::create_directories(o.workingDirectory);
  const sail::ProcessResult r = sail::runProcess(
      {"sh", "-c", "pwd; printf '%s|' \"$@\"", "sh", "$(touch x)", "a b", "'q'", "%d\nz"}, o);
  EXPECT_TRUE(r.succeeded()) << r.describe();
  EXPECT_EQ(bytes(out), o.workingDirectory + "\n$(touch x)|a b|'q'|%d\nz|");
  EXPECT_FALSE(fs::exists(fs::path(o.workingDirectory) / "x"));
  EXPECT_EQ(sail::runProcess({"sh", "-c", "exit 3"}).exitCode, 3);
  EXPECT_EQ(sail::runProcess({"sh", "-c", "kill -9 $$"}).termSignal, SIGKILL);
  try {
    sail::runProcess({"no-such-program-sail"});
    ADD_FAILURE() << "a missing program was started";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not found on the PATH"), std::string::npos) << e.what();
  }
  sail::ProcessOptions bad;
  bad.workingDirectory = (d / "missing").string();
  try {
    sail::runProcess({"sh", "-c", "true"}, bad);
    ADD_FAILURE() << "a missing working directory was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos)
        << e.what();
  }
}

volatile std::sig_atomic_t gProgramHandlerSaw = 0;
extern "C" void programHandler(int sig) { gProgramHandlerSaw = sig; }

// A signal caught while a child ran reaches the handler the program had before (a run's
// interrupt request), after the child; it neither ends the process nor is lost.
TEST(ChildProcess, CaughtSignalReachesTheProgramsHandlerAfterwards) {
  struct sigaction sa {
  }, old{};
  sa.sa_handler = programHandler;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGTERM, &sa, &old);
  gProgramHandlerSaw = 0;
  const sail::ProcessResult r = sail::runProcess({"sh", "-c", "kill -TERM $PPID; exec sleep 600"});
  EXPECT_EQ(r.interrupted, SIGTERM);
  EXPECT_EQ(r.termSignal, SIGTERM);  // passed on to the child
  EXPECT_FALSE(r.succeeded());
  EXPECT_EQ(gProgramHandlerSaw, SIGTERM);
  {
    const sail::SignalCatcher outer;
    {
      const sail::SignalCatcher inner;
      ::raise(SIGTERM);
      EXPECT_EQ(inner.caught(), SIGTERM);
    }
    EXPECT_EQ(outer.caught(), SIGTERM);
  }
  ::sigaction(SIGTERM, &old, nullptr);
}

// The check the figures are published by (sail/common/png_check.h): a PNG cut anywhere, with a
// byte changed, or with bytes after IEND is refused; a whole one passes.
TEST(PngCheck, TruncatedOrChangedPngsAreRefused) {
  const fs::path d = sail::test::scratchDir();
  sail::Image im(120, 80);
  for (std::size_t i = 0; i < im.rgba.size(); ++i) im.rgba[i] = static_cast<std::uint8_t>(i * 7);
  const fs::path good = d / "good.png";
  sail::writePng(im, good.string());
  EXPECT_EQ(sail::checkPngFile(good.string()), "");
  const std::string b = bytes(good);
  auto check = [&](const std::string& content) {
    const fs::path p = d / "t.png";
    std::ofstream(p, std::ios::binary) << content;
    return sail::checkPngFile(p.string());
  };
  for (std::size_t cut : {std::size_t(0), std::size_t(5), std::size_t(8), std::size_t(20),
                          b.size() / 2, b.size() - 12, b.size() - 1}) {
    SCOPED_TRACE(cut);
    EXPECT_NE(check(b.substr(0, cut)), "");
  }
  EXPECT_NE(check(b.substr(0, b.size() / 2)).find("truncated"), std::string::npos);
  std::string flipped = b;
  flipped[b.size() / 2] = static_cast<char>(flipped[b.size() / 2] ^ 0x10);
  EXPECT_NE(check(flipped).find("CRC mismatch"), std::string::npos) << check(flipped);
  EXPECT_NE(check(b + "x").find("after the IEND"), std::string::npos);
  EXPECT_NE(check("GIF89a........").find("not a PNG"), std::string::npos);
  EXPECT_NE(check("").find("empty"), std::string::npos);
  EXPECT_NE(sail::checkPngFile((d / "missing.png").string()).find("cannot open"),
            std::string::npos);
}

}  // namespace
