// Output plumbing: atomic publication of CSV series and files.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sail/scenarios/run_output.h"
#include "sail_test_scratch.h"

namespace fs = std::filesystem;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

// Each test's own folder in the build tree (unique per test and per process, removed when the
// test passed; see sail_test_scratch.h): never /tmp, which every build tree and user shares.
class ScratchTest : public ::testing::Test {
 protected:
  fs::path scratch() const { return dir_.path(); }

 private:
  sail::test::ScratchDir dir_;
};
class CsvSeries : public ScratchTest {};
class WriteFileAtomically : public ScratchTest {};

namespace {}  // namespace

TEST_F(CsvSeries, ReadersSeeNothingUntilPublished) {
  const fs::path d = scratch();
  const std::string p = (d / "ts.csv").string();
  {
    sail::CsvSeries csv(p, {"time", "x"}, {"a comment"});
    csv.append({0.0, 1.5});
    csv.append({1.0, -2.25});
    EXPECT_FALSE(fs::exists(p));
    EXPECT_TRUE(fs::exists(p + ".partial"));
    EXPECT_THROW(csv.append({1.0}), std::invalid_argument);
    csv.publish();
    EXPECT_TRUE(fs::exists(p));
    EXPECT_FALSE(fs::exists(p + ".partial"));
    EXPECT_EQ(csv.rows(), 2);
  }
  EXPECT_EQ(slurp(p), "# a comment\ntime,x\n0,1.5\n1,-2.25\n");
}

TEST_F(CsvSeries, DestructorPublishesWhatWasWritten) {
  const fs::path d = scratch();
  const std::string p = (d / "ts.csv").string();
  {
    sail::CsvSeries csv(p, {"t"});
    csv.append({3.0});
  }  // e.g. unwinding after an exception mid-run
  EXPECT_EQ(slurp(p), "t\n3\n");
}

TEST_F(WriteFileAtomically, ReplacesContentAndLeavesNoTemporary) {
  const fs::path d = scratch();
  const std::string p = (d / "summary.json").string();
  sail::writeFileAtomically(p, "{\"a\": 1}\n");
  sail::writeFileAtomically(p, "{\"a\": 2}\n");
  EXPECT_EQ(slurp(p), "{\"a\": 2}\n");
  int files = 0;
  for (const auto& e : fs::directory_iterator(d)) (void)e, ++files;
  EXPECT_EQ(files, 1);
  EXPECT_THROW(sail::writeFileAtomically((d / "no_such_dir" / "x").string(), "x"),
               std::runtime_error);
}

namespace {

struct FileId {
  dev_t dev;
  ino_t ino;
};
FileId fileId(const fs::path& p) {
  struct stat st {};
  EXPECT_EQ(::stat(p.c_str(), &st), 0) << p;
  return {st.st_dev, st.st_ino};
}

// Makes every write beyond \p bytes fail with EFBIG (RLIMIT_FSIZE, SIGXFSZ ignored) for its
// lifetime: a full disk as seen by the writer, without depending on how it names its
// temporary files.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    oldHandler_ = std::signal(SIGXFSZ, SIG_IGN);
    ::getrlimit(RLIMIT_FSIZE, &old_);
    struct rlimit lim = old_;
    lim.rlim_cur = bytes;
    EXPECT_EQ(::setrlimit(RLIMIT_FSIZE, &lim), 0);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, oldHandler_);
  }

 private:
  struct rlimit old_ {};
  void (*oldHandler_)(int);
};

}  // namespace

// Publication is atomic: the published file is a new inode (renamed into place, never
// rewritten in place), and a write that fails (here: the disk is "full" after 4 kB) throws
// and leaves the previous file byte for byte, with no temporary left behind.
TEST_F(WriteFileAtomically, OldFileSurvivesAFailedWriteAndPublishingIsANewInode) {
  const fs::path d = scratch();
  const fs::path p = d / "summary.json";
  sail::writeFileAtomically(p.string(), "{\"a\": 1}\n");
  const FileId first = fileId(p);
  sail::writeFileAtomically(p.string(), "{\"a\": 2}\n");
  const FileId second = fileId(p);
  EXPECT_EQ(first.dev, second.dev);
  EXPECT_NE(first.ino, second.ino) << "the file was rewritten in place, not renamed into place";
  {
    const FileSizeLimit limit(4096);
    EXPECT_THROW(sail::writeFileAtomically(p.string(), std::string(100000, 'x')),
                 std::runtime_error);
  }
  EXPECT_EQ(slurp(p.string()), "{\"a\": 2}\n");
  EXPECT_EQ(fileId(p).ino, second.ino);
  int files = 0;
  for (const auto& e : fs::directory_iterator(d)) (void)e, ++files;
  EXPECT_EQ(files, 1) << "a temporary was left behind";
}

// A CSV series whose ".partial" cannot be created fails at once and leaves the previous
// published series alone; a published series is a new inode too.
TEST_F(CsvSeries, FailedSeriesLeavesThePreviousFileAndPublishesANewInode) {
  const fs::path d = scratch();
  const std::string p = (d / "ts.csv").string();
  {
    sail::CsvSeries csv(p, {"t"});
    csv.append({1.0});
  }
  const FileId first = fileId(p);
  {
    sail::CsvSeries csv(p, {"t"});
    csv.append({2.0});
    EXPECT_EQ(slurp(p), "t\n1\n");  // the old file stays until publish()
  }
  EXPECT_EQ(slurp(p), "t\n2\n");
  EXPECT_NE(fileId(p).ino, first.ino);
  fs::create_directories(p + ".partial");  // cannot be opened as a file
  EXPECT_THROW(sail::CsvSeries(p, {"t"}), std::runtime_error);
  EXPECT_EQ(slurp(p), "t\n2\n");
}
