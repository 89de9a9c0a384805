// sail_sweep on a full disk (issue 27 items 16, 19): an I/O failure exits 1 naming the file and
// the system's reason, never 2 with the usage text; a figure gnuplot cannot write whole is not
// published (the command says which figure failed and exits 1). Real sail_sweep processes on
// small tmpfs mounts (skipped with the reason when mounting is not possible, i.e. not root).
#include <gtest/gtest.h>
#include <sys/statvfs.h>

#include <algorithm>

#include "study_test_util.h"
#include "tmpfs_mount.h"

using namespace studytest;

namespace {

constexpr std::uintmax_t kPage = 4096;

std::uintmax_t freeBytes(const fs::path& dir) {
  struct statvfs st {};
  ::statvfs(dir.c_str(), &st);
  return static_cast<std::uintmax_t>(st.f_bavail) * st.f_frsize;
}

// Fills the file system of \p dir until \p leave bytes are free (a multiple of the page).
void fillLeaving(const fs::path& dir, std::uintmax_t leave) {
  const std::uintmax_t now = freeBytes(dir);
  ASSERT_GE(now, leave);
  std::ofstream f(dir / "filler", std::ios::binary | std::ios::app);
  const std::string block(kPage, 'x');
  for (std::uintmax_t n = 0; n < (now - leave) / kPage; ++n) f << block;
  f.close();
  ASSERT_TRUE(f) << "the filler did not fit";
  ASSERT_EQ(freeBytes(dir), leave);
}

// Every PNG under \p dir ends with the IEND chunk (the test's own check, not the project's).
void expectWholePngs(const fs::path& dir) {
  static const std::string kIend("\0\0\0\0IEND\xAE\x42\x60\x82", 12);
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".png") continue;
    const std::string b = readText(e.path());
    EXPECT_TRUE(b.size() > 12 && b.compare(b.size() - 12, 12, kIend) == 0)
        << e.path() << " is not a complete PNG (" << b.size() << " bytes)";
  }
}

std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp-") != std::string::npos || n.find(".gp-") != std::string::npos ||
        n.find(".log-") != std::string::npos)
      v.push_back(e.path().string());
  }
  return v;
}

}  // namespace

TEST(StudyOutputFaults, FullDiskIsAnIoFailureNotAUsageError) {
  const fs::path d = scratch("full_disk_exit_code");
  writeStudy(d, "study.yaml", 1, "");
  {
    // Too small for the plan itself: a new study that cannot fit is refused before anything
    // is written (issue 27 item 2), naming the free space, without the usage text.
    sail::test::TmpfsMount m(d / "tiny", 8 * 1024);
    if (!m.ok()) GTEST_SKIP() << m.why();
    const Cmd r = sh(sweep() + " " + q(d / "study.yaml") + " --jobs 2 --out " + q(m.dir() / "s"));
    EXPECT_EQ(r.rc, 2) << r.out;
    EXPECT_NE(r.out.find("are free on the file system of " + m.dir().string()), std::string::npos)
        << r.out;
    EXPECT_FALSE(fs::exists(m.dir() / "s"));
    EXPECT_EQ(r.out.find("usage:"), std::string::npos) << r.out;
  }
  {
    // Planned, then the disk fills up before the runs and the collection.
    sail::test::TmpfsMount m(d / "filled", 4 << 20);
    if (!m.ok()) GTEST_SKIP() << m.why();
    const Cmd plan =
        sh(sweep() + " " + q(d / "study.yaml") + " --plan-only --out " + q(m.dir() / "s"));
    ASSERT_EQ(plan.rc, 0) << plan.out;
    fillLeaving(m.dir(), 0);
    const Cmd r = sh(sweep() + " " + q(d / "study.yaml") + " --jobs 2 --out " + q(m.dir() / "s"));
    EXPECT_EQ(r.rc, 1) << r.out;
    EXPECT_NE(r.out.find("No space left on device"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find((m.dir() / "s").string()), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("usage:"), std::string::npos) << r.out;
    const Cmd c = sh(sweep() + " collect " + q(m.dir() / "s"));
    EXPECT_EQ(c.rc, 1) << c.out;
    EXPECT_NE(c.out.find("No space left on device"), std::string::npos) << c.out;
    EXPECT_EQ(c.out.find("usage:"), std::string::npos) << c.out;
    EXPECT_FALSE(fs::exists(m.dir() / "s" / "study.csv"));
  }
  // A usage error still is one.
  const Cmd u = sh(sweep() + " collect");
  EXPECT_EQ(u.rc, 2) << u.out;
  EXPECT_NE(u.out.find("usage:"), std::string::npos) << u.out;
}

// The collection on a nearly full disk: study.csv and study.json fit, histograms.png does not.
// gnuplot exits 0 with a cut PNG there; the figure is not published (the older one is removed:
// it showed the earlier collection), the command names it and exits 1.
TEST(StudyOutputFaults, FigureOnANearlyFullDiskIsNotPublished) {
  const fs::path d = scratch("nearly_full_histograms");
  writeStudy(d, "study.yaml", 1, "");
  sail::test::TmpfsMount m(d / "disk", 64 << 20);
  if (!m.ok()) GTEST_SKIP() << m.why();
  const fs::path s = m.dir() / "s";
  const Cmd first = sh(sweep() + " " + q(d / "study.yaml") + " --jobs 2 --out " + q(s));
  ASSERT_EQ(first.rc, 0) << first.out;
  const fs::path hist = s / "plots" / "histograms.png";
  ASSERT_TRUE(fs::exists(hist));
  const std::string csv = readText(s / "study.csv");
  // Room for the largest file the collection rewrites (each through a temporary copy), the
  // gnuplot script and its log, and two pages more: far less than the figure.
  std::uintmax_t largest =
      std::max(fs::file_size(s / "study.csv"), fs::file_size(s / "study.json"));
  for (const auto& e : fs::directory_iterator(s / "plots" / "data"))
    largest = std::max(largest, fs::file_size(e.path()));
  const std::uintmax_t leave = ((largest + kPage - 1) / kPage + 4) * kPage;
  ASSERT_GT(fs::file_size(hist), leave + kPage) << "the figure would fit; the test needs it not to";
  fillLeaving(m.dir(), leave);
  const Cmd c = sh(sweep() + " collect " + q(s));
  EXPECT_EQ(c.rc, 1) << c.out;
  EXPECT_NE(c.out.find("figure " + hist.string() + " failed"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("incomplete PNG"), std::string::npos) << c.out;
  EXPECT_EQ(c.out.find("usage:"), std::string::npos) << c.out;
  EXPECT_FALSE(fs::exists(hist)) << "a figure of the earlier collection left beside the new one";
  expectWholePngs(s);
  EXPECT_EQ(readText(s / "study.csv"), csv);
  EXPECT_TRUE(temporaries(s).empty());
}
