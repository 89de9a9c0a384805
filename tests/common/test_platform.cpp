// sail::common's platform layer: readText, writeFileAtomically, publishFile (files.h) and
// runProcess, startWorker, findProgram (child_process.h). Expected values are written out
// here; the full-disk case mounts a 64 KiB tmpfs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "sail/common/child_process.h"
#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "scratch_dir.h"
#include "tmpfs_mount.h"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

std::vector<std::string> namesIn(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

std::string what(const std::function<void()>& f) {
  try {
    f();
  } catch (const sail::IoError& e) {
    return e.what();
  }
  return "(no IoError)";
}

}  // namespace

TEST(PlatformFiles, ReadTextGivesTheBytesOrNamesTheFile) {
  const fs::path d = sail::test::scratchDir();
  const std::string bytes("a\0b\nc\xff", 6);
  std::ofstream(d / "f", std::ios::binary) << bytes;
  EXPECT_EQ(sail::readText((d / "f").string()), bytes);
  EXPECT_THAT(what([&] { sail::readText((d / "missing").string()); }),
              HasSubstr((d / "missing").string() + ": cannot read: No such file or directory"));
  EXPECT_THAT(what([&] { sail::readText(d.string()); }), HasSubstr("is a folder"));
}

TEST(PlatformFiles, AtomicWritesReplaceWholeAndLeaveNoTemporary) {
  const fs::path d = sail::test::scratchDir();
  const std::string p = (d / "x.json").string();
  sail::writeFileAtomically(p, std::string("{\"a\": 1}\n"));
  sail::writeFileAtomically(p, std::vector<char>{'b', 'c'});
  EXPECT_EQ(sail::readText(p), "bc");
  EXPECT_EQ(namesIn(d), std::vector<std::string>{"x.json"});
  EXPECT_THAT(
      what([&] { sail::writeFileAtomically((d / "no" / "y").string(), "y", "the y"); }),
      HasSubstr((d / "no" / "y").string() + ": cannot write the y: creating the temporary"));
  EXPECT_EQ(namesIn(d), std::vector<std::string>{"x.json"});
}

TEST(PlatformFiles, FullDiskKeepsTheOldFileAndLeavesNoTemporary) {
  sail::test::TmpfsMount disk(sail::test::scratchDir() / "disk", 64 * 1024);
  if (!disk.ok()) GTEST_SKIP() << disk.why();
  const std::string p = (disk.dir() / "f").string();
  const std::string old(20000, 'o');
  sail::writeFileAtomically(p, old);
  EXPECT_THAT(what([&] { sail::writeFileAtomically(p, std::string(100000, 'n')); }),
              HasSubstr("No space left on device"));
  EXPECT_EQ(sail::readText(p), old);
  EXPECT_EQ(namesIn(disk.dir()), std::vector<std::string>{"f"});
}

TEST(PlatformFiles, PublishingAFolderReplacesTheOldOneAsAWhole) {
  const fs::path d = sail::test::scratchDir();
  fs::create_directories(d / "frames");
  std::ofstream(d / "frames" / "old.png") << "old";
  const std::string tmp = sail::temporaryPathFor((d / "frames").string());
  fs::create_directories(tmp);
  std::ofstream(fs::path(tmp) / "new.png") << "new";
  sail::publishFile(tmp, (d / "frames").string());
  EXPECT_EQ(namesIn(d), std::vector<std::string>{"frames"});
  EXPECT_EQ(namesIn(d / "frames"), std::vector<std::string>{"new.png"});
  // A temporary that cannot be published (its folder is gone) is removed, the target kept.
  const std::string t2 = sail::temporaryPathFor((d / "frames").string());
  std::ofstream(t2) << "x";
  EXPECT_THAT(what([&] { sail::publishFile(t2, (d / "gone" / "f").string()); }),
              HasSubstr("renaming"));
  EXPECT_EQ(namesIn(d), std::vector<std::string>{"frames"});
}

TEST(PlatformProcess, ArgumentsAreDataNeverShellCode) {
  const fs::path d = sail::test::scratchDir();
  sail::ProcessOptions o;
  o.captureOutput = true;
  o.workingDirectory = d.string();
  const std::vector<std::string> args{"$(touch PWNED)", "`touch PWNED`", "a 'b' \"c\"", "x\ny",
                                      "\u00fc"};
  std::vector<std::string> argv{"printf", "[%s]"};
  argv.insert(argv.end(), args.begin(), args.end());
  const sail::ProcessResult r = sail::runProcess(argv, o);
  ASSERT_TRUE(r.succeeded()) << r.describe();
  std::string expected;
  for (const std::string& a : args) expected += "[" + a + "]";
  EXPECT_EQ(r.output, expected);
  EXPECT_TRUE(namesIn(d).empty());
}

TEST(PlatformProcess, StdinFolderEnvironmentAndOutputFile) {
  const fs::path d = sail::test::scratchDir();
  sail::ProcessOptions o;
  o.useStdinText = true;
  o.stdinText = "set output 'x'\n";
  o.workingDirectory = d.string();
  o.environment = {"SAIL_TEST_VALUE=v 1", "HOME=/nowhere"};
  o.outputFile = (d / "out.txt").string();
  const sail::ProcessResult r =
      sail::runProcess({"sh", "-c", "cat; pwd; echo \"$SAIL_TEST_VALUE|$HOME\"; echo e >&2"}, o);
  ASSERT_TRUE(r.succeeded()) << r.describe();
  EXPECT_EQ(sail::readText(o.outputFile),
            "set output 'x'\n" + fs::canonical(d).string() + "\nv 1|/nowhere\ne\n");
  std::ofstream(d / "in.txt") << "from a file";
  sail::ProcessOptions f;
  f.stdinFile = (d / "in.txt").string();
  f.captureOutput = true;
  f.discardOutput = true;  // stderr
  const sail::ProcessResult c = sail::runProcess({"sh", "-c", "cat; echo noise >&2; exit 3"}, f);
  EXPECT_EQ(c.exitCode, 3);
  EXPECT_EQ(c.output, "from a file");
}

TEST(PlatformProcess, TimeLimitStopsTheChild) {
  sail::ProcessOptions o;
  o.timeoutSeconds = 0.2;
  const sail::ProcessResult r = sail::runProcess({"sleep", "60"}, o);
  EXPECT_TRUE(r.timedOut);
  EXPECT_EQ(r.termSignal, SIGTERM);
  EXPECT_FALSE(r.succeeded());
  EXPECT_THAT(r.describe(), HasSubstr("time limit"));
}

TEST(PlatformProcess, FindProgramAndAMissingInput) {
  const std::string sh = sail::findProgram("sh");
  ASSERT_FALSE(sh.empty());
  EXPECT_EQ(sh.front(), '/');
  EXPECT_EQ(sail::findProgram(sh), sh);
  EXPECT_TRUE(sail::findProgram("no-such-program-sail").empty());
  sail::ProcessOptions o;
  o.stdinFile = "/no/such/input";
  EXPECT_THAT(what([&] {
                sail::startProcess({"sh", "-c", "true"}, o);
              }),
              HasSubstr("cannot start 'sh': cannot open its input file /no/such/input"));
}

namespace {
int exitWithGiven(void* data) { return *static_cast<int*>(data); }
}  // namespace

TEST(PlatformProcess, WorkerProcessRunsTheFunction) {
  int code = 7;
  const pid_t pid = sail::startWorker(exitWithGiven, &code);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_EQ(sail::resultOfStatus(status).exitCode, 7);
}
